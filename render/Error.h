// The renderer's addition to the error family of core/Error.h.
#pragma once

#include "core/Error.h"

namespace vitreo::render {

/// A GL failure: no context, a shader that does not compile (with the driver's log), an
/// incomplete framebuffer.
class GlError : public Error {
public:
    using Error::Error;
};

}  // namespace vitreo::render
