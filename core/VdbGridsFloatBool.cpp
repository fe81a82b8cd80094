// The explicit instantiations declared in VdbGrids.h, in two units so that the two cores of a
// build compile them side by side: here the float density and the bool pin mask grids.
#include "core/VdbGrids.h"

VITREO_VDB_GRID_INSTANTIATION(template, FloatGrid);
VITREO_VDB_GRID_INSTANTIATION(template, BoolGrid);
