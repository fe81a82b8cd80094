#include "tools/commands/FrameRange.h"

#include <string>

#include "core/Error.h"

namespace vitreo {

std::pair<int, int> frameRange(const ArgParser& p, int frames) {
    if (!p.has("--frames")) return {0, frames - 1};
    auto range = ArgParser::toRange(p.get("--frames"), "--frames");
    if (range.second >= frames)
        throw UsageError("--frames " + p.get("--frames") +
                         ": the scene has frames 0:" + std::to_string(frames - 1));
    return range;
}

}  // namespace vitreo
