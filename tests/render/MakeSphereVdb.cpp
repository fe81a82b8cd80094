// vitreo_make_sphere_vdb N OUT.vdb: a semi-transparent fog sphere of N^3 voxels (grid
// "density", voxel size 12.8/N mm, centred on the origin) for the vdb_render comparison.
// Density: 1 - (r/R)^2 inside R = 0.45 N voxels, modulated by a smooth ripple so that the
// shading shows structure.
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: vitreo_make_sphere_vdb N OUT.vdb\n";
        return 2;
    }
    const int n = std::atoi(argv[1]);
    if (n < 8 || n > 1024) {
        std::cerr << "vitreo_make_sphere_vdb: N must be in [8, 1024]\n";
        return 2;
    }
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(12.8 / n));
    auto acc = grid->getAccessor();
    const double c = 0.5 * (n - 1), radius = 0.45 * n;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const double dx = x - c, dy = y - c, dz = z - c;
                const double r = std::sqrt(dx * dx + dy * dy + dz * dz) / radius;
                if (r >= 1.0) continue;
                const double ripple =
                    0.75 + 0.25 * std::sin(6.0 * M_PI * x / n) * std::cos(4.0 * M_PI * y / n);
                acc.setValue(openvdb::Coord(x - n / 2, y - n / 2, z - n / 2),
                             static_cast<float>((1.0 - r * r) * ripple));
            }
    grid->pruneGrid();
    openvdb::io::File(argv[2]).write({grid});
    std::cout << argv[2] << ": " << grid->activeVoxelCount() << " active voxels\n";
    return 0;
}
