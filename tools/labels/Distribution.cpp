// Parsing the distributions and drawing from them.
#include "tools/labels/Distribution.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/Error.h"

namespace vitreo {

namespace {

std::vector<double> numbers(const std::string& list, char sep, const std::string& what,
                            const std::string& text) {
    std::vector<double> out;
    std::stringstream in(list);
    for (std::string item; std::getline(in, item, sep);) {
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (item.empty() || used != item.size() || !std::isfinite(v))
            throw UsageError(what + ": '" + text + "': expected numbers, got '" + item + "'");
        out.push_back(v);
    }
    if (!list.empty() && list.back() == sep)
        throw UsageError(what + ": '" + text + "': expected a number after the last '" +
                         std::string(1, sep) + "'");
    return out;
}

std::uint64_t splitMix(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

}  // namespace

Distribution parseDistribution(const std::string& text, const std::string& what) {
    const std::string forms = "expected uniform:A:B, normal:MEAN:SD or choice:V1,V2,...";
    const std::size_t colon = text.find(':');
    if (colon == std::string::npos) throw UsageError(what + ": '" + text + "': " + forms);
    const std::string kind = text.substr(0, colon), rest = text.substr(colon + 1);
    Distribution d;
    if (kind == "choice") {
        d.kind = Distribution::Kind::Choice;
        d.choices = numbers(rest, ',', what, text);
        if (d.choices.empty()) throw UsageError(what + ": '" + text + "': no choices");
        return d;
    }
    if (kind != "uniform" && kind != "normal")
        throw UsageError(what + ": '" + text + "': " + forms);
    const std::vector<double> ab = numbers(rest, ':', what, text);
    if (ab.size() != 2)
        throw UsageError(what + ": '" + text + "': expected two numbers after '" + kind + ":'");
    d.kind = kind == "uniform" ? Distribution::Kind::Uniform : Distribution::Kind::Normal;
    d.a = ab[0], d.b = ab[1];
    if (d.kind == Distribution::Kind::Uniform && d.b < d.a)
        throw UsageError(what + ": '" + text + "': uniform needs A <= B");
    if (d.kind == Distribution::Kind::Normal && d.b < 0)
        throw UsageError(what + ": '" + text + "': normal needs SD >= 0");
    return d;
}

FrameRandom::FrameRandom(std::uint64_t seed, std::uint64_t frame) {
    // Two rounds mix the seed and the frame so that neighbouring seeds and frames give
    // unrelated streams.
    std::uint64_t s = seed;
    const std::uint64_t a = splitMix(s);
    std::uint64_t f = frame ^ a;
    mState = splitMix(f);
}

std::uint64_t FrameRandom::next() {
    return splitMix(mState);
}

double FrameRandom::uniform() {
    return double(next() >> 11) * 0x1.0p-53;
}

double FrameRandom::normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: the logarithm stays finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double draw(const Distribution& d, FrameRandom& random) {
    switch (d.kind) {
        case Distribution::Kind::Uniform:
            return d.a + (d.b - d.a) * random.uniform();
        case Distribution::Kind::Normal:
            return d.a + d.b * random.normal();
        case Distribution::Kind::Choice:
            return d.choices[std::size_t(random.uniform() * double(d.choices.size()))];
    }
    return d.a;
}

}  // namespace vitreo
