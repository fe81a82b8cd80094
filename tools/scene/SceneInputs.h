// Every file a scene names, read as the commands will use it, with nothing written: for the
// commands that would otherwise meet a bad mesh or image only later (simulate, whose cache is
// rendered another day; farm, whose jobs run on other machines).
#pragma once

#include "tools/scene/Scene.h"

namespace vitreo {

/// Loads the instruments' meshes and decodes the fundus image, and, with `gel`, builds the
/// vitreous (reading a .vdb or image gel); throws what the renderer or the simulation would.
void checkSceneInputs(const Scene& scene, bool gel);

}  // namespace vitreo
