// The density records give GL's trilinear lookup with clamp to edge: two records read as
// shaders/volume_common.glsl reads them (densityInGrid) against the grid itself, on a grid
// of uneven sides, inside it, on its faces and in the half voxel beyond them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "render/impl/DensityRecords.h"

namespace vitreo::render::impl {
namespace {

struct Grid {
    Eigen::Vector3i dims;
    std::vector<float> density;
    float at(int x, int y, int z) const {
        x = std::clamp(x, 0, dims.x() - 1);
        y = std::clamp(y, 0, dims.y() - 1);
        z = std::clamp(z, 0, dims.z() - 1);
        return density[std::size_t(x) + std::size_t(dims.x()) * (y + std::size_t(dims.y()) * z)];
    }
    // Trilinear with clamp to edge, voxel centres at integers.
    double trilinear(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d c = p.cwiseMax(Eigen::Vector3d::Zero())
                                      .cwiseMin((dims.cast<double>().array() - 1.0).matrix());
        const Eigen::Vector3i i = c.array().floor().cast<int>();
        const Eigen::Vector3d f = c - i.cast<double>();
        double sum = 0.0;
        for (int k = 0; k < 8; ++k) {
            const int dx = k & 1, dy = (k >> 1) & 1, dz = k >> 2;
            const double w =
                (dx ? f.x() : 1 - f.x()) * (dy ? f.y() : 1 - f.y()) * (dz ? f.z() : 1 - f.z());
            sum += w * at(i.x() + dx, i.y() + dy, i.z() + dz);
        }
        return sum;
    }
};

// densityInGrid, in doubles.
double fromRecords(const std::vector<std::vector<float>>& layers, const Eigen::Vector3i& rd,
                   const Eigen::Vector3d& p) {
    const Eigen::Vector3d u = p.array() + 1.0;
    const Eigen::Vector3i i = u.array().floor().cast<int>();
    const Eigen::Vector3d f = u - i.cast<double>();
    auto record = [&](int z) {
        const float* r =
            &layers[std::size_t(z)][4 * (std::size_t(i.x()) + std::size_t(rd.x()) * i.y())];
        return Eigen::Vector4d(r[0], r[1], r[2], r[3]);
    };
    const Eigen::Vector4d atZ = record(i.z()) + (record(i.z() + 1) - record(i.z())) * f.z();
    const double y0 = atZ[0] + (atZ[1] - atZ[0]) * f.x(), y1 = atZ[2] + (atZ[3] - atZ[2]) * f.x();
    return y0 + (y1 - y0) * f.y();
}

TEST(DensityRecords, TwoRecordsGiveTheTrilinearLookupWithClampToEdge) {
    Grid g{{5, 4, 3}, {}};
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> value(0.0f, 2.0f);
    g.density.resize(std::size_t(g.dims.prod()));
    for (float& v : g.density) v = value(rng);
    const Eigen::Vector3i rd = densityRecordDims(g.dims);
    EXPECT_EQ(rd, Eigen::Vector3i(6, 5, 5));
    std::vector<std::vector<float>> layers(std::size_t(rd.z()));
    for (int z = 0; z < rd.z(); ++z) {
        densityRecordLayer(g.density, g.dims, z, layers[std::size_t(z)]);
        ASSERT_EQ(layers[std::size_t(z)].size(), std::size_t(rd.x()) * rd.y() * 4);
    }
    std::vector<Eigen::Vector3d> points;
    // The box the march samples, [-0.5, dims - 0.5], and the band beyond it the records hold.
    for (int k = 0; k < 2000; ++k) {
        Eigen::Vector3d p;
        for (int a = 0; a < 3; ++a)
            p[a] = std::uniform_real_distribution<double>(-1.0, g.dims[a] - 0.001)(rng);
        points.push_back(p);
    }
    // Voxel centres, faces and corners exactly.
    for (int z = -1; z <= g.dims.z(); ++z)
        for (int y = -1; y <= g.dims.y() - 1; ++y)
            for (int x = -1; x <= g.dims.x() - 1; ++x) points.emplace_back(x, y, std::min(z, 2));
    points.emplace_back(-0.5, -0.5, -0.5);
    points.emplace_back(4.5, 3.5, 2.5);
    for (const Eigen::Vector3d& p : points)
        EXPECT_NEAR(fromRecords(layers, rd, p), g.trilinear(p), 1e-6) << p.transpose();
}

TEST(DensityRecords, OneLayerEachAndEveryLayerReadsTheGridLayerBelow) {
    // A grid whose density is its z index: record layer Z holds layer Z - 1, clamped.
    const Eigen::Vector3i dims(2, 2, 4);
    std::vector<float> density(16);
    for (int i = 0; i < 16; ++i) density[std::size_t(i)] = float(i / 4);
    std::vector<float> layer;
    const float expected[] = {0, 0, 1, 2, 3, 3};
    for (int z = 0; z < 6; ++z) {
        densityRecordLayer(density, dims, z, layer);
        for (float v : layer) EXPECT_EQ(v, expected[z]) << z;
    }
}

}  // namespace
}  // namespace vitreo::render::impl
