// Lattice from OpenVDB grids: one element per active voxel of a density grid, the material
// from an optional per-voxel index grid or else from the density through the table's ramp.
// Its grid types are compiled once, in the units of core/VdbGrids.h.
#pragma once

#include "core/VdbGrids.h"

#include "core/Lattice.h"
#include "core/Material.h"

namespace vitreo::core {

struct GridImportOptions {
    /// How the density value picks a ramp material (denser is stiffer by default).
    ValueMeaning meaning = ValueMeaning::Stiffness;
};

/// Builds the lattice from the active voxels (and active tiles) of `density`. Where
/// `materialIndex` has an active voxel with a value >= 0 that value is the element's material
/// (an explicit region material); elsewhere the density selects a ramp level. The grid's
/// transform must be linear. Throws ValueError for an empty grid, an index outside the table,
/// a ramp-less table where a ramp is needed, a non-finite density or a non-linear transform.
Lattice latticeFromGrid(const openvdb::FloatGrid& density, const MaterialTable& materials,
                        const openvdb::Int32Grid* materialIndex = nullptr,
                        const GridImportOptions& options = {});

}  // namespace vitreo::core
