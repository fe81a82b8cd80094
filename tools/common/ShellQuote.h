// Quoting for POSIX shells: what the Slurm job scripts and the tests' command lines need.
#pragma once

#include <string>
#include <vector>

namespace vitreo {

/// `s` as one word of a POSIX shell command: single-quoted, embedded quotes as '\''.
inline std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

/// The words quoted and joined by spaces.
inline std::string shellJoin(const std::vector<std::string>& words) {
    std::string out;
    for (const std::string& w : words) out += (out.empty() ? "" : " ") + shellQuote(w);
    return out;
}

}  // namespace vitreo
