// The file name of each rendered frame: a pattern such as "frame_%04d.png" with one
// printf-style integer field. The frame number is substituted as text; the pattern never
// reaches printf, so no user text is ever a format string.
#pragma once

#include <string>

namespace vitreo {

class OutputPattern {
public:
    /// The default, "frame_%04d.png".
    OutputPattern();
    /// Parses a pattern: a file name (no folder) holding exactly one integer field (`%d`, or
    /// `%Nd` / `%0Nd` with a width N of 1 to 9), `%%` for a literal percent sign, and ending in
    /// `.png` or `.exr`. Throws ValueError saying what is wrong and what was expected.
    explicit OutputPattern(const std::string& text);

    /// The file name of `frame` (>= 0): the field replaced by the number, zero- or
    /// space-padded to the field's width as printf would.
    std::string fileName(int frame) const;
    /// The pattern as written.
    const std::string& text() const { return mText; }
    /// True for ".exr" (linear float RGBA), false for ".png" (8-bit sRGB RGBA).
    bool linear() const { return mLinear; }

private:
    std::string mText, mPrefix, mSuffix;
    int mWidth = 0;
    bool mZeroPad = false;
    bool mLinear = false;
};

}  // namespace vitreo
