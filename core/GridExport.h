// Deformed lattice back to OpenVDB grids: the density resampled from the deformed positions,
// the displacement field on the rest lattice, the material index and torn-link grids, and a .vdb
// writer (the density's rasterisation is core/DensityExport.cpp).
// Its grid types are compiled once, in the units of core/VdbGrids.h.
#pragma once

#include "core/VdbGrids.h"

#include <memory>
#include <string>

#include "core/Lattice.h"

namespace vitreo::core {

struct DensityExportOptions {
    /// Rescale the resampled density so that its mass equals the mass of the elements still
    /// in the lattice. Point sampling of the deformed cells is exact inside the body and off
    /// by at most one sample layer at its boundary (O(1/N) for N voxels across); the global
    /// factor removes that. It is exactly 1 when no cell is deformed (whole-voxel
    /// translations), so those stay bit exact.
    bool conserveMass = true;
    /// Two shortcuts that give the same bytes: cells far from any displaced element (their
    /// rest cubes) are written without inverting them, so the inversions, the costly part,
    /// grow with the deformed region (a pass over the lattice remains); and each corner's
    /// displacement is computed once per block instead of once per cell that shares it. Off:
    /// the plain algorithm, which the tests compare with.
    bool fastPaths = true;
    /// Displacements, the moved mask and the claims on dense boxes (over the lattice's blocks,
    /// and over the claimed voxels) instead of grids, when the lattice fills at least a
    /// quarter of its bounding box: the same bytes without tree walks. Off: always the grids.
    bool denseBox = true;
};

/// The lattice's index-to-world transform as an OpenVDB transform. Throws ValueError when it
/// is not an invertible affine map (so do the exports below, which use it).
openvdb::math::Transform::Ptr transformOf(const Lattice& lattice);

/// Rasterises every deformed element cell into a FloatGrid named "density" with the lattice's
/// transform. Element e's cell is its voxel cube; each cube corner is displaced by the average
/// displacement of the (present) elements around it, so neighbouring cells share corners and
/// tile the deformed body without gaps. Each voxel centre inside a deformed cell (inverse
/// trilinear map) receives density(e) / J, J the cell's local volume ratio, so mass moves with
/// the material; a centre claimed by two cells (on a shared face) gets their mean.
openvdb::FloatGrid::Ptr exportDensity(const Lattice& lattice,
                                      const DensityExportOptions& options = {});

/// exportDensity for one lattice that changes a little between calls (a simulation's frames):
/// keeps each block's claims and recomputes only the blocks within two voxels of an element
/// that moved or was removed since the last call (what a cell's corners depend on). The same
/// bytes as exportDensity with the same options.
class DensityExporter {
public:
    explicit DensityExporter(DensityExportOptions options = {});
    ~DensityExporter();
    DensityExporter(const DensityExporter&) = delete;
    DensityExporter& operator=(const DensityExporter&) = delete;

    /// The density of `lattice` now. A lattice of another size starts over.
    openvdb::FloatGrid::Ptr exportDensity(const Lattice& lattice);
    /// Blocks whose claims the last call computed (all of them on the first).
    size_t lastBlocksComputed() const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

/// "displacement": position minus rest position of each present element, in world units, on
/// the rest voxels.
openvdb::Vec3fGrid::Ptr exportDisplacement(const Lattice& lattice);

/// "material": each present element's material index on its rest voxel.
openvdb::Int32Grid::Ptr exportMaterial(const Lattice& lattice);

/// "torn": each present element's torn links as a bit mask (bit d for direction d: 0 +x,
/// 1 -x, 2 +y, 3 -y, 4 +z, 5 -z, index space), on its rest voxel, active only where non-zero.
/// A torn link is marked on both of its elements.
openvdb::Int32Grid::Ptr exportTorn(const Lattice& lattice);

/// Writes density, displacement and material grids to `path` (readable by vdb_print).
/// Throws IoError, naming `path`, when the file cannot be written, and ValueError for a
/// transform transformOf rejects (nothing written then).
void writeVdb(const Lattice& lattice, const std::string& path,
              const DensityExportOptions& options = {});

/// Sum of density times voxel volume (world units) over the active voxels of a grid.
double gridMass(const openvdb::FloatGrid& grid);

}  // namespace vitreo::core
