// Pass 5: the frame read back to the CPU, sRGB-encoded on the GPU (shaders/encode.frag) or
// linear, rows flipped to top-down; and the volume sample count when asked for.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// CV_8UC4 sRGB, or CV_32FC4 linear when `linear`. Adds the gel's samples to `stats` when
/// RenderSettings::countSamples. Throws GlError if GL recorded an error during the frame.
Image readBack(const Frame& frame, bool linear, FrameStats& stats);

}  // namespace vitreo::render::impl
