// Scene files: the examples load; every kind of bad input is one InputError naming the file and
// the place (line:column or JSON pointer) and what was expected.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/Error.h"
#include "tools/scene/Scene.h"

namespace fs = std::filesystem;
using vitreo::InputError;

namespace {

fs::path scenesDir() {
    return fs::path(VITREO_SOURCE_DIR) / "scenes";
}

// Writes `text` as a scene next to the examples (so relative mesh paths resolve) and returns
// the message loadScene throws.
std::string errorOf(const std::string& text) {
    // One folder per test: ctest runs the tests of this file as parallel processes.
    const fs::path file = fs::path(VITREO_BINARY_DIR) / "test-scenes" /
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() /
                          "bad.json";
    fs::create_directories(file.parent_path());
    fs::create_directories(file.parent_path() / "meshes");
    fs::copy_file(scenesDir() / "meshes" / "vitrector.obj",
                  file.parent_path() / "meshes" / "vitrector.obj",
                  fs::copy_options::overwrite_existing);
    std::ofstream(file) << text;
    try {
        vitreo::loadScene(file);
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

const char* kHead = R"({ "format": "vitreo-scene", "version": 1, )";

}  // namespace

TEST(Scene, EveryExampleLoads) {
    int count = 0;
    for (const auto& entry : fs::directory_iterator(scenesDir())) {
        if (entry.path().extension() != ".json" || entry.path().filename() == "scene.schema.json")
            continue;
        SCOPED_TRACE(entry.path().string());
        const vitreo::Scene s = vitreo::loadScene(entry.path());
        EXPECT_GT(s.frames, 0);
        EXPECT_FALSE(s.camera.empty());
        ++count;
    }
    EXPECT_GE(count, 1);
    EXPECT_TRUE(fs::exists(vitreo::defaultScenePath()));
}

TEST(Scene, SyntaxErrorNamesLineAndColumn) {
    const std::string e = errorOf("{\n  \"format\": \"vitreo-scene\",\n  \"version\": 1,,\n}");
    EXPECT_NE(e.find("bad.json:3:"), std::string::npos) << e;
}

TEST(Scene, WrongTypeNamesJsonPointer) {
    const std::string e = errorOf(std::string(kHead) + R"("render": { "width": "wide" } })");
    EXPECT_NE(e.find("/render/width: expected an integer"), std::string::npos) << e;
}

TEST(Scene, UnknownKeyIsATypo) {
    const std::string e = errorOf(std::string(kHead) + R"("timeline": { "frame": 3 } })");
    EXPECT_NE(e.find("/timeline/frame: unknown key"), std::string::npos) << e;
}

TEST(Scene, OutOfRangeValues) {
    EXPECT_NE(errorOf(std::string(kHead) + R"("eye": { "globe_diameter_mm": -3 } })")
                  .find("/eye/globe_diameter_mm: expected a number in"),
              std::string::npos);
    const std::string cone = errorOf(std::string(kHead) + R"("instruments": [
        { "type": "light_pipe", "lamp": { "cone_angle_deg": 200 },
          "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] } ] })");
    EXPECT_NE(cone.find("/instruments/0/lamp/cone_angle_deg"), std::string::npos) << cone;
    const std::string outside = errorOf(std::string(kHead) + R"("instruments": [
        { "type": "vitrector",
          "keyframes": [ { "tip_mm": [0, 0, 30], "direction": [0, 0, -1] } ] } ] })");
    EXPECT_NE(outside.find("/instruments/0/keyframes/0/tip_mm"), std::string::npos) << outside;
}

TEST(Scene, LightingKeysSayWhatTheyExpect) {
    auto pipe = [](const std::string& lamp) {
        return std::string(kHead) + R"("instruments": [ { "type": "light_pipe", "lamp": )" + lamp +
               R"(, "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] } ] })";
    };
    const std::string old =
        errorOf(std::string(kHead) + R"("render": { "microscope_light": 0.2 } })");
    EXPECT_NE(old.find("/render/microscope_light: expected microscope_lux"), std::string::npos)
        << old;
    const std::string both = errorOf(pipe(R"({ "flux_lm": 20, "intensity": 30 })"));
    EXPECT_NE(both.find("/instruments/0/lamp/intensity: expected either flux_lm or intensity"),
              std::string::npos)
        << both;
    const std::string falloff = errorOf(pipe(R"({ "falloff": 0.3 })"));
    EXPECT_NE(falloff.find("/instruments/0/lamp/falloff: expected no falloff with the lobe"),
              std::string::npos)
        << falloff;
    EXPECT_EQ(errorOf(pipe(R"({ "profile": "cone", "falloff": 0.3, "intensity": 30 })")),
              "no error");
    const std::string exponent = errorOf(pipe(R"({ "profile": "cone", "exponent": 4 })"));
    EXPECT_NE(exponent.find("/instruments/0/lamp/exponent"), std::string::npos) << exponent;
    const std::string g = errorOf(std::string(kHead) + R"("vitreous": { "optics": { "g": 1 } } })");
    EXPECT_NE(g.find("/vitreous/optics/g: expected a number in"), std::string::npos) << g;
    const std::string field =
        errorOf(std::string(kHead) + R"("eye": { "fundus_image_field_deg": 90 } })");
    EXPECT_NE(field.find("/eye/fundus_image_field_deg: expected a fundus_image"), std::string::npos)
        << field;
}

TEST(Scene, MissingMeshFile) {
    const std::string e = errorOf(std::string(kHead) + R"("instruments": [
        { "type": "vitrector", "mesh": "meshes/nope.obj",
          "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] } ] })");
    EXPECT_NE(e.find("/instruments/0/mesh: file not found"), std::string::npos) << e;
}

TEST(Scene, WrongFormatOrVersion) {
    EXPECT_NE(errorOf(R"({ "format": "other", "version": 1 })").find("/format"), std::string::npos);
    EXPECT_NE(errorOf(R"({ "format": "vitreo-scene", "version": 7 })").find("/version"),
              std::string::npos);
}

TEST(Scene, PosesInterpolateThroughKeysAndFollowThePort) {
    const vitreo::Scene s = vitreo::loadScene(vitreo::defaultScenePath());
    const vitreo::InstrumentSpec& v = s.instruments.at(0);
    ASSERT_TRUE(v.portMm.has_value());
    for (const vitreo::PoseKey& k : v.keys) {
        const vitreo::PoseKey p = vitreo::poseAt(v.keys, k.timeS);
        EXPECT_LT((p.tipMm - k.tipMm).norm(), 1e-9);
        EXPECT_NEAR(p.direction.dot((k.tipMm - *v.portMm).normalized()), 1.0, 1e-9);
    }
    // Between keys the path is smooth: no jump larger than the keys' spacing.
    const vitreo::PoseKey a = vitreo::poseAt(v.keys, 0.35), b = vitreo::poseAt(v.keys, 0.36);
    EXPECT_LT((a.tipMm - b.tipMm).norm(), 0.1);
}

TEST(Scene, BadOutputPatternNamesTheJsonPath) {
    for (const char* pattern : {"%n%04d.png", "frame_%s.png", "frame_%04d.bmp", "a/%04d.png"}) {
        SCOPED_TRACE(pattern);
        const std::string e =
            errorOf(std::string(kHead) + R"("output": { "pattern": ")" + pattern + R"(" } })");
        EXPECT_NE(e.find("bad.json: /output/pattern: "), std::string::npos) << e;
        EXPECT_NE(e.find("expected a file name with one %04d-style field"), std::string::npos) << e;
    }
    const fs::path file = fs::path(VITREO_BINARY_DIR) / "test-scenes" / "pattern-ok.json";
    fs::create_directories(file.parent_path());
    std::ofstream(file) << kHead << R"("output": { "pattern": "shot_%03d.exr" } })";
    const vitreo::Scene s = vitreo::loadScene(file);
    EXPECT_EQ(s.outputPattern.fileName(4), "shot_004.exr");
    EXPECT_TRUE(s.outputPattern.linear());
}

TEST(Scene, UpParallelToTheViewIsRefusedWhereItIsWritten) {
    const std::string e = errorOf(std::string(kHead) + R"("camera": { "keyframes": [
        { "position_mm": [0, 0, 40], "target_mm": [0, 0, -8], "up": [0, 0, 1] } ] } })");
    EXPECT_NE(e.find("/camera/keyframes/0/up: expected an up vector not parallel"),
              std::string::npos)
        << e;
}

TEST(Scene, NumberOverflowIsPlacedAndExplained) {
    const std::string e = errorOf(std::string(kHead) + "\n  \"timeline\": { \"fps\": 1e400 } }");
    EXPECT_NE(e.find("bad.json:2:"), std::string::npos) << e;
    EXPECT_NE(e.find("1e400"), std::string::npos) << e;
    EXPECT_EQ(e.find("json.exception"), std::string::npos) << e;
}

TEST(Scene, DeepNestingIsRefusedWithItsPlace) {
    // 100,000 levels: the parser would accept them, and quoting the value in an error message
    // would recurse once per level.
    const std::string deep = std::string(kHead) + "\n  \"title\": " + std::string(100000, '[') +
                             std::string(100000, ']') + " }";
    const std::string e = errorOf(deep);
    EXPECT_NE(e.find("bad.json:2:"), std::string::npos) << e.substr(0, 200);
    EXPECT_NE(e.find("nested deeper than 64 levels"), std::string::npos) << e.substr(0, 200);
    EXPECT_LT(e.size(), 200u);
}

TEST(Scene, DuplicateKeyNamesBothPlaces) {
    const std::string e =
        errorOf(std::string(kHead) + "\n  \"timeline\": { \"frames\": 3,\n    \"frames\": 4 } }");
    EXPECT_NE(e.find("bad.json:3:5: key \"frames\" appears twice in one object (first at 2:17"),
              std::string::npos)
        << e;
    // The same key in two different objects is fine, and so is a key-like string as a value.
    const fs::path file = fs::path(VITREO_BINARY_DIR) / "test-scenes" / "dup-ok.json";
    fs::create_directories(file.parent_path());
    std::ofstream(file) << kHead << R"("title": "frames", "timeline": { "frames": 3 },
        /* "frames": 9 in a comment */ "render": { "width": 64 } })";
    EXPECT_NO_THROW(vitreo::loadScene(file));
}

TEST(Scene, HugeFundusImageIsRefusedFromItsHeader) {
    // A PNG header announcing 20000 x 20000 pixels: a few bytes on disk, 1.6 GB decoded.
    const fs::path dir = fs::path(VITREO_BINARY_DIR) / "test-scenes" / "huge-fundus";
    fs::create_directories(dir);
    const unsigned char header[] = {0x89, 'P', 'N',  'G',  '\r', '\n', 0x1a, '\n', 0,    0,
                                    0,    13,  'I',  'H',  'D',  'R',  0,    0,    0x4e, 0x20,
                                    0,    0,   0x4e, 0x20, 8,    6,    0,    0,    0};
    std::ofstream(dir / "huge.png", std::ios::binary)
        .write(reinterpret_cast<const char*>(header), sizeof header);
    std::ofstream(dir / "scene.json") << kHead << R"("eye": { "fundus_image": "huge.png" } })";
    try {
        vitreo::loadScene(dir / "scene.json");
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("scene.json: /eye/fundus_image"), std::string::npos) << m;
        EXPECT_NE(m.find("an image of 20000 x 20000 pixels"), std::string::npos) << m;
    }
}
