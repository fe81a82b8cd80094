// annotations.json read by pycocotools, the COCO API's reference implementation (installed from
// PyPI into build/coco-venv on first use): tests/reference/coco_check.py decodes every
// instance's RLE mask and compares it, its box, area and keypoints with the dataset's files.
#include <gtest/gtest.h>

#include "RunVitreo.h"

#include <filesystem>

namespace vitreo {
namespace coco_reference_test {

namespace fs = std::filesystem;

TEST(CocoReference, AnnotationsLoadWithPycocotoolsAndMatchTheMasks) {
    const fs::path venv = fs::path(VITREO_BINARY_DIR) / "coco-venv";
    const std::string python = (venv / "bin" / "python").string();
    const fs::path complete = venv / ".installed";
    if (!fs::exists(complete)) {
        const std::string v = shellQuote(venv.string());
        const test::RunResult made = test::runShell(
            "flock " + shellQuote(venv.string() + ".lock") + " sh -c " +
            shellQuote("test -f " + shellQuote(complete.string()) + " || { rm -rf " + v +
                       " && python3 -m venv " + v + " && " + shellQuote(python) +
                       " -m pip install -q pycocotools==2.0.8 numpy pillow && touch " +
                       shellQuote(complete.string()) + "; }"));
        if (made.exitCode != 0 || !fs::exists(complete))
            GTEST_SKIP() << "pycocotools could not be installed from PyPI: " << made.err;
    }
    const fs::path dir = test::testOutputDir("dataset-coco");
    const test::RunResult r = test::runVitreo(
        {"dataset", "-n", "20", "--seed", "3", "--size", "160x120", "--quiet", "-o", dir.string(),
         "--vary", "tip_height=uniform:0:4", "--vary", "tip_x=uniform:-2:2", "--vary",
         "tip_y=uniform:-1:1", "--vary", "lamp_angle=uniform:15:40"});
    ASSERT_EQ(r.exitCode, 0) << r.all();
    const test::RunResult check = test::runShell(shellJoin(
        {python, std::string(VITREO_SOURCE_DIR) + "/tests/reference/coco_check.py", dir.string()}));
    EXPECT_EQ(check.exitCode, 0) << check.out << check.err;
    EXPECT_NE(check.out.find("\"images\": 20"), std::string::npos) << check.out;
}

}  // namespace coco_reference_test
}  // namespace vitreo
