// `vitreo deform2d` (the seed paper's 2D demonstration): the lattice-to-image warp as a unit
// (rest state, translation, no holes) and the command run as a subprocess (enhanced leaves no
// violated links where classic does, equal frames on uniform material, relaxation after
// release, the lookup-table file, bad input).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/ChainMail.h"
#include "core/Lattice.h"
#include "core/Material.h"
#include "tests/tools/RunVitreo.h"
#include "tools/studies/ImageWarp.h"

namespace fs = std::filesystem;
using vitreo::ImageLatticeMap;

namespace {

using vitreo::readFileText;
using vitreo::test::RunResult;

fs::path testDir(const std::string& name) {
    const fs::path dir = vitreo::test::testOutputDir("deform2d/" + name);
    fs::create_directories(dir);
    return dir;
}

// `vitreo deform2d ARGS... --quiet`.
RunResult deform2d(std::vector<std::string> args) {
    args.insert(args.begin(), "deform2d");
    args.push_back("--quiet");
    return vitreo::test::runVitreo(args);
}

nlohmann::json readReport(const fs::path& dir) {
    return nlohmann::json::parse(readFileText(dir / "report.json"));
}

std::string deformFrameName(int f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    return name;
}

// A textured gray image: every pixel differs from its neighbours, so shifts are detectable.
cv::Mat texture(int w, int h) {
    cv::Mat img(h, w, CV_8UC1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at<uint8_t>(y, x) = uint8_t((x * 37 + y * 91 + x * y) % 251);
    return img;
}

std::vector<float> toUnit(const cv::Mat& img) {
    std::vector<float> v;
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) v.push_back(img.at<uint8_t>(y, x) / 255.0f);
    return v;
}

vitreo::core::MaterialTable softRamp() {
    using vitreo::core::Material;
    return vitreo::core::MaterialTable::linearRamp(Material::rigid(),
                                                   Material::isotropic(0.6f, 1.8f, 0.6f), 256);
}

}  // namespace

// ---- The warp.

TEST(Deform2dWarp, RestStateReproducesTheImageAndCoversEveryPixel) {
    const cv::Mat src = texture(37, 23);  // not a multiple of the 8x8 blocks or of the cell
    for (int cell : {1, 3}) {
        const int cols = (src.cols + cell - 1) / cell, rows = (src.rows + cell - 1) / cell;
        cv::Mat small(rows, cols, CV_8UC1, cv::Scalar(128));
        auto lattice = vitreo::core::Lattice::fromImage(toUnit(small), cols, rows, softRamp());
        const ImageLatticeMap map(lattice, src.cols, src.rows, cell);
        cv::Mat out(src.size(), CV_8UC1, cv::Scalar(0)), coverage;
        const auto stats = vitreo::warpImage(src, map.mesh(lattice), out, &coverage);
        EXPECT_EQ(stats.covered, size_t(src.total())) << "cell " << cell;
        EXPECT_EQ(stats.degenerate, 0u);
        EXPECT_EQ(cv::norm(out, src, cv::NORM_INF), 0.0) << "cell " << cell;
    }
}

TEST(Deform2dWarp, TranslatedLatticeGivesTheShiftedImage) {
    const cv::Mat src = texture(30, 20);
    for (int cell : {1, 2}) {
        const int cols = (src.cols + cell - 1) / cell, rows = (src.rows + cell - 1) / cell;
        auto lattice = vitreo::core::Lattice::fromImage(
            std::vector<float>(size_t(cols) * rows, 0.5f), cols, rows, softRamp());
        // Shift (4, 2) pixels = (4, 2) / cell lattice units.
        for (size_t e = 0; e < lattice.size(); ++e) {
            const auto r = lattice.restCoord(e);
            lattice.setPosition(e, {r[0] + 4.0f / cell, r[1] + 2.0f / cell, 0.0f});
        }
        const ImageLatticeMap map(lattice, src.cols, src.rows, cell);
        cv::Mat out(src.size(), CV_8UC1, cv::Scalar(7)), coverage;
        vitreo::warpImage(src, map.mesh(lattice), out, &coverage);
        for (int y = 0; y < src.rows; ++y) {
            for (int x = 0; x < src.cols; ++x) {
                const bool inside = x >= 4 && y >= 2;
                ASSERT_EQ(coverage.at<uint8_t>(y, x) != 0, inside) << x << "," << y;
                if (inside) {
                    ASSERT_EQ(out.at<uint8_t>(y, x), src.at<uint8_t>(y - 2, x - 4))
                        << "cell " << cell << " at " << x << "," << y;
                }
            }
        }
    }
}

// Every output pixel inside the deformed outline of the lattice is covered: no holes or cracks
// between cells. The outline is the mesh's border ring, tested with OpenCV's point-in-polygon.
TEST(Deform2dWarp, DeformedLatticeLeavesNoHoles) {
    const int w = 28, h = 24;
    cv::Mat gray(h, w, CV_8UC1, cv::Scalar(255));
    cv::rectangle(gray, cv::Rect(4, 6, 5, 12), cv::Scalar(0), cv::FILLED);  // rigid inclusion
    cv::rectangle(gray, cv::Rect(14, 2, 6, 4), cv::Scalar(120), cv::FILLED);
    auto lattice = vitreo::core::Lattice::fromImage(toUnit(gray), w, h, softRamp());
    const ImageLatticeMap map(lattice, w, h, 1);
    for (const auto order : {vitreo::core::Order::Enhanced, vitreo::core::Order::Classic}) {
        auto deformed = lattice;
        vitreo::core::SolveOptions options;
        options.order = order;
        vitreo::core::ChainMailSolver solver(options);
        // Drag one element right and down in a few steps, then another one up.
        for (int step = 1; step <= 4; ++step) {
            const vitreo::core::Sponsor s{map.element(20, 12),
                                          {20.0f + 2.5f * step, 12.0f + step, 0}};
            solver.solve(deformed, {&s, 1});
        }
        const vitreo::core::Sponsor s2{map.element(6, 22), {5.0f, 17.5f, 0}};
        solver.solve(deformed, {&s2, 1});

        const std::array<float, 2> offset{12, 12};
        const auto mesh = map.mesh(deformed, offset);
        cv::Mat out(h + 24, w + 24, CV_8UC1, cv::Scalar(0)), coverage;
        vitreo::warpImage(gray, mesh, out, &coverage);
        std::vector<cv::Point2f> outline;
        const auto at = [&](int a, int b) {
            const auto& d = mesh.dst[size_t(b) * mesh.cols + a];
            return cv::Point2f(d[0], d[1]);
        };
        for (int a = 0; a < mesh.cols; ++a) outline.push_back(at(a, 0));
        for (int b = 1; b < mesh.rows; ++b) outline.push_back(at(mesh.cols - 1, b));
        for (int a = mesh.cols - 2; a >= 0; --a) outline.push_back(at(a, mesh.rows - 1));
        for (int b = mesh.rows - 2; b > 0; --b) outline.push_back(at(0, b));
        int inside = 0;
        for (int y = 0; y < out.rows; ++y) {
            for (int x = 0; x < out.cols; ++x) {
                if (cv::pointPolygonTest(outline, cv::Point2f(float(x), float(y)), true) > 1e-3) {
                    ++inside;
                    EXPECT_NE(coverage.at<uint8_t>(y, x), 0) << "hole at " << x << "," << y;
                }
            }
        }
        EXPECT_GT(inside, w * h * 9 / 10);
    }
}

TEST(Deform2dWarp, ViolatedLinksAgreeWithCheckLinks) {
    const int w = 32, h = 16;
    cv::Mat gray(h, w, CV_8UC1, cv::Scalar(255));
    cv::rectangle(gray, cv::Rect(6, 0, 3, h), cv::Scalar(0), cv::FILLED);
    for (const auto order : {vitreo::core::Order::Enhanced, vitreo::core::Order::Classic}) {
        auto lattice = vitreo::core::Lattice::fromImage(toUnit(gray), w, h, softRamp());
        const ImageLatticeMap map(lattice, w, h, 1);
        vitreo::core::SolveOptions options;
        options.order = order;
        vitreo::core::ChainMailSolver solver(options);
        for (int step = 1; step <= 5; ++step) {
            const vitreo::core::Sponsor s{map.element(24, 8), {24.0f + 3.0f * step, 8.0f, 0}};
            solver.solve(lattice, {&s, 1});
        }
        const auto links = vitreo::violatedLinks(lattice);
        const auto check = vitreo::core::checkLinks(lattice);
        EXPECT_EQ(links.empty(), check.violated == 0);
        EXPECT_LE(links.size(), check.violated);  // a link can fail on two axes
        if (order == vitreo::core::Order::Enhanced) {
            EXPECT_TRUE(links.empty());
        }
    }
}

// ---- The command.

TEST(Deform2dCommand, EnhancedLeavesNoViolatedLinksClassicDoes) {
    const fs::path dir = testDir("compare");
    const fs::path image = dir / "demo.png";
    ASSERT_EQ(deform2d({"--make-demo", image.string(), "--size", "80x80"}).exitCode, 0);
    const fs::path out = dir / "out";
    const RunResult r = deform2d({image.string(), "--grab", "45,40", "--to", "75,44", "--frames",
                                  "6", "--compare", "-o", out.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json report = readReport(out);
    ASSERT_EQ(report.size(), 2u);
    EXPECT_EQ(report[0]["mode"], "classic");
    EXPECT_EQ(report[1]["mode"], "enhanced");
    uint64_t classicViolated = 0;
    for (const auto& f : report[1]["frames"]) {
        EXPECT_EQ(f["violated_links"], 0) << "enhanced frame " << f["frame"];
        EXPECT_GT(f["moved"].get<uint64_t>(), 0u);
        EXPECT_GE(f["ms"].get<double>(), 0.0);
    }
    for (const auto& f : report[0]["frames"])
        classicViolated += f["violated_links"].get<uint64_t>();
    EXPECT_GT(classicViolated, 0u);
    ASSERT_EQ(report[0]["frames"].size(), 6u);
    const cv::Mat frame = cv::imread((out / deformFrameName(5)).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(frame.empty());
    EXPECT_EQ(frame.cols, 2 * 80 + 8);  // classic | gap | enhanced
    EXPECT_EQ(frame.rows, 80 + 20);     // label strip above
    EXPECT_EQ(frame.channels(), 3);
}

TEST(Deform2dCommand, UniformImageGivesTheSameFramesInBothModes) {
    const fs::path dir = testDir("uniform");
    const fs::path image = dir / "uniform.png";
    ASSERT_TRUE(cv::imwrite(image.string(), cv::Mat(40, 48, CV_8UC1, cv::Scalar(200))));
    std::vector<nlohmann::json> reports;
    for (const std::string mode : {"classic", "enhanced"}) {
        const RunResult r =
            deform2d({image.string(), "--grab", "20,18", "--path", "26,20;32,26", "--to", "36,30",
                      "--frames", "5", "--mode", mode, "-o", (dir / mode).string()});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        reports.push_back(readReport(dir / mode));
    }
    for (int f = 0; f < 5; ++f) {
        EXPECT_TRUE(readFileText(dir / "classic" / deformFrameName(f)) ==
                    readFileText(dir / "enhanced" / deformFrameName(f)))
            << "frame " << f;
        EXPECT_EQ(reports[0][0]["frames"][f]["moved"], reports[1][0]["frames"][f]["moved"]);
        EXPECT_EQ(reports[0][0]["frames"][f]["violated_links"], 0);
    }
    // The drag did deform the image.
    const cv::Mat first =
        cv::imread((dir / "enhanced" / deformFrameName(4)).string(), cv::IMREAD_UNCHANGED);
    EXPECT_GT(reports[1][0]["frames"][4]["moved"].get<int>(), 100);
    EXPECT_EQ(first.size(), cv::Size(48, 40));
}

TEST(Deform2dCommand, RigidImageIsTranslatedByTheDrag) {
    const fs::path dir = testDir("rigid");
    const fs::path image = dir / "texture.png";
    const cv::Mat src = texture(24, 18);
    ASSERT_TRUE(cv::imwrite(image.string(), src));
    // Both ends of the ramp rigid: the whole image moves as one block.
    const RunResult r =
        deform2d({image.string(), "--grab", "12,9", "--to", "15,11", "--frames", "2", "--soft",
                  "1,1,0", "--background", "0", "-o", (dir / "out").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const cv::Mat out =
        cv::imread((dir / "out" / deformFrameName(1)).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(out.size(), src.size());
    for (int y = 0; y < src.rows; ++y)
        for (int x = 0; x < src.cols; ++x)
            ASSERT_EQ(out.at<uint8_t>(y, x),
                      x >= 3 && y >= 2 ? src.at<uint8_t>(y - 2, x - 3) : uint8_t(0))
                << x << "," << y;
}

TEST(Deform2dCommand, RelaxationMovesBackTowardRestAfterRelease) {
    const fs::path dir = testDir("relax");
    const fs::path image = dir / "demo.png";
    ASSERT_EQ(deform2d({"--make-demo", image.string(), "--size", "48x48"}).exitCode, 0);
    const RunResult r =
        deform2d({image.string(), "--grab", "30,24", "--to", "42,24", "--frames", "4", "--relax",
                  "10", "--release", "10", "-o", (dir / "out").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json frames = readReport(dir / "out")[0]["frames"];
    ASSERT_EQ(frames.size(), 14u);
    const double atRelease = frames[3]["energy"];
    EXPECT_GT(atRelease, 0.0);
    double previous = atRelease;
    for (int f = 4; f < 14; ++f) {
        EXPECT_EQ(frames[f]["phase"], "release");
        const double e = frames[f]["energy"];
        EXPECT_LE(e, previous) << "frame " << f;  // core::relax never increases the energy
        previous = e;
    }
    // Gibson's relaxation is a diffusion: 100 sweeps on a 48x48 lattice remove about half of
    // the energy (measured 0.44).
    EXPECT_LT(previous, 0.6 * atRelease);
    // The shape too: the mean displacement from rest, less its mean (the free lattice may
    // drift as a whole once released), decreases in every release frame.
    for (int f = 4; f < 14; ++f)
        EXPECT_LT(frames[f]["shape_displacement"].get<double>(),
                  frames[f - 1]["shape_displacement"].get<double>())
            << "frame " << f;
}

TEST(Deform2dCommand, LookupTableFileEqualToTheLinearDefaultGivesTheSameFrames) {
    const fs::path dir = testDir("lut");
    const fs::path image = dir / "demo.png";
    ASSERT_EQ(deform2d({"--make-demo", image.string(), "--size", "40x36"}).exitCode, 0);
    {
        std::ofstream lut(dir / "linear.lut");
        lut << "# gray min max shear\n0, 1, 1, 0\n\n255 0.6 1.8 0.6  # white (the --soft "
               "default)\n";
    }
    const std::vector<std::string> common{image.string(), "--grab",   "30,18", "--to",
                                          "38,20",        "--frames", "3"};
    auto withOut = [&](std::vector<std::string> extra, const std::string& name) {
        std::vector<std::string> a = common;
        a.insert(a.end(), extra.begin(), extra.end());
        a.push_back("-o");
        a.push_back((dir / name).string());
        return deform2d(a);
    };
    ASSERT_EQ(withOut({}, "linear").exitCode, 0);
    const RunResult r = withOut({"--lut", (dir / "linear.lut").string()}, "file");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (int f = 0; f < 3; ++f)
        EXPECT_TRUE(readFileText(dir / "linear" / deformFrameName(f)) ==
                    readFileText(dir / "file" / deformFrameName(f)))
            << "frame " << f;
}

TEST(Deform2dCommand, CellBlocksDragTheImage) {
    const fs::path dir = testDir("cell");
    const fs::path image = dir / "demo.png";
    ASSERT_EQ(deform2d({"--make-demo", image.string(), "--size", "61x50"}).exitCode, 0);
    const RunResult r = deform2d({image.string(), "--grab", "40,25", "--to", "52,25", "--frames",
                                  "3", "--cell", "4", "-o", (dir / "out").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json run = readReport(dir / "out")[0];
    EXPECT_EQ(run["elements"], 16 * 13);
    EXPECT_EQ(run["frames"][2]["violated_links"], 0);
    const cv::Mat out =
        cv::imread((dir / "out" / deformFrameName(2)).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(out.size(), cv::Size(61, 50));
}

TEST(Deform2dCommand, BadInputIsOneClearErrorAndWritesNothing) {
    const fs::path dir = testDir("bad");
    const fs::path good = dir / "good.png";
    ASSERT_TRUE(cv::imwrite(good.string(), cv::Mat(20, 20, CV_8UC1, cv::Scalar(255))));
    const fs::path notImage = dir / "text.png";
    std::ofstream(notImage) << "this is not a PNG\n";
    const fs::path badLut = dir / "bad.lut";
    std::ofstream(badLut) << "0 1 1 0\n128 1.2 1.5 0.1\n";  // MIN > 1
    const fs::path out = dir / "out";
    struct Case {
        std::vector<std::string> args;
        int code;
        std::string says;
    };
    const std::vector<Case> cases{
        {{notImage.string(), "--grab", "5,5", "--to", "9,5"}, 1, "not a decodable image"},
        {{(dir / "missing.png").string(), "--grab", "5,5", "--to", "9,5"}, 1, "no such file"},
        {{good.string(), "--grab", "25,5", "--to", "9,5"}, 2, "outside the 20x20 image"},
        {{good.string(), "--grab", "5,-1", "--to", "9,5"}, 2, "outside"},
        {{good.string(), "--grab", "5,5", "--path", "6,6;nan,7", "--to", "9,5"}, 2, "finite"},
        {{good.string(), "--grab", "5,5", "--to", "9,nan"}, 2, "finite"},
        {{good.string(), "--grab", "5,5", "--to", "9,5", "--frames", "x"}, 2, "--frames"},
        {{good.string(), "--grab", "5,5", "--to", "9,5", "--frames", "0"}, 2, "--frames"},
        {{good.string(), "--grab", "5,5", "--to", "9,5", "--mode", "fifo"}, 2, "--mode"},
        {{good.string(), "--grab", "5,5", "--to", "9,5", "--soft", "1.2,1.5,0"}, 2, "--soft"},
        {{good.string(), "--grab", "5,5", "--to", "9,5", "--lut", badLut.string()}, 1, "bad.lut:2"},
        {{good.string(), "--grab", "5,5", "--to", "9,5", "--release", "3"}, 2, "--relax"},
        {{good.string(), "--grab", "5,5"}, 2, "--to"},
    };
    for (const Case& c : cases) {
        std::vector<std::string> args = c.args;
        args.push_back("-o");
        args.push_back(out.string());
        const RunResult r = deform2d(args);
        std::string joined;
        for (const auto& a : c.args) joined += a + " ";
        EXPECT_EQ(r.exitCode, c.code) << joined << "\n" << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << joined << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << joined << "\n" << r.err;
        EXPECT_EQ(r.err.rfind("vitreo: error: ", 0), 0u) << r.err;
        EXPECT_FALSE(fs::exists(out)) << joined;
    }
}

// The shipped demonstration image is exactly what `--make-demo` generates at 200x200.
TEST(Deform2dCommand, ShippedDemoImageIsTheGeneratedOne) {
    const fs::path dir = testDir("demo");
    const fs::path image = dir / "hair_demo.png";
    ASSERT_EQ(deform2d({"--make-demo", image.string()}).exitCode, 0);
    const cv::Mat made = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
    const cv::Mat shipped =
        cv::imread((fs::path(VITREO_SOURCE_DIR) / "scenes" / "images" / "hair_demo.png").string(),
                   cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(shipped.empty()) << "regenerate with: vitreo deform2d --make-demo "
                                     "scenes/images/hair_demo.png";
    ASSERT_EQ(made.size(), cv::Size(200, 200));
    ASSERT_EQ(shipped.size(), made.size());
    EXPECT_EQ(cv::norm(made, shipped, cv::NORM_INF), 0.0);
    double lo = 0, hi = 0;
    cv::minMaxLoc(made, &lo, &hi);
    EXPECT_EQ(lo, 0.0);    // rigid strands
    EXPECT_GT(hi, 230.0);  // soft surroundings
}
