// The memory budget: --max-memory values parsed as a user writes them, and estimates above the
// budget refused with the estimate, the budget and where it comes from.
#include <gtest/gtest.h>

#include "core/Error.h"
#include "tools/common/MemoryBudget.h"

namespace vitreo {
namespace {

TEST(MemoryBudget, SizesParseInPowersOf1024) {
    EXPECT_DOUBLE_EQ(parseMemorySize("4G"), 4.0 * (1ull << 30));
    EXPECT_DOUBLE_EQ(parseMemorySize("512M"), 512.0 * (1ull << 20));
    EXPECT_DOUBLE_EQ(parseMemorySize("1.5GiB"), 1.5 * (1ull << 30));
    EXPECT_DOUBLE_EQ(parseMemorySize("800mb"), 800.0 * (1ull << 20));
    EXPECT_DOUBLE_EQ(parseMemorySize("2T"), 2.0 * (1ull << 40));
    EXPECT_DOUBLE_EQ(parseMemorySize("20000000"), 2e7);
    for (const char* bad : {"", "12x", "-1G", "0", "8M", "G", "nanG", "infG", "1e400", "4 G"})
        EXPECT_THROW(parseMemorySize(bad), UsageError) << bad;
    try {
        parseMemorySize("12x");
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("--max-memory '12x'"), std::string::npos) << e.what();
    }
}

TEST(MemoryBudget, EstimatesOverTheBudgetAreRefusedWithBothFigures) {
    EXPECT_NEAR(memoryBudgetBytes(), kDefaultMemoryShare * physicalMemoryBytes(), 1.0);
    setMemoryBudget(parseMemorySize("1G"));
    EXPECT_NO_THROW(checkMemoryNeed(0.9 * (1ull << 30), "scene.json: /x", "a thing", "smaller"));
    try {
        checkMemoryNeed(3.0 * (1ull << 30), "scene.json: /x", "a thing", "make it smaller");
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("scene.json: /x: a thing would need about 3.0 GiB", 0), 0u) << m;
        EXPECT_NE(m.find("budget of 1.0 GiB (set by --max-memory)"), std::string::npos) << m;
        EXPECT_NE(m.find("make it smaller"), std::string::npos) << m;
    }
    setMemoryBudget(std::nullopt);
    EXPECT_NEAR(memoryBudgetBytes(), kDefaultMemoryShare * physicalMemoryBytes(), 1.0);
}

}  // namespace
}  // namespace vitreo
