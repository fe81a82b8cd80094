// Golden images: every example scene rendered small, a few frames, compared with the committed
// references in tests/golden/<scene>/ through `vitreo diff`'s comparison. On failure the new
// images, the references, the diff images and an HTML report land in
// build/test-output/golden/<scene>/. Regenerate the references after an intended change with
//     tools/vitreo update-golden        (runs these tests with VITREO_UPDATE_GOLDEN=1)
// The second half checks that the comparison can fail: a lamp moved by 1 mm, an instrument
// shifted by one voxel, a slightly denser gel must each be reported as a failure.
#include <gtest/gtest.h>

#include "RunVitreo.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tools/imaging/DiffReport.h"
#include "tools/imaging/ImageDiff.h"
#include "tools/scene/SceneJson.h"

namespace fs = std::filesystem;
using vitreo::diff::Thresholds;
using vitreo::diff::Verdict;

namespace {

constexpr const char* kSize = "160x120";

// Per-scene tolerance. The references come from llvmpipe (Mesa 22.3, LLVM 15) on x86-64.
// llvmpipe JIT-compiles the shaders for the host CPU, so another CPU (vector width, FMA) can
// round differently: +-1-2 LSB on smooth gradients and a few pixels along edges where
// rasterisation or the shadow-map comparison flips. Hence a pixel may differ by 2/255 on any
// channel, 0.5 % of the pixels by more, and none by more than 0.1 (25/255). Every change the
// perturbation tests below make (lamp 1 mm, instrument 1 voxel, gel +20 %) exceeds that.
Thresholds tolerance() {
    Thresholds t;
    t.fail = 2.0 / 255.0 + 1e-6;
    t.failPercent = 0.5;
    t.hardFail = 0.1;
    t.warn = 1.0 / 255.0 + 1e-6;
    t.warnPercent = 0.5;
    return t;
}

struct GoldenScene {
    const char* name;
    const char* frames;  // rendered range
};

// Names the parameter in ctest's and gtest's output.
[[maybe_unused]] void PrintTo(const GoldenScene& g, std::ostream* os) {
    *os << g.name;
}

// Runs vitreo; its messages go to the test's log (they explain a failure).
int runVitreo(const std::string& args) {
    const vitreo::test::RunResult r = vitreo::test::runVitreoLine(args);
    std::cout << r.all();
    return r.exitCode;
}

fs::path outputRoot() {
    return fs::path(VITREO_BINARY_DIR) / "test-output" / "golden";
}
fs::path sceneFile(const std::string& name) {
    return fs::path(VITREO_SOURCE_DIR) / "scenes" / (name + ".json");
}

// Renders `scene` at the golden size into a fresh folder.
fs::path render(const fs::path& scene, const std::string& frames, const fs::path& out) {
    fs::remove_all(out);
    const int rc = runVitreo("render " + scene.string() + " --size " + kSize + " --frames " +
                             frames + " --quiet -o " + out.string());
    EXPECT_EQ(rc, 0) << "vitreo render " << scene;
    fs::remove(out / "summary.json");  // timings: not part of the comparison
    return out;
}

// Writes a copy of the study scene with one change, its mesh paths made absolute.
fs::path perturbedScene(const std::string& tag, const std::function<void(nlohmann::json&)>& edit) {
    const fs::path source = sceneFile("shadow_study");
    nlohmann::json scene = vitreo::parseJsonFile(source);
    for (auto& instrument : scene["instruments"])
        if (instrument.contains("mesh"))
            instrument["mesh"] =
                (source.parent_path() / instrument["mesh"].get<std::string>()).string();
    edit(scene);
    const fs::path file = outputRoot() / ("shadow_study_" + tag + ".json");
    fs::create_directories(file.parent_path());
    std::ofstream(file) << scene.dump(2);
    return file;
}

class GoldenImages : public ::testing::TestWithParam<GoldenScene> {};

TEST_P(GoldenImages, MatchesReference) {
    const GoldenScene& g = GetParam();
    const fs::path reference = fs::path(VITREO_SOURCE_DIR) / "tests" / "golden" / g.name;
    const fs::path out = outputRoot() / g.name;
    const fs::path renders = render(sceneFile(g.name), g.frames, out / "new");
    if (const char* update = std::getenv("VITREO_UPDATE_GOLDEN"); update && *update == '1') {
        fs::remove_all(reference);
        fs::create_directories(reference);
        for (const auto& e : fs::directory_iterator(renders))
            fs::copy_file(e.path(), reference / e.path().filename());
        GTEST_SKIP() << "updated the references in " << reference;
    }
    ASSERT_TRUE(fs::is_directory(reference))
        << "no references in " << reference << " (run tools/vitreo update-golden)";
    vitreo::diff::DiffOutputs outputs;
    outputs.diffImages = out / "diff";
    outputs.keepDiffPng = true;
    const vitreo::diff::DiffResult result =
        vitreo::diff::compareFolders(reference, renders, tolerance(), outputs);
    ASSERT_FALSE(result.frames.empty());
    if (result.verdict() >= Verdict::Fail) {
        fs::create_directories(out / "reference");
        for (const auto& e : fs::directory_iterator(reference))
            fs::copy_file(e.path(), out / "reference" / e.path().filename(),
                          fs::copy_options::overwrite_existing);
        vitreo::diff::writeHtmlReport(result, out / "report.html");
        for (const auto& f : result.frames) std::cerr << vitreo::diff::summaryLine(f) << "\n";
        FAIL() << g.name << ": " << vitreo::diff::overallLine(result)
               << "\n  new images, references, diffs and report.html in " << out;
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, GoldenImages,
                         ::testing::Values(GoldenScene{"default", "0:1"},
                                           GoldenScene{"side_cutaway", "0:1"},
                                           GoldenScene{"membrane", "0:1"},
                                           GoldenScene{"shadow_study", "0:0"},
                                           GoldenScene{"wide_angle", "0:0"}),
                         [](const auto& info) { return std::string(info.param.name); });

// The comparison must be able to fail: small, real changes of the study scene.
class GoldenCanFail : public ::testing::TestWithParam<const char*> {};

TEST_P(GoldenCanFail, ReportsAFailure) {
    const std::string change = GetParam();
    const fs::path file = perturbedScene(change, [&](nlohmann::json& s) {
        if (change == "lamp_1mm") {
            auto& tip = s["instruments"][1]["keyframes"][0]["tip_mm"];
            tip[0] = tip[0].get<double>() + 1.0;
        } else if (change == "instrument_1voxel") {
            auto& tip = s["instruments"][0]["keyframes"][0]["tip_mm"];
            tip[0] = tip[0].get<double>() + s["vitreous"]["spacing_mm"].get<double>();
        } else {  // gel_denser: twice the extinction (the clear, forward-scattering gel is
                  // faint across the beam, so a smaller change stays within the tolerance)
            auto& e = s["vitreous"]["optics"]["extinction_per_mm"];
            e = e.get<double>() * 2.0;
        }
    });
    // Each test its own base folder: ctest runs them as parallel processes.
    const fs::path base =
        render(sceneFile("shadow_study"), "0:0", outputRoot() / ("perturb_base_" + change));
    const fs::path changed = render(file, "0:0", outputRoot() / ("perturb_" + change));
    const vitreo::diff::DiffResult result =
        vitreo::diff::compareFolders(base, changed, tolerance());
    ASSERT_EQ(result.frames.size(), 1u);
    EXPECT_EQ(result.verdict(), Verdict::Fail)
        << change << ": " << vitreo::diff::summaryLine(result.frames[0]);
    // And through the command a user types: exit code 2 (failure).
    EXPECT_EQ(runVitreo("diff " + base.string() + " " + changed.string() + " --fail 0.0078 " +
                        "--fail-percent 0.5 --hard-fail 0.1 > /dev/null"),
              2);
}

INSTANTIATE_TEST_SUITE_P(Perturbations, GoldenCanFail,
                         ::testing::Values("lamp_1mm", "instrument_1voxel", "gel_denser"));

}  // namespace
