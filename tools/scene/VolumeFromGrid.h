// Where OpenVDB grids become the renderer's dense volumes (render/ knows no OpenVDB): the
// densities of a grid's active bounding box, densely, and .vdb files read into them.
#pragma once

#include <openvdb/openvdb.h>

#include <string>

#include "render/Volume.h"

namespace vitreo {

/// Throws InputError "`where`: its active region of X x Y x Z voxels, rendered densely, would
/// need ..." when the dense copy of `box` would not fit the memory budget.
void checkDenseCopyFits(const openvdb::CoordBBox& box, const std::string& where);

/// Copies the active bounding box of `grid` into a dense block (inactive voxels read as the
/// background value, clamped at 0). The grid's transform must be linear (no frustum);
/// otherwise throws ValueError. An empty grid gives an empty VolumeData.
render::VolumeData volumeFromGrid(const openvdb::FloatGrid& grid);

/// Reads the float grid `gridName` (empty: the first float grid) of a .vdb file. Throws IoError
/// when the file is missing or not a regular file, InputError naming it and what is wrong: not
/// a .vdb, truncated or corrupt (in
/// its header or in the grid), no such grid (listing those it has), not a float grid.
openvdb::FloatGrid::Ptr readFloatGrid(const std::string& path, const std::string& gridName);

/// Reads the float grid `gridName` (empty: the first float grid) of a .vdb file into a dense
/// volume. Throws InputError as readFloatGrid does, or when the dense copy would not fit.
render::VolumeData loadVdbVolume(const std::string& path, const std::string& gridName = "");

}  // namespace vitreo
