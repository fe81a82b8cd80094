// One mesh instance as the passes draw it: its GPU mesh, placement and material.
#pragma once

#include <Eigen/Geometry>

#include "render/Mesh.h"
#include "render/impl/GpuMeshCache.h"

namespace vitreo::render::impl {

struct MeshDraw {
    const GpuMesh* mesh = nullptr;
    Eigen::Affine3f worldFromObject = Eigen::Affine3f::Identity();
    SurfaceMaterial material;
    GLuint texture = 0;  // the material's texture when it has one
    std::uint16_t labelId = 0;
};

}  // namespace vitreo::render::impl
