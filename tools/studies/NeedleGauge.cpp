#include "tools/studies/NeedleGauge.h"

#include <array>
#include <cmath>
#include <utility>

namespace vitreo {

namespace {

// Outer diameters (mm): scenes/README.md for 20, 23, 25 and 27G, the Stubs table for the others.
const std::array<std::pair<int, double>, 13> kGauges{{{18, 1.270},
                                                      {19, 1.067},
                                                      {20, 0.900},
                                                      {21, 0.819},
                                                      {22, 0.718},
                                                      {23, 0.600},
                                                      {24, 0.566},
                                                      {25, 0.500},
                                                      {26, 0.464},
                                                      {27, 0.400},
                                                      {28, 0.362},
                                                      {29, 0.337},
                                                      {30, 0.312}}};

}  // namespace

std::optional<double> gaugeDiameterMm(double gauge) {
    for (const auto& [g, mm] : kGauges)
        if (std::abs(gauge - g) < 1e-9) return mm;
    return std::nullopt;
}

double gaugeForDiameter(double mm) {
    double best = kGauges.front().first;
    for (const auto& [g, d] : kGauges)
        if (std::abs(d - mm) < std::abs(*gaugeDiameterMm(best) - mm)) best = g;
    return best;
}

}  // namespace vitreo
