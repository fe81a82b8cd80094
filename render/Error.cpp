#include "render/Error.h"

namespace vitreo::render {

GlError::~GlError() = default;  // anchor the vtables in this file
RenderError::~RenderError() = default;

}  // namespace vitreo::render
