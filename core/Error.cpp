#include "core/Error.h"

namespace vitreo::core {

ValueError::~ValueError() = default;  // anchors the vtable in this file

}  // namespace vitreo::core
