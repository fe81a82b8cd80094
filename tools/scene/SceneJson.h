// Strict reading of JSON scene files: every error names the file and the place (line:column for
// syntax errors, a JSON pointer such as /instruments/1/gauge for values) and what was expected;
// unknown keys (typos) are errors too.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace vitreo {

/// Parses JSON with // and /* */ comments. Throws InputError "FILE:LINE:COL: ..." on a syntax
/// error and IoError when the file cannot be read.
nlohmann::json parseJsonFile(const std::filesystem::path& file);
nlohmann::json parseJsonText(const std::string& text, const std::string& fileName);

/// A view of one JSON object that records which keys were read, so `finish()` can reject the
/// rest as unknown. Values are checked for type and range as they are read.
class JsonObject {
public:
    JsonObject(const nlohmann::json& value, std::string file, std::string pointer);

    bool has(const std::string& key) const;
    const nlohmann::json& raw(const std::string& key);

    double number(const std::string& key, std::optional<double> fallback, double lo, double hi);
    int integer(const std::string& key, std::optional<int> fallback, int lo, int hi);
    bool boolean(const std::string& key, std::optional<bool> fallback);
    std::string string(const std::string& key, std::optional<std::string> fallback,
                       const std::vector<std::string>& allowed = {});
    Eigen::Vector3d vec3(const std::string& key, std::optional<Eigen::Vector3d> fallback,
                         double lo = -1e6, double hi = 1e6);
    /// A unit direction (normalised; zero length is an error).
    Eigen::Vector3d direction(const std::string& key, std::optional<Eigen::Vector3d> fallback);
    JsonObject object(const std::string& key);
    std::optional<JsonObject> optionalObject(const std::string& key);
    /// The elements of an array of objects, between minCount and maxCount of them (a bound
    /// on the work each element costs later).
    std::vector<JsonObject> objects(const std::string& key, bool required, std::size_t minCount,
                                    std::size_t maxCount);

    /// Throws for the first key that was never read.
    void finish() const;

    [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
    std::string where(const std::string& key) const;
    const std::string& file() const { return mFile; }
    const std::string& pointer() const { return mPointer; }

private:
    const nlohmann::json* mValue;
    std::string mFile, mPointer;
    std::set<std::string> mRead;
};

}  // namespace vitreo
