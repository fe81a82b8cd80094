// The vitreous gel of a scene as OpenVDB grids: a density field in [0, 1] (procedural: a cortex
// denser than the core, a posterior hyaloid membrane, opacities and membranes; or a .vdb file;
// or a gray image for the paper's 2D demo) and a per-voxel material index.
#pragma once

#include "core/VdbGrids.h"

#include "tools/scene/Scene.h"

namespace vitreo {

struct VitreousGrids {
    openvdb::FloatGrid::Ptr density;   // active voxels = gel elements; voxel size = spacing (mm)
    openvdb::Int32Grid::Ptr material;  // index into Scene::vitreous.materials, or -1: by density
    openvdb::BoolGrid::Ptr pinned;     // anchored elements (vitreous base, optic disc)
};

/// Builds the gel of `scene`. Refuses, before allocating, a lattice that would not fit in
/// memory (InputError naming /vitreous/spacing_mm and the memory it would need).
VitreousGrids buildVitreous(const Scene& scene);

/// The inner radius of the globe (retina surface), mm.
double retinaRadiusMm(const EyeSpec& eye);

}  // namespace vitreo
