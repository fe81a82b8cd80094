// The shadow depth-cue study (`vitreo shadow-study`): sweeps of scene parameters, each
// configuration applied to the study scene, the cue (the gap between the instrument's tip and
// the tip of its shadow, the penumbra, the contrast) predicted by geometry and measured from the
// pixels of renders with and without the instrument's shadow. The shadow geometry, with its
// sources, is in scenes/README.md.
//
// One header per concept; this one includes them all:
//   StudyParams.h        the swept parameters, their values, one configuration
//   NeedleGauge.h        needle gauges and their diameters
//   StudySetup.h         the study scene's handles; a configuration checked and applied
//   Sweep.h              --sweep parsed, sweeps expanded into configurations
//   PixelProjector.h     world <-> pixel, pixel -> retina point
//   ShadowPredictor.h    the cue as geometry predicts it
//   ShadowMeasurement.h  the cue measured from four renders
//   StudyRow.h           one configuration's result as JSON and as a study.csv line
//   StudyChecks.h        what the study should show, checked on its rows
#pragma once

#include "tools/studies/NeedleGauge.h"
#include "tools/studies/PixelProjector.h"
#include "tools/studies/ShadowMeasurement.h"
#include "tools/studies/ShadowPredictor.h"
#include "tools/studies/StudyChecks.h"
#include "tools/studies/StudyParams.h"
#include "tools/studies/StudyRow.h"
#include "tools/studies/StudySetup.h"
#include "tools/studies/Sweep.h"
