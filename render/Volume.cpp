// VolumeData: the mean voxel size and volumes of one constant density.
#include "render/Volume.h"

namespace vitreo::render {

float VolumeData::voxelSize() const {
    const Eigen::Matrix3f m = worldFromIndex.linear();
    return (m.col(0).norm() + m.col(1).norm() + m.col(2).norm()) / 3.0f;
}

VolumeData VolumeData::filled(const Eigen::Vector3i& dims, float value,
                              const Eigen::Affine3f& worldFromIndex) {
    VolumeData v;
    v.dims = dims.cwiseMax(0);
    v.worldFromIndex = worldFromIndex;
    v.density.assign(v.voxelCount(), value);
    v.maxDensity = v.voxelCount() > 0 ? value : 0.0f;
    return v;
}

}  // namespace vitreo::render
