#include "tools/scene/JsonStructure.h"

#include <map>
#include <vector>

#include "core/Error.h"

namespace vitreo {

namespace {

struct Place {
    std::size_t line = 1, column = 1;
    std::string text() const { return std::to_string(line) + ":" + std::to_string(column); }
};

// One open array or object; an object remembers its keys and where each was first written.
struct Container {
    bool object = false;
    std::map<std::string, Place> keys;
};

class Scanner {
public:
    Scanner(const std::string& text, const std::string& fileName, int maxDepth)
        : mText(text), mFile(fileName), mMaxDepth(maxDepth) {}

    void run() {
        while (mPos < mText.size()) {
            const char c = mText[mPos];
            if (c == '"') {
                string();
            } else if (c == '/' && next() == '/') {
                while (mPos < mText.size() && mText[mPos] != '\n') advance();
            } else if (c == '/' && next() == '*') {
                advance(), advance();
                while (mPos < mText.size() && !(mText[mPos] == '*' && next() == '/')) advance();
                advance(), advance();
            } else if (c == '{' || c == '[') {
                if (int(mStack.size()) >= mMaxDepth)
                    fail(mPlace, "arrays and objects nested deeper than " +
                                     std::to_string(mMaxDepth) + " levels (expected at most " +
                                     std::to_string(mMaxDepth) + ")");
                mStack.push_back(Container{c == '{', {}});
                advance();
            } else if (c == '}' || c == ']') {
                if (!mStack.empty()) mStack.pop_back();
                advance();
            } else {
                advance();
            }
        }
    }

private:
    char next() const { return mPos + 1 < mText.size() ? mText[mPos + 1] : '\0'; }

    void advance() {
        if (mPos >= mText.size()) return;
        if (mText[mPos] == '\n') {
            ++mPlace.line;
            mPlace.column = 1;
        } else {
            ++mPlace.column;
        }
        ++mPos;
    }

    // A string token; when it stands where a key does (in an object, before a colon), checks
    // that its object has not seen it yet.
    void string() {
        const Place start = mPlace;
        advance();
        const std::size_t from = mPos;
        while (mPos < mText.size() && mText[mPos] != '"' && mText[mPos] != '\n') {
            if (mText[mPos] == '\\') advance();
            advance();
        }
        const std::string raw = mText.substr(from, mPos - from);
        advance();
        if (mStack.empty() || !mStack.back().object || !colonFollows()) return;
        auto [it, inserted] = mStack.back().keys.emplace(raw, start);
        if (!inserted)
            fail(start, "key \"" + raw + "\" appears twice in one object (first at " +
                            it->second.text() + "; expected each key once)");
    }

    // Whether the next token, past blanks and comments, is ':' (without consuming anything).
    bool colonFollows() const {
        std::size_t i = mPos;
        while (i < mText.size()) {
            const char c = mText[i];
            if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
                ++i;
            } else if (c == '/' && i + 1 < mText.size() && mText[i + 1] == '/') {
                while (i < mText.size() && mText[i] != '\n') ++i;
            } else if (c == '/' && i + 1 < mText.size() && mText[i + 1] == '*') {
                const std::size_t end = mText.find("*/", i + 2);
                i = end == std::string::npos ? mText.size() : end + 2;
            } else {
                return c == ':';
            }
        }
        return false;
    }

    [[noreturn]] void fail(const Place& at, const std::string& what) const {
        throw InputError(mFile + ":" + at.text() + ": " + what);
    }

    const std::string& mText;
    const std::string& mFile;
    const int mMaxDepth;
    std::size_t mPos = 0;
    Place mPlace;
    std::vector<Container> mStack;
};

// Length of the well-formed UTF-8 sequence at text[i] (RFC 3629: no overlong forms, no
// surrogates, nothing above U+10FFFF), or 0 where the bytes are not one.
std::size_t utf8SequenceLength(const std::string& text, std::size_t i) {
    const auto byte = [&](std::size_t k) {
        return k < text.size() ? static_cast<unsigned char>(text[k]) : 0u;
    };
    const unsigned b0 = byte(i);
    if (b0 < 0x80) return 1;
    std::size_t length = 0;
    unsigned lo = 0x80, hi = 0xBF;  // range of the second byte
    if (b0 >= 0xC2 && b0 <= 0xDF) {
        length = 2;
    } else if (b0 >= 0xE0 && b0 <= 0xEF) {
        length = 3;
        if (b0 == 0xE0) lo = 0xA0;
        if (b0 == 0xED) hi = 0x9F;
    } else if (b0 >= 0xF0 && b0 <= 0xF4) {
        length = 4;
        if (b0 == 0xF0) lo = 0x90;
        if (b0 == 0xF4) hi = 0x8F;
    } else {
        return 0;
    }
    if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
    for (std::size_t k = 2; k < length; ++k)
        if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
    return length;
}

// JSON text is UTF-8 (RFC 8259, section 8.1); a scene's strings end up in messages, file names
// and summary.json, so a byte that is not is refused where it stands.
void checkUtf8(const std::string& text, const std::string& fileName) {
    Place place;
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t length = utf8SequenceLength(text, i);
        if (length == 0)
            throw InputError(fileName + ":" + place.text() +
                             ": a byte that is not UTF-8 (expected UTF-8 text)");
        if (text[i] == '\n') {
            ++place.line;
            place.column = 1;
        } else {
            ++place.column;
        }
        i += length;
    }
}

}  // namespace

void checkJsonStructure(const std::string& text, const std::string& fileName, int maxDepth) {
    checkUtf8(text, fileName);
    Scanner(text, fileName, maxDepth).run();
}

}  // namespace vitreo
