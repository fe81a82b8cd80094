// What nlohmann's parser accepts but a scene must not hold: bytes that are not UTF-8, nesting
// deep enough to exhaust the stack of whatever walks the value later, and the same key twice in
// one object (the parser keeps the last, silently: a trap for the person editing the file).
#pragma once

#include <string>

namespace vitreo {

/// The deepest nesting of arrays and objects a scene file may have; the format needs 5.
inline constexpr int kMaxJsonDepth = 64;

/// Scans `text` (JSON with // and /* */ comments) and throws InputError "FILE:LINE:COL: ..."
/// for a byte that is not UTF-8, nesting deeper than `maxDepth` or a key repeated in one object.
/// Syntax errors are left to the parser.
void checkJsonStructure(const std::string& text, const std::string& fileName,
                        int maxDepth = kMaxJsonDepth);

}  // namespace vitreo
