// ArgParser: every malformed command line is a UsageError; values convert strictly.
#include <gtest/gtest.h>

#include "core/Error.h"
#include "tools/common/Cli.h"

using vitreo::ArgParser;
using vitreo::UsageError;

namespace {
ArgParser makeParser() {
    ArgParser p("vitreo test", "a test parser");
    p.positional("SCENE", "scene file", false)
        .option({"-o", "--output"}, "DIR", "output folder", "out")
        .option({"--frames"}, "A:B", "frame range")
        .option({"--sweep"}, "NAME=FROM:TO:STEP", "sweep", std::nullopt, true)
        .flag({"--quiet"}, "no progress");
    return p;
}
}  // namespace

TEST(ArgParser, ParsesOptionsPositionalsAndDefaults) {
    ArgParser p = makeParser();
    ASSERT_TRUE(p.parse(
        {"scene.json", "--frames=3:7", "--sweep", "a=1:2:1", "--sweep", "b=0:1:1", "--quiet"}));
    EXPECT_EQ(p.get("SCENE"), "scene.json");
    EXPECT_EQ(p.get("-o"), "out");
    EXPECT_EQ(ArgParser::toRange(p.get("--frames"), "--frames"), std::make_pair(3, 7));
    EXPECT_EQ(p.getAll("--sweep").size(), 2u);
    EXPECT_TRUE(p.has("--quiet"));
    EXPECT_FALSE(p.has("--output"));
}

TEST(ArgParser, RejectsMalformedInput) {
    ArgParser p = makeParser();
    EXPECT_THROW(p.parse({"--bogus"}), UsageError);
    EXPECT_THROW(p.parse({"--frames"}), UsageError);
    EXPECT_THROW(p.parse({"a", "b"}), UsageError);
    EXPECT_THROW(p.parse({"-o", "x", "-o", "y"}), UsageError);
    EXPECT_THROW(ArgParser::toRange("x", "--frames"), UsageError);
    EXPECT_THROW(ArgParser::toRange("7:3", "--frames"), UsageError);
    EXPECT_THROW(ArgParser::toSize("640", "--size"), UsageError);
    EXPECT_THROW(ArgParser::toSize("0x480", "--size"), UsageError);
    EXPECT_THROW(ArgParser::toDouble("nan", "x", -1, 1), UsageError);
    EXPECT_THROW(ArgParser::toDouble("2", "x", -1, 1), UsageError);
    EXPECT_THROW(ArgParser::toDoubles("1,2", "x", 3), UsageError);
    EXPECT_THROW(ArgParser::toInt("12abc", "x", 0, 100), UsageError);
}

TEST(ArgParser, NegativeNumbersAreValuesNotOptions) {
    ArgParser p("t", "t");
    p.option({"-translate"}, "X,Y,Z", "camera position");
    ASSERT_TRUE(p.parse({"-translate", "-1,2,-3"}));
    EXPECT_EQ(ArgParser::toDoubles(p.get("-translate"), "-translate", 3),
              (std::vector<double>{-1, 2, -3}));
}
