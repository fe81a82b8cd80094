#include "tools/studies/Sweep.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "core/Error.h"
#include "tools/studies/impl/Numbers.h"

namespace vitreo {

using shadow_impl::formatG;
using shadow_impl::tidy;

namespace {

// A value of a sweep: a finite number within +-1e6 (the messages those of the command line's
// other numbers, tools/common/Cli.cpp).
double sweepNumber(const std::string& text, const std::string& what) {
    constexpr double kMin = -1e6, kMax = 1e6;
    double value = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value))
        throw UsageError(what + ": expected a finite number, got '" + text + "'");
    if (value < kMin || value > kMax) {
        std::ostringstream msg;
        msg << what << ": expected a number in [" << kMin << ", " << kMax << "], got " << text;
        throw UsageError(msg.str());
    }
    return value;
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string part; std::getline(in, part, separator);) parts.push_back(part);
    return parts;
}

// FROM:TO:STEP, inclusive.
std::vector<double> rangeValues(const std::string& spec, const std::string& what) {
    const std::vector<std::string> parts = split(spec, ':');
    if (parts.size() != 3 || spec.back() == ':') throw UsageError(what + ": expected FROM:TO:STEP");
    const double from = sweepNumber(parts[0], what), to = sweepNumber(parts[1], what);
    const double step = sweepNumber(parts[2], what);
    if (step == 0) throw UsageError(what + ": step 0");
    if ((to - from) * step < 0)
        throw UsageError(what + ": empty range (step " + parts[2] + " goes away from " + parts[1] +
                         ")");
    const double n = std::floor((to - from) / step + 1e-9) + 1;
    if (n > kMaxSweepValues)
        throw UsageError(what + ": " + formatG(n) + " values, at most " +
                         std::to_string(kMaxSweepValues));
    std::vector<double> values;
    for (int i = 0; i < int(n); ++i) values.push_back(tidy(from + i * step));
    return values;
}

// V1,V2,... or V.
std::vector<double> listValues(const std::string& spec, const std::string& what) {
    std::vector<double> values;
    for (const std::string& part : split(spec, ',')) {
        if (part.empty()) throw UsageError(what + ": empty value in the list");
        values.push_back(sweepNumber(part, what));
    }
    if (spec.back() == ',') throw UsageError(what + ": empty value in the list");
    if (int(values.size()) > kMaxSweepValues)
        throw UsageError(what + ": more than " + std::to_string(kMaxSweepValues) + " values");
    return values;
}

}  // namespace

Sweep parseSweep(const std::string& text) {
    const std::string what = "--sweep " + text;
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError(what + ": expected NAME=FROM:TO:STEP (or NAME=V1,V2,...)");
    const std::string name = text.substr(0, eq), spec = text.substr(eq + 1);
    const auto param = findStudyParam(name);
    if (!param)
        throw UsageError(what + ": unknown parameter '" + name + "' (known: " + studyParamNames() +
                         ")");
    if (spec.empty()) throw UsageError(what + ": empty range");
    const bool range = spec.find(':') != std::string::npos;
    return {*param, text, range ? rangeValues(spec, what) : listValues(spec, what)};
}

std::vector<StudyConfig> expandSweeps(const StudySetup& setup, const std::vector<Sweep>& sweeps) {
    double total = 1;
    for (std::size_t i = 0; i < sweeps.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j)
            if (sweeps[j].param == sweeps[i].param)
                throw UsageError("--sweep " + sweeps[i].text + ": " +
                                 studyParamInfo(sweeps[i].param).name + " is swept twice");
        total *= double(sweeps[i].values.size());
    }
    if (total > kMaxConfigs)
        throw UsageError("--sweep: " + formatG(total) + " configurations, at most " +
                         std::to_string(kMaxConfigs));
    std::vector<StudyConfig> out;
    for (int index = 0; index < int(total); ++index) {
        StudyConfig c{index, setup.defaults};
        int rest = index;
        for (const Sweep& s : sweeps) {
            const int n = int(s.values.size());
            at(c.values, s.param) = s.values[std::size_t(rest % n)];
            rest /= n;
        }
        out.push_back(c);
    }
    return out;
}

}  // namespace vitreo
