// Typed errors of vitreo_render.
#pragma once

#include <stdexcept>

namespace vitreo::render {

/// A GL failure: no context, a shader that does not compile (with the driver's log).
class GlError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
    ~GlError() override;
};

/// Bad input to the renderer: a missing or corrupt file, a zero-size image, NaN in a light.
class RenderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
    ~RenderError() override;
};

}  // namespace vitreo::render
