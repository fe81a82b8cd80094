// `vitreo dataset` end to end: the same seed gives the same bytes whatever --jobs and after a
// resumed run; the drawn parameters follow their distributions; bad --vary input is one line
// and writes nothing.
#include <gtest/gtest.h>

#include "RunVitreo.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

namespace vitreo {
namespace dataset_test {

namespace fs = std::filesystem;

const std::vector<std::string> kVary{
    "--vary", "tip_height=uniform:0:4",      "--vary", "lamp_angle=normal:25:5",
    "--vary", "gauge=choice:23,25,27",       "--vary", "tip_x=uniform:-1:1",
    "--vary", "lamp_flux=uniform:15:40",     "--vary", "lamp_blue=uniform:0.6:1",
    "--vary", "density=uniform:0:2",         "--vary", "opacities=choice:0,0,0,0,2",
    "--vary", "source_size=uniform:0.2:0.8", "--vary", "vitrector_turn=uniform:-20:20",
    "--vary", "lamp_turn=uniform:-15:15"};

test::RunResult makeDataset(const fs::path& dir, int frames, int seed, int jobs) {
    std::vector<std::string> args{"dataset",
                                  "-n",
                                  std::to_string(frames),
                                  "--seed",
                                  std::to_string(seed),
                                  "--size",
                                  "96x72",
                                  "--jobs",
                                  std::to_string(jobs),
                                  "--quiet",
                                  "-o",
                                  dir.string()};
    args.insert(args.end(), kVary.begin(), kVary.end());
    return test::runVitreo(args);
}

// Every file of `a` but the timings equals its namesake in `b`, and `b` has no others.
void expectSameFiles(const fs::path& a, const fs::path& b) {
    int files = 0;
    for (const auto& e : fs::recursive_directory_iterator(a)) {
        if (!e.is_regular_file()) continue;
        const fs::path rel = fs::relative(e.path(), a);
        if (rel == "summary.json" || *rel.begin() == "timings") continue;
        ++files;
        ASSERT_TRUE(fs::exists(b / rel)) << rel;
        EXPECT_EQ(readFileBytes(e.path()), readFileBytes(b / rel)) << rel << " differs";
    }
    int other = 0;
    for (const auto& e : fs::recursive_directory_iterator(b)) {
        const fs::path rel = fs::relative(e.path(), b);
        if (e.is_regular_file() && rel != "summary.json" && *rel.begin() != "timings") ++other;
    }
    EXPECT_GT(files, 0);
    EXPECT_EQ(other, files) << "unexpected files";
}

TEST(Dataset, SameSeedSameBytesWhateverTheJobsAndAfterAResumedRun) {
    const fs::path one = test::testOutputDir("dataset-j1"), two = test::testOutputDir("dataset-j2");
    const test::RunResult r1 = makeDataset(one, 100, 11, 1);
    ASSERT_EQ(r1.exitCode, 0) << r1.all();
    const test::RunResult r2 = makeDataset(two, 100, 11, 2);
    ASSERT_EQ(r2.exitCode, 0) << r2.all();
    expectSameFiles(one, two);

    // A frame lost (its labels, which mark it done) is rendered again, and only it.
    fs::remove(two / "labels" / "frame_0042.json");
    fs::remove(two / "images" / "frame_0042.png");
    const test::RunResult r3 = makeDataset(two, 100, 11, 1);
    ASSERT_EQ(r3.exitCode, 0) << r3.all();
    EXPECT_EQ(nlohmann::json::parse(readFileText(two / "summary.json"))["rendered_now"], 1);
    expectSameFiles(one, two);

    // Another seed, another dataset.
    const fs::path other = test::testOutputDir("dataset-seed");
    ASSERT_EQ(makeDataset(other, 3, 12, 1).exitCode, 0);
    const nlohmann::json a = nlohmann::json::parse(readFileText(one / "dataset.json"));
    const nlohmann::json b = nlohmann::json::parse(readFileText(other / "dataset.json"));
    EXPECT_NE(a["frames"][0]["parameters"], b["frames"][0]["parameters"]);

    // The draws follow their distributions (100 frames: the means within about 4 standard
    // errors), and every frame's labels carry its parameters.
    double height = 0, angle = 0;
    std::set<double> gauges;
    for (const nlohmann::json& f : a["frames"]) {
        const nlohmann::json& p = f["parameters"];
        const double h = p["tip_height"];
        EXPECT_GE(h, 0.0);
        EXPECT_LE(h, 4.0);
        height += h / 100, angle += p["lamp_angle"].get<double>() / 100;
        gauges.insert(p["gauge"].get<double>());
        const nlohmann::json labels = nlohmann::json::parse(readFileText(one / f["labels"]));
        EXPECT_EQ(labels["scene"]["tip_height"], p["tip_height"]);
        EXPECT_NEAR(labels["instruments"][0]["tip_to_retina_mm"].get<double>(), h, 1e-6);
    }
    EXPECT_NEAR(height, 2.0, 4 * 4.0 / std::sqrt(12.0) / 10);
    EXPECT_NEAR(angle, 25.0, 4 * 5.0 / 10);
    EXPECT_EQ(gauges, (std::set<double>{23, 25, 27}));
}

TEST(Dataset, BadVaryIsOneLineAndWritesNothing) {
    const fs::path dir = test::testOutputDir("dataset-bad");
    for (const std::vector<std::string>& extra :
         {std::vector<std::string>{"--vary", "tip_hight=uniform:0:1"},
          {"--vary", "tip_height=uniform:1"},
          {"--vary", "tip_height=gauss:0:1"},
          {"--vary", "tip_height=uniform:2:1"},
          {"--vary", "gauge=choice:23,x"},
          {"--vary", "tip_height=uniform:-5:-4"},
          {"--vary", "tip_height=uniform:0:1", "--vary", "tip_height=uniform:0:2"},
          {"-n", "0"}}) {
        std::vector<std::string> args{"dataset", "--size", "96x72", "--quiet", "-o", dir.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        const test::RunResult r = test::runVitreo(args);
        EXPECT_EQ(r.exitCode, 2) << extra[1] << ": " << r.all();
        EXPECT_EQ(test::lineCount(r.err), 1) << r.err;
        EXPECT_FALSE(fs::exists(dir)) << extra[1];
    }
}

}  // namespace dataset_test
}  // namespace vitreo
