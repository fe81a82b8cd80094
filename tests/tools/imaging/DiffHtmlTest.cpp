// The HTML report of vitreo diff: self-contained, failures first, and loaded in headless
// Chromium (skipped when Chromium is not installed) with every image shown and the flip working.
#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/tools/RunVitreo.h"
#include "tests/tools/imaging/DiffTestImages.h"
#include "tools/common/ReadFile.h"
#include "tools/imaging/DiffReport.h"
#include "tools/imaging/ImageDiff.h"

namespace fs = std::filesystem;
using namespace vitreo::diff;
using namespace vitreo::test;
using vitreo::shellQuote;

namespace {

struct PageState {
    std::string dom;
    std::string attribute(const std::string& name) const {
        const std::size_t status = dom.find("id=\"vitreo-status\"");
        if (status == std::string::npos) return "<no status element>";
        const std::size_t end = dom.find('>', status);
        const std::string tag = dom.substr(status, end - status);
        const std::size_t at = tag.find(name + "=\"");
        if (at == std::string::npos) return "<no " + name + ">";
        const std::size_t begin = at + name.size() + 2;
        return tag.substr(begin, tag.find('"', begin) - begin);
    }
};

// Loads a page in headless Chromium and returns the DOM after its scripts ran.
PageState loadInChromium(const fs::path& page, const std::string& query) {
    const fs::path profile = fs::path(VITREO_BINARY_DIR) / "test-output" / "diff" / "chromium";
    const RunResult r = runShell(
        "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage "
        "--no-first-run --user-data-dir=" +
        shellQuote(profile.string()) + " --virtual-time-budget=10000 --dump-dom " +
        shellQuote("file://" + fs::absolute(page).string() + query));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return {r.out};
}

}  // namespace

TEST(DiffHtml, ReportLoadsInChromiumShowsAllImagesAndFlips) {
    const fs::path dir = freshDir("html");
    writePng(dir / "ref" / frameName(0), 40, 30, 3, 8, gradient);
    writePng(dir / "new" / frameName(0), 40, 30, 3, 8, gradient);
    writePng(dir / "ref" / frameName(1), 40, 30, 3, 8, gradient);
    writePng(dir / "new" / frameName(1), 40, 30, 3, 8, [](int x, int y, int c) {
        return std::clamp(gradient(x, y, c) + noise(x, y, c, 30), 0, 255);
    });
    writePng(dir / "ref" / frameName(2), 40, 30, 3, 8, gradient);  // missing in new
    const fs::path report = dir / "report.html";
    const RunResult r = runVitreo({"diff", (dir / "ref").string(), (dir / "new").string(), "--html",
                                   report.string(), "--quiet"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    const std::string page = vitreo::readFileText(report);
    ASSERT_FALSE(page.empty());
    // Self-contained, failures first.
    EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);
    EXPECT_LT(page.find("data-verdict=\"fail\""), page.find("data-verdict=\"pass\""));
    EXPECT_NE(page.find(frameName(2) + " is missing"), std::string::npos);

    if (!haveProgram("chromium"))
        GTEST_SKIP() << "chromium is not installed (Debian package chromium); the report was "
                        "written to "
                     << report << " but not checked in a browser";
    // 2 compared frames x (reference, new, diff) + the missing frame's reference.
    const PageState ok = loadInChromium(report, "?selftest");
    EXPECT_EQ(ok.attribute("data-state"), "ok") << ok.dom.substr(0, 2000);
    EXPECT_EQ(ok.attribute("data-images"), "7");
    EXPECT_EQ(ok.attribute("data-broken"), "0");
    EXPECT_EQ(ok.attribute("data-errors"), "0");
    EXPECT_EQ(ok.attribute("data-selftest"), "ok");

    // The check can fail: a broken image and a script error are both reported.
    std::string broken = page;
    const std::string uri = "data:image/png;base64,";
    broken.replace(broken.find(uri) + uri.size(), 8, "AAAAAAAA");
    broken.replace(broken.rfind("</body>"), 7, "<script>notAFunction();</script></body>");
    const fs::path brokenPage = dir / "broken.html";
    {
        std::ofstream out(brokenPage, std::ios::binary);
        out << broken;
    }
    const PageState bad = loadInChromium(brokenPage, "");
    EXPECT_EQ(bad.attribute("data-state"), "error");
    EXPECT_EQ(bad.attribute("data-broken"), "1");
    EXPECT_NE(bad.attribute("data-errors"), "0");
}

// What a golden-image test does on failure: compare folders, keep the diff images, write the
// report into the build folder.
TEST(DiffHtml, ApiComparesFoldersAndWritesTheReport) {
    const fs::path dir = freshDir("api");
    writePng(dir / "ref" / frameName(0), 24, 16, 3, 8, gradient);
    writePng(dir / "new" / frameName(0), 24, 16, 3, 8, [](int x, int y, int c) {
        return std::clamp(gradient(x, y, c) + noise(x, y, c, 20), 0, 255);
    });
    Thresholds t;
    t.fail = 0.016;  // Blender's render tests
    t.failPercent = 1;
    DiffOutputs outputs;
    outputs.diffImages = dir / "diff";
    outputs.keepDiffPng = true;
    const DiffResult result = compareFolders(dir / "ref", dir / "new", t, outputs);
    ASSERT_EQ(result.frames.size(), 1u);
    EXPECT_EQ(result.verdict(), Verdict::Fail);
    EXPECT_EQ(result.exitCode(), 2);
    EXPECT_FALSE(result.frames[0].diffPng.empty());
    EXPECT_EQ(result.frames[0].diffImage, dir / "diff" / frameName(0));
    EXPECT_TRUE(fs::exists(result.frames[0].diffImage));
    writeHtmlReport(result, dir / "report" / "index.html");
    const std::string page = vitreo::readFileText(dir / "report" / "index.html");
    std::size_t images = 0;
    for (std::size_t at = page.find("data:image/png;base64,"); at != std::string::npos;
         at = page.find("data:image/png;base64,", at + 1))
        ++images;
    EXPECT_EQ(images, 3u);  // reference, new, diff
    EXPECT_NE(summaryLine(result.frames[0]).find("FAIL"), std::string::npos);
    EXPECT_NE(overallLine(result).find("1 fail"), std::string::npos);
}
