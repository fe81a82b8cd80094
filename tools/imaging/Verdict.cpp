#include "tools/imaging/Verdict.h"

namespace vitreo::diff {

const char* toString(Verdict v) {
    switch (v) {
        case Verdict::Pass:
            return "pass";
        case Verdict::Warn:
            return "warn";
        case Verdict::Fail:
            return "fail";
        case Verdict::Mismatch:
            return "mismatch";
        case Verdict::Unreadable:
            return "unreadable";
    }
    return "?";
}

Verdict judge(const Metrics& m, const Thresholds& t) {
    const double n = static_cast<double>(m.pixels);
    if (m.failPixels > t.failPercent / 100.0 * n || m.maxError > t.hardFail) return Verdict::Fail;
    if (m.warnPixels > t.warnPercent / 100.0 * n || m.maxError > t.hardWarn) return Verdict::Warn;
    return Verdict::Pass;
}

}  // namespace vitreo::diff
