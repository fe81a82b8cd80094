// Gray value -> ChainMail material for the 2D demonstration (Schill et al. 1999, section 4: the
// image's gray levels set the material, black rigid, white soft): the limits of one material,
// and the lookup-table file that gives them per gray level.
#pragma once

#include <filesystem>
#include <vector>

#include "core/Material.h"

namespace vitreo {

/// The ChainMail limits of an isotropic material (core::Material::isotropic).
struct MaterialLimits {
    float minDist, maxDist, maxShear;
};
core::Material materialOf(const MaterialLimits& l);

/// One row of a lookup-table file: a gray level and its limits.
struct LutRow {
    int gray;
    MaterialLimits limits;
};

/// Reads a --lut file: one row "GRAY MIN MAX SHEAR" per line (blanks or commas between the
/// fields, '#' starts a comment), GRAY an integer 0..255 strictly increasing from row to row.
/// Throws InputError naming the file and line, IoError when it cannot be read.
std::vector<LutRow> readLut(const std::filesystem::path& file);

/// One material per gray level 0..255: gray levels between two rows interpolate every limit
/// linearly; below the first / above the last row they take that row's limits.
core::MaterialTable tableFromLut(const std::vector<LutRow>& rows);

}  // namespace vitreo
