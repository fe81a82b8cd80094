// Pass 1: a depth map per shadow-casting light over the shadow-casting meshes (linear depth,
// read by shaders/lights.glsl), and for a spot with a disc, one from each of points spread over
// the disc, whose hard shadows average to its soft shadow.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Fits every light's shadow frustum around the meshes and the gel; draws the maps of the
/// lights that cast shadows when some mesh casts one (GpuLight::shadowed), when `draw` (false:
/// the maps of the last frame still hold for these casters and lights).
void renderShadowMaps(Frame& frame, bool draw);

/// Whether light `l` casts a soft shadow from points of its disc (a spot with a radius).
bool wantsAreaShadow(const GpuLight& l, const RenderSettings& settings);

/// n points spread evenly over the unit disc: the disc's points (times the source radius, in
/// the light's x and y) from which the shadow maps are drawn; the shaders' uAreaDisc.
std::vector<Eigen::Vector2f> areaLightDisc(int n);

}  // namespace vitreo::render::impl
