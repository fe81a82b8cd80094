// A small declarative command-line parser for the vitreo subcommands.
//
// Options are declared with their names (any spelling: "-o", "--frames", or vdb_render's
// single-dash "-res"), a metavariable and a help text, so --help documents every option and
// every malformed command line becomes one UsageError line naming the option and what it wanted.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vitreo {

class ArgParser {
public:
    ArgParser(std::string program, std::string summary);

    /// A positional argument; optional ones must come after required ones.
    ArgParser& positional(std::string name, std::string help, bool required = true);
    /// An option that takes a value. `names` lists its spellings, e.g. {"-o", "--output"}.
    ArgParser& option(std::vector<std::string> names, std::string metavar, std::string help,
                      std::optional<std::string> defaultValue = std::nullopt,
                      bool repeatable = false);
    /// An option without a value.
    ArgParser& flag(std::vector<std::string> names, std::string help);
    /// Free text appended to --help (examples, notes).
    ArgParser& epilog(std::string text);

    /// Parses `args` (without the program and subcommand names). Returns false when --help was
    /// asked for (the help text has then been printed to stdout). Throws UsageError.
    bool parse(const std::vector<std::string>& args);

    std::string help() const;

    bool has(const std::string& name) const;
    /// The value of an option or positional (its default when not given). Throws UsageError
    /// when it has neither.
    std::string get(const std::string& name) const;
    std::optional<std::string> find(const std::string& name) const;
    std::vector<std::string> getAll(const std::string& name) const;

    long getInt(const std::string& name, long minValue, long maxValue) const;
    double getDouble(const std::string& name, double minValue, double maxValue) const;

    /// Converters, also usable on values obtained otherwise. `what` names the option in errors.
    static long toInt(const std::string& text, const std::string& what, long minValue,
                      long maxValue);
    static double toDouble(const std::string& text, const std::string& what, double minValue,
                           double maxValue);
    /// "A,B,C" -> n finite numbers.
    static std::vector<double> toDoubles(const std::string& text, const std::string& what,
                                         std::size_t count);
    /// "WxH" with 1 <= W, H <= 16384.
    static std::pair<int, int> toSize(const std::string& text, const std::string& what);
    /// "A:B" (inclusive) or "A" -> [A, B] with 0 <= A <= B.
    static std::pair<int, int> toRange(const std::string& text, const std::string& what);

private:
    struct Spec {
        std::vector<std::string> names;
        std::string metavar;  // empty for flags
        std::string help;
        std::optional<std::string> defaultValue;
        bool repeatable = false;
        bool isPositional = false;
        bool required = false;
    };
    const Spec* lookup(const std::string& name) const;
    const Spec& spec(const std::string& name) const;
    static std::string key(const Spec& s) { return s.names.front(); }

    std::string mProgram, mSummary, mEpilog;
    std::vector<Spec> mSpecs;
    std::vector<std::pair<std::string, std::string>> mValues;  // key -> value, in order
};

}  // namespace vitreo
