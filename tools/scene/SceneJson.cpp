#include "tools/scene/SceneJson.h"

#include <cmath>
#include <sstream>

#include "core/Error.h"
#include "tools/common/ReadFile.h"
#include "tools/scene/JsonStructure.h"

namespace vitreo {

namespace {

std::string describe(const nlohmann::json& v) {
    if (v.is_null()) return "null";
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return std::string(v.type_name()) + " " + s;
}

// nlohmann reports a byte offset; users want line and column.
std::pair<std::size_t, std::size_t> lineColumn(const std::string& text, std::size_t byte) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return {line, column};
}

}  // namespace

nlohmann::json parseJsonText(const std::string& text, const std::string& fileName) {
    checkJsonStructure(text, fileName);
    try {
        return nlohmann::json::parse(text, nullptr, true, /*ignore_comments=*/true);
    } catch (const nlohmann::json::parse_error& e) {
        const std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;
        auto [line, column] = lineColumn(text, byte);
        std::string what = e.what();
        // Keep nlohmann's explanation, drop its "[json.exception.parse_error.101] parse error at
        // line 3, column 5:" prefix, which repeats the place.
        if (auto colon = what.find(": syntax error"); colon != std::string::npos)
            what = what.substr(colon + 2);
        throw InputError(fileName + ":" + std::to_string(line) + ":" + std::to_string(column) +
                         ": invalid JSON: " + what);
    } catch (const nlohmann::json::exception& e) {
        // Found while parsing but carrying no position (a number such as 1e400 that overflows
        // a double): the message quotes the token, which places it.
        std::string what = e.what();
        if (auto bracket = what.find("] "); bracket != std::string::npos)
            what = what.substr(bracket + 2);
        std::string place;
        const auto q0 = what.find('\''), q1 = what.rfind('\'');
        if (q0 != std::string::npos && q1 > q0) {
            const std::size_t at = text.find(what.substr(q0 + 1, q1 - q0 - 1));
            if (at != std::string::npos) {
                auto [line, column] = lineColumn(text, at);
                place = ":" + std::to_string(line) + ":" + std::to_string(column);
            }
        }
        throw InputError(fileName + place + ": invalid JSON: " + what +
                         (e.id == 406 ? " (expected a number a double can hold)" : ""));
    }
}

nlohmann::json parseJsonFile(const std::filesystem::path& file) {
    // Scene files are kilobytes; the cap turns a wrong argument (a device, a huge file) into
    // an error instead of a long read.
    constexpr std::uintmax_t kMaxJsonBytes = std::uintmax_t(64) << 20;
    return parseJsonText(readFileText(file, kMaxJsonBytes), file.string());
}

JsonObject::JsonObject(const nlohmann::json& value, std::string file, std::string pointer)
    : mValue(&value), mFile(std::move(file)), mPointer(std::move(pointer)) {
    if (!value.is_object())
        throw InputError(mFile + ": " + (mPointer.empty() ? "/" : mPointer) +
                         ": expected an object, got " + describe(value));
}

std::string JsonObject::where(const std::string& key) const {
    return mFile + ": " + mPointer + "/" + key;
}

void JsonObject::fail(const std::string& key, const std::string& expected) const {
    std::string got = "missing";
    if (mValue->contains(key)) got = describe((*mValue)[key]);
    throw InputError(where(key) + ": expected " + expected + ", got " + got);
}

bool JsonObject::has(const std::string& key) const {
    return mValue->contains(key);
}

const nlohmann::json& JsonObject::raw(const std::string& key) {
    mRead.insert(key);
    if (!mValue->contains(key)) fail(key, "a value");
    return (*mValue)[key];
}

double JsonObject::number(const std::string& key, std::optional<double> fallback, double lo,
                          double hi) {
    mRead.insert(key);
    std::ostringstream expected;
    expected << "a number in [" << lo << ", " << hi << "]";
    if (!mValue->contains(key)) {
        if (fallback) return *fallback;
        fail(key, expected.str());
    }
    const nlohmann::json& v = (*mValue)[key];
    if (!v.is_number()) fail(key, expected.str());
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) fail(key, expected.str());
    return d;
}

int JsonObject::integer(const std::string& key, std::optional<int> fallback, int lo, int hi) {
    mRead.insert(key);
    const std::string expected =
        "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!mValue->contains(key)) {
        if (fallback) return *fallback;
        fail(key, expected);
    }
    const nlohmann::json& v = (*mValue)[key];
    if (!v.is_number_integer() &&
        !(v.is_number() && std::floor(v.get<double>()) == v.get<double>()))
        fail(key, expected);
    const double d = v.get<double>();
    if (d < lo || d > hi) fail(key, expected);
    return static_cast<int>(d);
}

bool JsonObject::boolean(const std::string& key, std::optional<bool> fallback) {
    mRead.insert(key);
    if (!mValue->contains(key)) {
        if (fallback) return *fallback;
        fail(key, "true or false");
    }
    const nlohmann::json& v = (*mValue)[key];
    if (!v.is_boolean()) fail(key, "true or false");
    return v.get<bool>();
}

std::string JsonObject::string(const std::string& key, std::optional<std::string> fallback,
                               const std::vector<std::string>& allowed) {
    mRead.insert(key);
    std::string expected = "a string";
    if (!allowed.empty()) {
        expected = "one of";
        for (std::size_t i = 0; i < allowed.size(); ++i)
            expected += (i ? ", \"" : " \"") + allowed[i] + "\"";
    }
    if (!mValue->contains(key)) {
        if (fallback) return *fallback;
        fail(key, expected);
    }
    const nlohmann::json& v = (*mValue)[key];
    if (!v.is_string()) fail(key, expected);
    std::string s = v.get<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end())
        fail(key, expected);
    return s;
}

Eigen::Vector3d JsonObject::vec3(const std::string& key, std::optional<Eigen::Vector3d> fallback,
                                 double lo, double hi) {
    mRead.insert(key);
    std::ostringstream expected;
    expected << "an array of 3 numbers in [" << lo << ", " << hi << "]";
    if (!mValue->contains(key)) {
        if (fallback) return *fallback;
        fail(key, expected.str());
    }
    const nlohmann::json& v = (*mValue)[key];
    if (!v.is_array() || v.size() != 3) fail(key, expected.str());
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
        if (!v[i].is_number()) fail(key, expected.str());
        out[i] = v[i].get<double>();
        if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi) fail(key, expected.str());
    }
    return out;
}

Eigen::Vector3d JsonObject::direction(const std::string& key,
                                      std::optional<Eigen::Vector3d> fallback) {
    Eigen::Vector3d d = vec3(key, fallback);
    if (d.norm() < 1e-9) fail(key, "a non-zero direction");
    return d.normalized();
}

JsonObject JsonObject::object(const std::string& key) {
    mRead.insert(key);
    if (!mValue->contains(key)) fail(key, "an object");
    if (!(*mValue)[key].is_object()) fail(key, "an object");
    return JsonObject((*mValue)[key], mFile, mPointer + "/" + key);
}

std::optional<JsonObject> JsonObject::optionalObject(const std::string& key) {
    if (!mValue->contains(key)) {
        mRead.insert(key);
        return std::nullopt;
    }
    return object(key);
}

std::vector<JsonObject> JsonObject::objects(const std::string& key, bool required,
                                            std::size_t minCount, std::size_t maxCount) {
    mRead.insert(key);
    std::vector<JsonObject> out;
    const std::string expected =
        "an array of " + std::to_string(minCount) + " to " + std::to_string(maxCount) + " objects";
    if (!mValue->contains(key)) {
        if (required) fail(key, expected);
        return out;
    }
    const nlohmann::json& v = (*mValue)[key];
    if (!v.is_array()) fail(key, expected);
    if (v.size() < minCount || v.size() > maxCount)
        throw InputError(where(key) + ": expected " + expected + ", got " +
                         std::to_string(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i)
        out.emplace_back(v[i], mFile, mPointer + "/" + key + "/" + std::to_string(i));
    return out;
}

void JsonObject::finish() const {
    for (const auto& [key, value] : mValue->items()) {
        (void)value;
        if (!mRead.count(key))
            throw InputError(where(key) +
                             ": unknown key (check the spelling; see scenes/scene.schema.json)");
    }
}

}  // namespace vitreo
