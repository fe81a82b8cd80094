// openvdb::FloatGrid -> VolumeData: the densities of the grid's active bounding box, densely.
#pragma once

#include <openvdb/openvdb.h>

#include "render/Volume.h"

namespace vitreo::render {

/// Copies the active bounding box of `grid` into a dense block (inactive voxels read as the
/// background value, clamped at 0). The grid's transform must be linear (no frustum);
/// otherwise throws RenderError. An empty grid gives an empty VolumeData.
VolumeData volumeFromGrid(const openvdb::FloatGrid& grid);

}  // namespace vitreo::render
