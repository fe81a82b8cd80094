#include "tools/common/MemoryBudget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/Error.h"

namespace vitreo {

namespace {

// Set once, from the command line, before any work starts.
std::optional<double> gBudgetFromOption;

// "12.3 GiB", or "456 MiB" under a GiB.
std::string sizeText(double bytes) {
    char text[32];
    if (bytes < double(1ull << 30))
        std::snprintf(text, sizeof text, "%.0f MiB", bytes / double(1ull << 20));
    else
        std::snprintf(text, sizeof text, "%.1f GiB", bytes / double(1ull << 30));
    return text;
}

}  // namespace

double peakRssMb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double physicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0 ? double(pages) * double(pageSize) : 8e9;
}

double memoryBudgetBytes() {
    return gBudgetFromOption ? *gBudgetFromOption : kDefaultMemoryShare * physicalMemoryBytes();
}

void setMemoryBudget(std::optional<double> bytes) {
    gBudgetFromOption = bytes;
}

double parseMemorySize(const std::string& text, const std::string& option) {
    const auto bad = [&](const std::string& why) {
        return UsageError(option + " '" + text + "': " + why);
    };
    std::size_t used = 0;
    double value = 0;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception&) {
        throw bad("expected a size such as 4G, 512M or 1.5GiB");
    }
    std::string unit = text.substr(used);
    for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
    double scale = 0;
    if (unit.empty() || unit == "B") scale = 1;
    const char* prefixes = "KMGT";
    for (int i = 0; i < 4; ++i) {
        const std::string p(1, prefixes[i]);
        if (unit == p || unit == p + "B" || unit == p + "IB") scale = std::pow(1024.0, i + 1);
    }
    if (scale == 0 || !std::isfinite(value) || value <= 0)
        throw bad("expected a size such as 4G, 512M or 1.5GiB");
    const double bytes = value * scale;
    if (bytes < double(16 << 20)) throw bad("expected at least 16M");
    return bytes;
}

void checkMemoryNeed(double bytes, const std::string& where, const std::string& what,
                     const std::string& remedy) {
    const double budget = memoryBudgetBytes();
    if (bytes <= budget) return;
    char share[16];
    std::snprintf(share, sizeof share, "%.0f %%", kDefaultMemoryShare * 100);
    const std::string whose = gBudgetFromOption
                                  ? std::string("set by --max-memory")
                                  : std::string(share) + " of this machine's " +
                                        sizeText(physicalMemoryBytes()) + "; --max-memory sets it";
    throw InputError(where + ": " + what + " would need about " + sizeText(bytes) +
                     " of memory, more than the budget of " + sizeText(budget) + " (" + whose +
                     "); " + remedy);
}

}  // namespace vitreo
