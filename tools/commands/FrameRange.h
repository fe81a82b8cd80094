// The --frames option of `render` and `simulate`: a range A:B checked against the scene.
#pragma once

#include <utility>

#include "tools/common/Cli.h"

namespace vitreo {

/// Frames [first, last] from --frames (all of the scene's `frames` without it). Throws
/// UsageError when the range leaves the scene's timeline.
std::pair<int, int> frameRange(const ArgParser& parser, int frames);

}  // namespace vitreo
