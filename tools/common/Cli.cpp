#include "tools/common/Cli.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <sstream>

#include "core/Error.h"

namespace vitreo {

ArgParser::ArgParser(std::string program, std::string summary)
    : mProgram(std::move(program)), mSummary(std::move(summary)) {
    flag({"-h", "--help"}, "show this help and exit");
}

ArgParser& ArgParser::positional(std::string name, std::string help, bool required) {
    Spec s;
    s.names = {std::move(name)};
    s.help = std::move(help);
    s.isPositional = true;
    s.required = required;
    mSpecs.push_back(std::move(s));
    return *this;
}

ArgParser& ArgParser::option(std::vector<std::string> names, std::string metavar, std::string help,
                             std::optional<std::string> defaultValue, bool repeatable) {
    Spec s;
    s.names = std::move(names);
    s.metavar = std::move(metavar);
    s.help = std::move(help);
    s.defaultValue = std::move(defaultValue);
    s.repeatable = repeatable;
    mSpecs.push_back(std::move(s));
    return *this;
}

ArgParser& ArgParser::flag(std::vector<std::string> names, std::string help) {
    Spec s;
    s.names = std::move(names);
    s.help = std::move(help);
    mSpecs.push_back(std::move(s));
    return *this;
}

ArgParser& ArgParser::epilog(std::string text) {
    mEpilog = std::move(text);
    return *this;
}

const ArgParser::Spec* ArgParser::lookup(const std::string& name) const {
    for (const Spec& s : mSpecs)
        for (const std::string& n : s.names)
            if (n == name) return &s;
    return nullptr;
}

const ArgParser::Spec& ArgParser::spec(const std::string& name) const {
    const Spec* s = lookup(name);
    if (!s) throw std::logic_error("ArgParser: undeclared option '" + name + "'");
    return *s;
}

bool ArgParser::parse(const std::vector<std::string>& args) {
    mValues.clear();
    std::vector<const Spec*> positionals;
    for (const Spec& s : mSpecs)
        if (s.isPositional) positionals.push_back(&s);
    std::size_t nextPositional = 0;
    bool onlyPositionals = false;

    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        const bool looksLikeOption =
            !onlyPositionals && arg.size() > 1 && arg[0] == '-' &&
            !(std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.');
        if (!onlyPositionals && arg == "--") {
            onlyPositionals = true;
            continue;
        }
        if (looksLikeOption) {
            std::string name = arg, value;
            bool inlineValue = false;
            if (auto eq = arg.find('='); eq != std::string::npos) {
                name = arg.substr(0, eq);
                value = arg.substr(eq + 1);
                inlineValue = true;
            }
            const Spec* s = lookup(name);
            if (!s || s->isPositional)
                throw UsageError(mProgram + ": unknown option '" + name + "'");
            if (key(*s) == "-h") {
                std::cout << help();
                return false;
            }
            if (s->metavar.empty()) {
                if (inlineValue) throw UsageError(mProgram + ": " + name + " takes no value");
                value = "1";
            } else if (!inlineValue) {
                if (i + 1 >= args.size())
                    throw UsageError(mProgram + ": " + name + " expects " + s->metavar);
                value = args[++i];
            }
            if (!s->repeatable && has(key(*s)))
                throw UsageError(mProgram + ": " + name + " given more than once");
            mValues.emplace_back(key(*s), value);
            continue;
        }
        if (nextPositional >= positionals.size())
            throw UsageError(mProgram + ": unexpected argument '" + arg + "'");
        mValues.emplace_back(key(*positionals[nextPositional++]), arg);
    }
    for (std::size_t p = nextPositional; p < positionals.size(); ++p)
        if (positionals[p]->required)
            throw UsageError(mProgram + ": missing argument " + key(*positionals[p]));
    return true;
}

std::string ArgParser::help() const {
    std::ostringstream out;
    out << "usage: " << mProgram;
    for (const Spec& s : mSpecs)
        if (s.isPositional)
            out << (s.required ? " " : " [") << s.names[0] << (s.required ? "" : "]");
    out << " [options]\n\n" << mSummary << "\n";
    auto row = [&](const std::string& left, const Spec& s) {
        out << "  " << left;
        if (left.size() < 26)
            out << std::string(26 - left.size(), ' ');
        else
            out << "\n  " << std::string(26, ' ');
        out << s.help;
        if (s.defaultValue && !s.defaultValue->empty())
            out << " (default: " << *s.defaultValue << ")";
        if (s.repeatable) out << " (repeatable)";
        out << "\n";
    };
    bool anyPositional = false;
    for (const Spec& s : mSpecs)
        if (s.isPositional) {
            if (!anyPositional) out << "\narguments:\n";
            anyPositional = true;
            row(s.names[0], s);
        }
    out << "\noptions:\n";
    for (const Spec& s : mSpecs) {
        if (s.isPositional) continue;
        std::string left;
        for (std::size_t i = 0; i < s.names.size(); ++i) left += (i ? ", " : "") + s.names[i];
        if (!s.metavar.empty()) left += " " + s.metavar;
        row(left, s);
    }
    if (!mEpilog.empty()) out << "\n" << mEpilog << (mEpilog.back() == '\n' ? "" : "\n");
    return out.str();
}

bool ArgParser::has(const std::string& name) const {
    const std::string k = key(spec(name));
    return std::any_of(mValues.begin(), mValues.end(),
                       [&](const auto& kv) { return kv.first == k; });
}

std::optional<std::string> ArgParser::find(const std::string& name) const {
    const Spec& s = spec(name);
    for (const auto& [k, v] : mValues)
        if (k == key(s)) return v;
    return s.defaultValue;
}

std::string ArgParser::get(const std::string& name) const {
    if (auto v = find(name)) return *v;
    throw UsageError(mProgram + ": missing " + name);
}

std::vector<std::string> ArgParser::getAll(const std::string& name) const {
    const std::string k = key(spec(name));
    std::vector<std::string> out;
    for (const auto& [kk, v] : mValues)
        if (kk == k) out.push_back(v);
    return out;
}

long ArgParser::getInt(const std::string& name, long minValue, long maxValue) const {
    return toInt(get(name), mProgram + " " + name, minValue, maxValue);
}

double ArgParser::getDouble(const std::string& name, double minValue, double maxValue) const {
    return toDouble(get(name), mProgram + " " + name, minValue, maxValue);
}

long ArgParser::toInt(const std::string& text, const std::string& what, long minValue,
                      long maxValue) {
    long value = 0;
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc() || ptr != end)
        throw UsageError(what + ": expected an integer, got '" + text + "'");
    if (value < minValue || value > maxValue)
        throw UsageError(what + ": expected an integer in [" + std::to_string(minValue) + ", " +
                         std::to_string(maxValue) + "], got " + text);
    return value;
}

double ArgParser::toDouble(const std::string& text, const std::string& what, double minValue,
                           double maxValue) {
    double value = 0;
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value))
        throw UsageError(what + ": expected a finite number, got '" + text + "'");
    if (value < minValue || value > maxValue) {
        std::ostringstream msg;
        msg << what << ": expected a number in [" << minValue << ", " << maxValue << "], got "
            << text;
        throw UsageError(msg.str());
    }
    return value;
}

std::vector<double> ArgParser::toDoubles(const std::string& text, const std::string& what,
                                         std::size_t count) {
    std::vector<double> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        out.push_back(toDouble(text.substr(start, comma - start), what, -1e30, 1e30));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (out.size() != count)
        throw UsageError(what + ": expected " + std::to_string(count) +
                         " comma-separated numbers, got '" + text + "'");
    return out;
}

std::pair<int, int> ArgParser::toSize(const std::string& text, const std::string& what) {
    const std::size_t x = text.find('x');
    if (x == std::string::npos)
        throw UsageError(what + ": expected WIDTHxHEIGHT (e.g. 640x480), got '" + text + "'");
    return {static_cast<int>(toInt(text.substr(0, x), what + " width", 1, 16384)),
            static_cast<int>(toInt(text.substr(x + 1), what + " height", 1, 16384))};
}

std::pair<int, int> ArgParser::toRange(const std::string& text, const std::string& what) {
    const std::size_t colon = text.find(':');
    const int first = static_cast<int>(toInt(text.substr(0, colon), what, 0, 1 << 24));
    const int last = colon == std::string::npos
                         ? first
                         : static_cast<int>(toInt(text.substr(colon + 1), what, 0, 1 << 24));
    if (last < first)
        throw UsageError(what + ": expected FIRST:LAST with FIRST <= LAST, got '" + text + "'");
    return {first, last};
}

}  // namespace vitreo
