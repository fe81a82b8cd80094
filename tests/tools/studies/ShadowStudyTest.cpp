// shadow-study: sweeps parse or fail with one clear line; configurations move the scene as the
// parameters say; the geometry agrees with the formulas of scenes/README.md; and on a small
// rendered sweep the gap measured from the pixels agrees with the prediction, is zero at contact
// and grows with the tip's height, the penumbra widens with height and source size, and --jobs
// and resuming give identical bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/Error.h"
#include "render/Mesh.h"
#include "tests/tools/RunVitreo.h"
#include "tools/scene/Scene.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/scene/WideAngleLens.h"
#include "tools/studies/ShadowStudy.h"

namespace fs = std::filesystem;
using namespace vitreo;

namespace {

fs::path studyScene() {
    return fs::path(VITREO_SOURCE_DIR) / "scenes" / "shadow_study.json";
}

std::string usageErrorOf(const std::string& sweep) {
    try {
        parseSweep(sweep);
    } catch (const UsageError& e) {
        return e.what();
    }
    return "no error";
}

StudySetup setup() {
    return makeStudySetup(loadScene(studyScene()));
}

StudyConfig configWith(const StudySetup& s, StudyParam p, double v) {
    StudyConfig c{0, s.defaults};
    at(c.values, p) = v;
    return c;
}

std::string validationErrorOf(const StudySetup& s, StudyParam p, double v) {
    try {
        validateConfig(s, configWith(s, p, v), 320, 240);
    } catch (const UsageError& e) {
        return e.what();
    }
    return "no error";
}

// study.csv as one map per row (column name -> text).
std::vector<std::map<std::string, std::string>> readCsv(const fs::path& f) {
    std::istringstream in(readFileText(f));
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    {
        std::stringstream s(line);
        for (std::string n; std::getline(s, n, ',');) names.push_back(n);
    }
    std::vector<std::map<std::string, std::string>> rows;
    while (std::getline(in, line)) {
        std::map<std::string, std::string> row;
        std::stringstream s(line);
        std::size_t i = 0;
        for (std::string v; i < names.size(); ++i) {
            if (!std::getline(s, v, ',')) v.clear();
            row[names[i]] = v;
        }
        rows.push_back(row);
    }
    return rows;
}

double num(const std::map<std::string, std::string>& row, const std::string& name) {
    const auto it = row.find(name);
    if (it == row.end() || it->second.empty()) return std::nan("");
    return std::stod(it->second);
}

int run(const std::string& args) {
    return test::runVitreoLine("shadow-study " + args).exitCode;
}

}  // namespace

TEST(ShadowStudy, SweepsParse) {
    Sweep s = parseSweep("tip_height=0:1:0.25");
    EXPECT_EQ(s.param, StudyParam::TipHeight);
    EXPECT_EQ(s.values, (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
    s = parseSweep("lamp_angle=40:20:-10");
    EXPECT_EQ(s.values, (std::vector<double>{40, 30, 20}));
    s = parseSweep("source_size=0.2,0.8");
    EXPECT_EQ(s.values, (std::vector<double>{0.2, 0.8}));
    s = parseSweep("gauge=23");
    EXPECT_EQ(s.values, (std::vector<double>{23}));
    // 0.1 steps land on the decimal values, not on accumulated float error.
    s = parseSweep("density=0:0.3:0.1");
    ASSERT_EQ(s.values.size(), 4u);
    EXPECT_EQ(s.values[3], 0.3);
}

TEST(ShadowStudy, BadSweepsAreOneClearError) {
    EXPECT_NE(usageErrorOf("tip_hieght=0:1:0.5").find("unknown parameter 'tip_hieght'"),
              std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height=2:1:0.5").find("empty range"), std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height=").find("empty range"), std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height=0:1:0").find("step 0"), std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height=0:1:-0.5").find("empty range"), std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height=0:1").find("FROM:TO:STEP"), std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height=a:1:1").find("expected a finite number"), std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height").find("NAME=FROM:TO:STEP"), std::string::npos);
    EXPECT_NE(usageErrorOf("tip_height=0:100000:0.001").find("at most"), std::string::npos);
    for (const char* bad : {"tip_hieght=0:1:0.5", "tip_height=0:1:0"})
        EXPECT_NE(usageErrorOf(bad).find(std::string("--sweep ") + bad), std::string::npos);
}

TEST(ShadowStudy, GaugesFromTheTable) {
    EXPECT_DOUBLE_EQ(*gaugeDiameterMm(20), 0.9);
    EXPECT_DOUBLE_EQ(*gaugeDiameterMm(23), 0.6);
    EXPECT_DOUBLE_EQ(*gaugeDiameterMm(25), 0.5);
    EXPECT_DOUBLE_EQ(*gaugeDiameterMm(27), 0.4);
    EXPECT_FALSE(gaugeDiameterMm(23.5));
    EXPECT_FALSE(gaugeDiameterMm(12));
    for (int g = 18; g < 30; ++g) EXPECT_GT(*gaugeDiameterMm(g), *gaugeDiameterMm(g + 1)) << g;
    EXPECT_EQ(gaugeForDiameter(0.6), 23);
}

TEST(ShadowStudy, SetupReadsTheScene) {
    const StudySetup s = setup();
    EXPECT_NEAR(s.retinaRadiusMm, 11.2, 1e-9);
    EXPECT_NEAR(at(s.defaults, StudyParam::TipHeight), 2.0, 1e-6);
    EXPECT_NEAR(at(s.defaults, StudyParam::LampDistance), 11.0, 0.01);
    EXPECT_NEAR(at(s.defaults, StudyParam::LampAngle), 27.0, 0.1);
    EXPECT_NEAR(at(s.defaults, StudyParam::SourceSize), 0.4, 1e-9);
    EXPECT_EQ(at(s.defaults, StudyParam::Gauge), 23);
    EXPECT_NEAR((s.lampAim - s.pole).norm(), 0.0, 0.01);  // the lamp aims at the pole
}

TEST(ShadowStudy, ConfigurationsMoveTheScene) {
    const StudySetup s = setup();
    StudyConfig c{0, s.defaults};
    at(c.values, StudyParam::TipHeight) = 3.5;
    at(c.values, StudyParam::LampDistance) = 9;
    at(c.values, StudyParam::LampAngle) = 40;
    at(c.values, StudyParam::Gauge) = 20;
    at(c.values, StudyParam::Density) = 2;
    at(c.values, StudyParam::SourceSize) = 0.8;
    Scene scene;
    applyConfig(s, c, scene);
    const std::vector<PoseKey> poses = posesAt(scene, 0);
    const Eigen::Vector3d tip = poses[s.vitrector].tipMm, lamp = poses[s.lightPipe].tipMm;
    EXPECT_NEAR((tip - s.pole).dot(s.normal), 3.5, 1e-9);
    EXPECT_NEAR((tip - s.pole).cross(s.normal).norm(), 0.0, 1e-9);
    // The shaft points away from its trocar.
    EXPECT_NEAR(poses[s.vitrector].direction.dot(
                    (tip - *scene.instruments[s.vitrector].portMm).normalized()),
                1.0, 1e-9);
    EXPECT_NEAR((lamp - s.lampAim).norm(), 9.0, 1e-9);
    const Eigen::Vector3d n = -s.lampAim.normalized();
    EXPECT_NEAR(std::acos((lamp - s.lampAim).normalized().dot(n)) * 180 / M_PI, 40.0, 1e-6);
    EXPECT_NEAR(poses[s.lightPipe].direction.dot((s.lampAim - lamp).normalized()), 1.0, 1e-9);
    EXPECT_DOUBLE_EQ(scene.instruments[s.vitrector].gaugeMm, 0.9);
    EXPECT_DOUBLE_EQ(scene.instruments[s.lightPipe].lamp->sourceSizeMm, 0.8);
    EXPECT_DOUBLE_EQ(scene.vitreous.extinctionPerMm, 2 * s.extinctionPerMm);
}

TEST(ShadowStudy, BadConfigurationsAreRefusedBeforeRendering) {
    const StudySetup s = setup();
    EXPECT_EQ(validationErrorOf(s, StudyParam::TipHeight, 1.0), "no error");
    EXPECT_NE(validationErrorOf(s, StudyParam::TipHeight, -0.5).find("into the retina"),
              std::string::npos);
    EXPECT_NE(validationErrorOf(s, StudyParam::TipHeight, 23).find("outside the eye"),
              std::string::npos);
    EXPECT_NE(validationErrorOf(s, StudyParam::LampDistance, 25).find("outside the globe"),
              std::string::npos);
    EXPECT_NE(validationErrorOf(s, StudyParam::Gauge, 22.5).find("gauge"), std::string::npos);
    EXPECT_NE(validationErrorOf(s, StudyParam::LampAngle, 95).find("lamp_angle"),
              std::string::npos);
    EXPECT_NE(validationErrorOf(s, StudyParam::ConeAngle, 0).find("cone_angle"), std::string::npos);
    EXPECT_NE(validationErrorOf(s, StudyParam::Density, -1).find("density"), std::string::npos);
    // A tip above the lamp casts no shadow in view.
    EXPECT_NE(validationErrorOf(s, StudyParam::TipHeight, 12).find("tip_height 12"),
              std::string::npos);
}

TEST(ShadowStudy, PixelsRoundTripThroughTheRetina) {
    const render::Camera cam = render::Camera::lookAt({2, 0, 30}, {2, 0, -11.2}, {0, 1, 0}, 14);
    const PixelProjector proj(cam, 320, 240);
    const double R = 11.2;
    for (const Eigen::Vector3d& dir : {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0.2, 0.1, -1),
                                       Eigen::Vector3d(0.3, -0.2, -1)}) {
        const Eigen::Vector3d p = R * dir.normalized();
        const auto px = proj.project(p);
        ASSERT_TRUE(px);
        const auto back = proj.retinaPoint(*px, R);
        ASSERT_TRUE(back);
        EXPECT_NEAR((*back - p).norm(), 0.0, 1e-6);
    }
    // The camera's target is the image centre.
    const auto c = proj.project({2, 0, -11.2});
    EXPECT_NEAR(c->x(), 160.0, 1e-6);
    EXPECT_NEAR(c->y(), 120.0, 1e-6);
    // Rows run top-down: +y (superior) is up.
    EXPECT_LT(proj.project({2, 1, -11.2})->y(), 120.0);
}

TEST(ShadowStudy, PredictionFollowsTheShadowGeometry) {
    const StudySetup s = setup();
    const render::Mesh mesh = render::loadMesh(s.scene.instruments[s.vitrector].mesh.string());
    const CameraKey k = s.scene.camera.front();
    const PixelProjector proj(
        render::Camera::lookAt(k.positionMm.cast<float>(), k.targetMm.cast<float>(),
                               k.up.cast<float>(), float(k.fovDeg)),
        640, 480);
    double last = -1;
    for (double h : {0.0, 0.5, 1.0, 2.0, 3.0, 5.0}) {
        SCOPED_TRACE(h);
        StudyConfig c = configWith(s, StudyParam::TipHeight, h);
        Scene scene;
        applyConfig(s, c, scene);
        const ShadowPredictor predictor(s, scene, mesh, proj, 16);
        const ShadowPrediction p = predictor.predict();
        // scenes/README.md, flat retina: g = d h / (H - h) for the lamp's horizontal offset d and
        // height H.
        const Eigen::Vector3d lamp = posesAt(scene, 0)[s.lightPipe].tipMm;
        const double H = (lamp - s.pole).dot(s.normal);
        const double d = (lamp - s.pole - H * s.normal).norm();
        const double flat = d * h / (H - h);
        // The sphere curves up toward the shadow, which shortens it (by about 17 % at 5 mm,
        // where the shadow falls 4 mm from the pole), and the camera, 2 mm to the right, sees
        // the tip in front of a retina point left of its foot (+0.3 mm at 5 mm).
        EXPECT_NEAR(p.pointGapMm, flat, 0.02 + (h <= 1 ? 0.05 : 0.2) * flat);
        if (h == 0) {
            EXPECT_NEAR(p.pointGapPx, 0.0, 1e-6);
            // Read from pixel masks as a render is: touching outlines within half a pixel.
            EXPECT_LE(p.gapPx, 0.5);
            EXPECT_NEAR(p.hardGapPx, 0.0, 1e-9);
        }
        EXPECT_GE(p.gapPx, last);
        last = p.gapPx;
        // The visible gap is shorter than the apex's (the instrument and its shadow are wide),
        // up to the masks' pixels.
        EXPECT_LE(p.gapPx, p.pointGapPx + 1.0);
    }
    EXPECT_GT(last, 100);  // 5 mm up: a gap of about 4 mm at 47 px/mm
}

// What the study should show, on a small rendered sweep (a few renders at 320x240).
TEST(ShadowStudy, MeasuredCueAgreesWithGeometry) {
    const fs::path dir = test::testOutputDir("shadow-study");
    const std::string sweep =
        "--sweep tip_height=0,0.25,1,2,3.5,5 --sweep source_size=0.2,0.8 --size 320x240 --quiet ";
    ASSERT_EQ(run(sweep + "--jobs 2 -o " + dir.string()), 0);
    for (const char* f : {"study.csv", "study.png", "contact_sheet.png", "summary.json",
                          "renders/config_0000.png", "rows/config_0011.json"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    const auto rows = readCsv(dir / "study.csv");
    ASSERT_EQ(rows.size(), 12u);
    std::map<double, std::vector<const std::map<std::string, std::string>*>> bySource;
    for (const auto& r : rows) {
        SCOPED_TRACE("config " + r.at("config"));
        ASSERT_EQ(r.at("measured"), "1");
        const double tol = std::max(2.0, 0.05 / num(r, "mm_per_px"));
        EXPECT_NEAR(num(r, "gap_px_measured"), num(r, "gap_px_predicted"), tol);
        bySource[num(r, "source_size")].push_back(&r);
    }
    for (auto& [source, line] : bySource) {
        SCOPED_TRACE(source);
        ASSERT_EQ(line.size(), 6u);                        // tip_height varies fastest: in order
        EXPECT_LE(num(*line[0], "gap_px_measured"), 0.5);  // contact
        for (std::size_t i = 1; i < line.size(); ++i) {
            const double prev = num(*line[i - 1], "gap_px_measured");
            const double cur = num(*line[i], "gap_px_measured");
            EXPECT_GE(cur, prev) << "tip_height " << num(*line[i], "tip_height");
            // Once the shadow has left the instrument's outline, the gap grows strictly.
            if (num(*line[i], "gap_px_predicted") > 2) {
                EXPECT_GT(cur, prev + 1);
            }
        }
        // The penumbra widens with height (from 1 mm up, where it is wider than a pixel).
        for (std::size_t i = 3; i < line.size(); ++i)
            EXPECT_GT(num(*line[i], "penumbra_px_measured"),
                      num(*line[i - 1], "penumbra_px_measured"))
                << "tip_height " << num(*line[i], "tip_height");
    }
    // ... and with the source size, at every height from 1 mm up.
    for (std::size_t i = 2; i < 6; ++i)
        EXPECT_GT(num(*bySource[0.8][i], "penumbra_px_measured"),
                  num(*bySource[0.2][i], "penumbra_px_measured"))
            << "tip_height " << num(*bySource[0.8][i], "tip_height");

    // Resuming renders only the missing rows, and --jobs does not change a byte.
    const std::string csv = readFileText(dir / "study.csv");
    const std::string summary = readFileText(dir / "summary.json");
    fs::remove(dir / "rows" / "config_0003.json");
    fs::remove(dir / "rows" / "config_0010.json");
    const auto kept = fs::last_write_time(dir / "rows" / "config_0004.json");
    ASSERT_EQ(run(sweep + "--jobs 1 -o " + dir.string()), 0);
    EXPECT_EQ(fs::last_write_time(dir / "rows" / "config_0004.json"), kept);
    EXPECT_EQ(readFileText(dir / "study.csv"), csv);
    EXPECT_EQ(readFileText(dir / "summary.json"), summary);
}

TEST(ShadowStudy, BadSweepFailsBeforeAnythingRenders) {
    const fs::path dir = test::testOutputDir("shadow-study-bad");
    EXPECT_EQ(
        run("--sweep tip_height=0:30:5 --size 64x48 --quiet -o " + dir.string() + " 2>/dev/null"),
        2);
    EXPECT_EQ(run("--sweep lamp_power=1:2:1 --quiet -o " + dir.string() + " 2>/dev/null"), 2);
    EXPECT_FALSE(fs::exists(dir));
}

// The microscope's two views converge on the camera's target at its convergence angle; the
// target has no disparity, a point nearer the camera a positive one (x_left - x_right).
TEST(ShadowStudy, StereoViewsConvergeAtTheMicroscopesAngle) {
    const StudySetup s = setup();
    const CameraKey c = s.scene.camera.front();
    const CameraKey l = stereoViewOf(c, s.scene.stereo, StereoView::Left);
    const CameraKey r = stereoViewOf(c, s.scene.stereo, StereoView::Right);
    const double angle = std::acos(
        (c.targetMm - l.positionMm).normalized().dot((c.targetMm - r.positionMm).normalized()));
    EXPECT_NEAR(angle, 2 * std::atan(22.0 / 400.0), 1e-9);  // base 22 mm at 200 mm
    EXPECT_NEAR((l.positionMm - c.targetMm).norm(), (c.positionMm - c.targetMm).norm(), 1e-9);
    auto projector = [](const CameraKey& k) {
        return PixelProjector(
            render::Camera::lookAt(k.positionMm.cast<float>(), k.targetMm.cast<float>(),
                                   k.up.cast<float>(), float(k.fovDeg)),
            640, 480);
    };
    const PixelProjector pl = projector(l), pr = projector(r);
    EXPECT_NEAR(pl.project(c.targetMm)->x(), pr.project(c.targetMm)->x(), 1e-3);
    const Eigen::Vector3d nearer = c.targetMm + 3.0 * (c.positionMm - c.targetMm).normalized();
    EXPECT_GT(pl.project(nearer)->x() - pr.project(nearer)->x(), 1.0);
}

// shadow-study --stereo: the disparity of the tip and of its shadow's tip measured in the two
// views' renders agrees with their geometry within half a pixel, the tip's within a pixel of
// its apex's projections, and the tip's disparity grows with its height.
TEST(ShadowStudy, StereoDisparityMeasuredAgreesWithGeometry) {
    const fs::path dir = test::testOutputDir("shadow-study-stereo");
    ASSERT_EQ(run("--stereo --sweep tip_height=0,1.5,3 --size 320x240 --quiet -o " + dir.string()),
              0);
    const auto rows = readCsv(dir / "study.csv");
    ASSERT_EQ(rows.size(), 3u);
    double last = -1;
    for (const auto& r : rows) {
        SCOPED_TRACE("tip_height " + r.at("tip_height"));
        EXPECT_NEAR(num(r, "disparity_px_measured"), num(r, "disparity_px_predicted"), 0.5);
        EXPECT_NEAR(num(r, "shadow_disparity_px_measured"), num(r, "shadow_disparity_px_predicted"),
                    0.5);
        EXPECT_GT(num(r, "disparity_px_measured"), last);
        last = num(r, "disparity_px_measured");
    }
    const nlohmann::json row =
        nlohmann::json::parse(readFileText(dir / "rows" / "config_0002.json"));
    EXPECT_NEAR(row["stereo"]["disparity_px_measured"].get<double>(),
                row["stereo"]["apex_disparity_px"].get<double>(), 1.0);
    EXPECT_TRUE(fs::exists(dir / "study.png"));
}

// The wide-angle lens's projection and its inverse: directions round-trip through pixels, the
// axis lands at the image's centre, the field's edge on the inscribed circle, and the angle
// from the axis grows linearly with the distance from the centre (equidistant).
TEST(ShadowStudy, WideAngleProjectionInvertsExactly) {
    const WideAngleLens lens{120.0, 640, 480};
    EXPECT_NEAR((*lens.pixelOf({0, 0, -1}) - Eigen::Vector2d(320, 240)).norm(), 0.0, 1e-9);
    const double edge = 60.0 * M_PI / 180.0;
    const Eigen::Vector2d top = *lens.pixelOf({0, std::sin(edge), -std::cos(edge)});
    EXPECT_NEAR(top.y(), 0.0, 1e-9);  // +y up: the top of the circle
    const Eigen::Vector2d half = *lens.pixelOf({std::sin(edge / 2), 0, -std::cos(edge / 2)});
    EXPECT_NEAR(half.x(), 320 + 120, 1e-9);
    for (int i = 0; i < 200; ++i) {
        const Eigen::Vector2d px(80 + 480 * ((i * 37) % 200) / 200.0,
                                 480 * ((i * 91) % 200) / 200.0);
        const auto d = lens.directionOf(px);
        if ((px - Eigen::Vector2d(320, 240)).norm() > 240) {
            EXPECT_FALSE(d) << px.transpose();
            continue;
        }
        ASSERT_TRUE(d) << px.transpose();
        EXPECT_NEAR(d->norm(), 1.0, 1e-12);
        EXPECT_NEAR((*lens.pixelOf(*d) - px).norm(), 0.0, 1e-9) << px.transpose();
    }
    EXPECT_FALSE(lens.pixelOf({0, 1, 0.1}));  // beyond the field
}

// The study through the wide-angle viewing system: the camera at the pupil, 120 degrees of
// field; the cue measured in the renders (meshes and gel drawn through the lens) agrees with
// the geometry projected through the lens's exact inverse.
TEST(ShadowStudy, MeasuredCueAgreesWithGeometryThroughTheWideAngleLens) {
    const fs::path dir = test::testOutputDir("shadow-study-wide");
    fs::create_directories(dir);
    std::string text = readFileText(studyScene());
    const std::size_t camera = text.find("\"camera\": {");
    const std::size_t render = text.find("\"render\": {");
    ASSERT_NE(camera, std::string::npos);
    text = text.substr(0, camera) +
           R"("camera": { "projection": "wide_angle", "keyframes": [ { "time": 0.0,
               "position_mm": [0.0, 0.0, 8.0], "target_mm": [0.0, 0.0, -11.2],
               "fov_deg": 110 } ] },
  )" + text.substr(render);
    // The scene's meshes are found beside it.
    const fs::path sceneDir = dir / "scene";
    fs::create_directories(sceneDir);
    if (!fs::exists(sceneDir / "meshes"))
        fs::create_directory_symlink(fs::path(VITREO_SOURCE_DIR) / "scenes" / "meshes",
                                     sceneDir / "meshes");
    const fs::path scene = sceneDir / "wide_study.json";
    std::ofstream(scene) << text;
    ASSERT_EQ(run(scene.string() + " --sweep tip_height=0,1,2,3 --size 320x240 --quiet -o " +
                  (dir / "out").string()),
              0);
    const fs::path outDir = dir / "out";
    const auto rows = readCsv(outDir / "study.csv");
    ASSERT_EQ(rows.size(), 4u);
    double last = -1;
    for (const auto& r : rows) {
        SCOPED_TRACE("tip_height " + r.at("tip_height"));
        ASSERT_EQ(r.at("measured"), "1");
        const double tol = std::max(2.0, 0.05 / num(r, "mm_per_px"));
        EXPECT_NEAR(num(r, "gap_px_measured"), num(r, "gap_px_predicted"), tol);
        // Within 0.05 mm or 2 px (at 320x240 through 110 degrees a pixel is about 0.09 mm).
        EXPECT_NEAR(num(r, "foot_to_shadow_mm_measured"), num(r, "foot_to_shadow_mm_predicted"),
                    std::max(0.05, 2 * num(r, "mm_per_px")));
        EXPECT_GE(num(r, "gap_px_measured"), last);
        last = num(r, "gap_px_measured");
    }
}
