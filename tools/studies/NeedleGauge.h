// Needle gauges and their outer diameters: the vitrector's size as surgeons name it (20G, 23G,
// 25G, 27G), for the study's `gauge` parameter.
#pragma once

#include <optional>

namespace vitreo {

/// Outer diameter (mm) of a needle gauge (scenes/README.md: 20G 0.9, 23G 0.6, 25G 0.5, 27G 0.4;
/// the rest from the standard Stubs table, 18G-30G). nullopt for a gauge outside the table.
std::optional<double> gaugeDiameterMm(double gauge);
/// The gauge whose diameter is `mm` (nearest), for the default of the gauge parameter.
double gaugeForDiameter(double mm);

}  // namespace vitreo
