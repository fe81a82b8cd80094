// The distributions of `vitreo dataset --vary NAME=DIST` and the seeded random stream each frame
// draws from: the same seed and frame number give the same values whatever the process or
// the job that renders the frame (the generator and the transforms are written out here,
// not left to a standard library's implementation).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vitreo {

/// uniform:A:B (A <= B), normal:MEAN:SD (SD >= 0) or choice:V1,V2,... (equally likely).
struct Distribution {
    enum class Kind { Uniform, Normal, Choice } kind = Kind::Uniform;
    double a = 0, b = 0;          // uniform's bounds; normal's mean and standard deviation
    std::vector<double> choices;  // choice
};

/// Parses DIST (the text after NAME=). Throws UsageError naming `what` and the expected forms.
Distribution parseDistribution(const std::string& text, const std::string& what);

/// A frame's random stream: SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom
/// number generators", OOPSLA 2014) seeded from the dataset's seed and the frame's number.
class FrameRandom {
public:
    FrameRandom(std::uint64_t seed, std::uint64_t frame);
    std::uint64_t next();
    /// Uniform in [0, 1) with 53 random bits.
    double uniform();
    /// Standard normal (Box-Muller, one value per pair of uniforms).
    double normal();

private:
    std::uint64_t mState;
};

/// One value of `d` from `random`.
double draw(const Distribution& d, FrameRandom& random);

}  // namespace vitreo
