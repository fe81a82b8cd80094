#include "tools/scene/OutputPattern.h"

#include <algorithm>
#include <cctype>

#include "core/Error.h"

namespace vitreo {

namespace {

const char* const kExpected = "a file name with one %04d-style field ending in .png or .exr";

bool endsWith(const std::string& s, const std::string& suffix) {
    if (s.size() < suffix.size()) return false;
    // `suffix` is lower case; `s` may be in any case.
    return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(), [](char lower, char c) {
        return std::tolower(static_cast<unsigned char>(c)) == lower;
    });
}

}  // namespace

OutputPattern::OutputPattern() : OutputPattern("frame_%04d.png") {}

OutputPattern::OutputPattern(const std::string& text) : mText(text) {
    auto fail = [&](const std::string& why) {
        throw ValueError("\"" + text + "\": " + why + " (expected " + kExpected + ")");
    };
    if (text.find('/') != std::string::npos) fail("a folder in the pattern");
    if (text.find('\0') != std::string::npos) fail("a NUL character");
    bool haveField = false;
    std::string* out = &mPrefix;
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '%') {
            *out += text[i];
            continue;
        }
        if (i + 1 < text.size() && text[i + 1] == '%') {
            *out += '%';
            ++i;
            continue;
        }
        // One field: %[0][width]d.
        std::size_t j = i + 1;
        const bool zero = j < text.size() && text[j] == '0';
        if (zero) ++j;
        int width = 0, digits = 0;
        while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) {
            width = width * 10 + (text[j] - '0');
            ++j;
            if (++digits > 1) fail("a field width over 9");
        }
        if (j >= text.size() || text[j] != 'd')
            fail("'" + text.substr(i, std::min<std::size_t>(j - i + 1, 8)) +
                 "' is not an integer field");
        if (haveField) fail("more than one integer field");
        haveField = true;
        mWidth = width;
        mZeroPad = zero;
        out = &mSuffix;
        i = j;
    }
    if (!haveField) fail("no integer field for the frame number");
    if (endsWith(text, ".exr"))
        mLinear = true;
    else if (!endsWith(text, ".png"))
        fail("an unsupported extension");
}

std::string OutputPattern::fileName(int frame) const {
    std::string number = std::to_string(frame);
    if (int(number.size()) < mWidth)
        number.insert(0, std::size_t(mWidth) - number.size(), mZeroPad ? '0' : ' ');
    return mPrefix + number + mSuffix;
}

}  // namespace vitreo
