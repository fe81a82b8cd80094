// Building the march's density records from the dense grid.
#include "render/impl/DensityRecords.h"

#include <algorithm>

namespace vitreo::render::impl {

Eigen::Vector3i densityRecordDims(const Eigen::Vector3i& dims) {
    return dims + Eigen::Vector3i(1, 1, 2);
}

void densityRecordLayer(const std::vector<float>& density, const Eigen::Vector3i& dims, int z,
                        std::vector<float>& out) {
    const Eigen::Vector3i rd = densityRecordDims(dims);
    out.resize(std::size_t(rd.x()) * rd.y() * 4);
    const int zc = std::clamp(z - 1, 0, dims.z() - 1);
    const float* layer = &density[std::size_t(dims.x()) * dims.y() * zc];
    float* r = out.data();
    for (int y = 0; y < rd.y(); ++y) {
        const float* row0 = layer + std::size_t(dims.x()) * std::clamp(y - 1, 0, dims.y() - 1);
        const float* row1 = layer + std::size_t(dims.x()) * std::min(y, dims.y() - 1);
        for (int x = 0; x < rd.x(); ++x, r += 4) {
            const int x0 = std::max(x - 1, 0), x1 = std::min(x, dims.x() - 1);
            r[0] = row0[x0];
            r[1] = row0[x1];
            r[2] = row1[x0];
            r[3] = row1[x1];
        }
    }
}

}  // namespace vitreo::render::impl
