// Typed errors of vitreo_core.
#pragma once

#include <stdexcept>

namespace vitreo::core {

/// Invalid input to a core algorithm (an empty grid, a material with min > max, a NaN target).
/// Thrown before anything is modified.
class ValueError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
    ~ValueError() override;
};

}  // namespace vitreo::core
