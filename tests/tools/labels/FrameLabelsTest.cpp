// The labels of `vitreo render --labels` read back from the files with code of the test's own
// (OpenCV's decoders, the camera model written out here) and checked against the pixels: the
// tip's pixel is K applied to its world position, the mask shows the instrument there, the depth
// image's retina pixels lie on the retina's sphere, the shadow image agrees with the lamp's
// visibility that the shadow study measures from four renders, and a stereo pair's views
// each hold.
#include <gtest/gtest.h>

#include "RunVitreo.h"

#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tools/labels/FrameLabels.h"
#include "tools/scene/EyeModel.h"
#include "tools/scene/SceneRenderer.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/scene/VitreousField.h"
#include "tools/studies/ShadowStudy.h"

namespace vitreo {
namespace frame_labels_test {

namespace fs = std::filesystem;

const std::string kStudyScene = std::string(VITREO_SOURCE_DIR) + "/scenes/shadow_study.json";

cv::Mat readUnchanged(const fs::path& file) {
    return cv::imread(file.string(), cv::IMREAD_UNCHANGED);
}

// The depth image's "Z" channel through the OpenEXR library itself (OpenCV's reader knows only
// colour and luminance channels).
cv::Mat readDepthExr(const fs::path& file) {
    Imf::InputFile in(file.c_str());
    const Imath::Box2i win = in.header().dataWindow();
    const int w = win.max.x - win.min.x + 1, h = win.max.y - win.min.y + 1;
    cv::Mat z(h, w, CV_32FC1, cv::Scalar(-1.0f));
    Imf::FrameBuffer fb;
    char* origin = reinterpret_cast<char*>(z.ptr<float>(0)) -
                   (std::ptrdiff_t(win.min.x) + std::ptrdiff_t(win.min.y) * w) * sizeof(float);
    fb.insert("Z", Imf::Slice(Imf::FLOAT, origin, sizeof(float), sizeof(float) * std::size_t(w)));
    in.setFrameBuffer(fb);
    in.readPixels(win.min.y, win.max.y);
    return z;
}

Eigen::Matrix3d matrix3(const nlohmann::json& j) {
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m(r, c) = j[r][c].get<double>();
    return m;
}
Eigen::Matrix4d matrix4(const nlohmann::json& j) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = j[r][c].get<double>();
    return m;
}
Eigen::Vector3d vec3(const nlohmann::json& j) {
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// The pinhole model as the labels document it: camera frame x right, y up, looking down -z;
// (u, v, 1) ~ K (x, -y, -z).
Eigen::Vector2d projectWithK(const nlohmann::json& camera, const Eigen::Vector3d& world) {
    const Eigen::Matrix4d cameraFromWorld = matrix4(camera["world_from_camera"]).inverse();
    const Eigen::Vector4d c = cameraFromWorld * world.homogeneous();
    const Eigen::Vector3d uvw = matrix3(camera["K"]) * Eigen::Vector3d(c.x(), -c.y(), -c.z());
    return uvw.head<2>() / uvw.z();
}

// The world point seen through pixel centre (u, v) at view-axis depth z.
Eigen::Vector3d backProject(const nlohmann::json& camera, double u, double v, double z) {
    const Eigen::Vector3d ray = matrix3(camera["K"]).inverse() * Eigen::Vector3d(u, v, 1.0);
    const Eigen::Vector4d c(ray.x() * z, -ray.y() * z, -z, 1.0);
    return (matrix4(camera["world_from_camera"]) * c).head<3>();
}

// Whether `id` is in the mask within 1 px of `px`.
bool maskHas(const cv::Mat& mask, const Eigen::Vector2d& px, std::uint16_t id) {
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int x = int(px.x()) + dx, y = int(px.y()) + dy;
            if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows &&
                (mask.at<std::uint16_t>(y, x) & 0x7fff) == id)
                return true;
        }
    return false;
}

// One view's files against its JSON: K, the mask at the tips, the depth on the retina.
void checkView(const nlohmann::json& camera, const nlohmann::json& labels, const char* view,
               const fs::path& dir, const std::string& stem, double retinaRadius) {
    SCOPED_TRACE(stem);
    const cv::Mat mask = readUnchanged(dir / (stem + "_mask.png"));
    const cv::Mat shadow = readUnchanged(dir / (stem + "_shadow.png"));
    const cv::Mat depth = readDepthExr(dir / (stem + "_depth.exr"));
    ASSERT_EQ(mask.type(), CV_16UC1);
    ASSERT_EQ(shadow.type(), CV_16UC1);
    ASSERT_EQ(depth.type(), CV_32FC1);
    ASSERT_EQ(mask.cols, camera["width"].get<int>());
    ASSERT_EQ(depth.size(), mask.size());
    auto at = [&](const nlohmann::json& j) { return view ? j[view] : j; };
    int visibleTips = 0;
    for (const nlohmann::json& t : labels["instruments"]) {
        const Eigen::Vector2d px(at(t["tip_px"])[0].get<double>(),
                                 at(t["tip_px"])[1].get<double>());
        EXPECT_LT((projectWithK(camera, vec3(t["tip_mm"])) - px).norm(), 1e-6) << t["name"];
        if (at(t["tip_visible"]).get<bool>()) {
            ++visibleTips;
            EXPECT_TRUE(maskHas(mask, px, t["id"].get<std::uint16_t>())) << t["name"];
        }
        EXPECT_NEAR(t["tip_to_retina_mm"].get<double>(), retinaRadius - vec3(t["tip_mm"]).norm(),
                    1e-9);
        if (!t["shadow_tip_mm"].is_null()) {
            EXPECT_NEAR(vec3(t["shadow_tip_mm"]).norm(), retinaRadius, 1e-6);
            const Eigen::Vector2d s(at(t["shadow_tip_px"])[0].get<double>(),
                                    at(t["shadow_tip_px"])[1].get<double>());
            EXPECT_LT((projectWithK(camera, vec3(t["shadow_tip_mm"])) - s).norm(), 1e-6);
            if (at(t["shadow_visible"]).get<bool>()) {
                // The shadow's tip lies at its edge: dark within 2 px, the retina under it.
                double darkest = 1.0;
                for (int dy = -2; dy <= 2; ++dy)
                    for (int dx = -2; dx <= 2; ++dx)
                        darkest = std::min(
                            darkest,
                            shadow.at<std::uint16_t>(int(s.y()) + dy, int(s.x()) + dx) / 65535.0);
                EXPECT_LT(darkest, 0.5) << "no shadow at its tip";
                EXPECT_TRUE(maskHas(mask, s, 1000));
            }
        }
    }
    EXPECT_GE(visibleTips, 1);
    // Every retina pixel's depth puts its point on the retina's sphere (the mesh's facets lie
    // within 0.05 mm of it at this tessellation).
    int retina = 0, off = 0;
    for (int y = 0; y < mask.rows; y += 3)
        for (int x = 0; x < mask.cols; x += 3) {
            if ((mask.at<std::uint16_t>(y, x) & 0x7fff) != 1000) continue;
            ++retina;
            const Eigen::Vector3d p = backProject(camera, x + 0.5, y + 0.5, depth.at<float>(y, x));
            if (std::abs(p.norm() - retinaRadius) > 0.05) ++off;
        }
    EXPECT_GT(retina, 1000);
    EXPECT_EQ(off, 0) << "of " << retina << " retina pixels";
}

TEST(FrameLabels, TipsMaskDepthAndShadowAgreeWithTheCameraAndThePixels) {
    const fs::path dir = test::testOutputDir("labels-mono");
    const test::RunResult r =
        test::runVitreo({"render", kStudyScene, "--frames", "0:0", "--size", "320x240", "--labels",
                         "--quiet", "-o", dir.string()});
    ASSERT_EQ(r.exitCode, 0) << r.all();
    const nlohmann::json labels =
        nlohmann::json::parse(readFileText(dir / "labels" / "frame_0000.json"));
    const Scene scene = loadScene(kStudyScene);
    ASSERT_TRUE(labels.contains("camera"));
    EXPECT_EQ(labels["instruments"].size(), scene.instruments.size());
    EXPECT_FALSE(labels["lamp"].is_null());
    checkView(labels["camera"], labels, nullptr, dir / "labels", "frame_0000",
              retinaRadiusMm(scene.eye));
    const nlohmann::json summary = nlohmann::json::parse(readFileText(dir / "summary.json"));
    EXPECT_EQ(summary["frames"][0]["labels"], "labels/frame_0000.json");
}

TEST(FrameLabels, StereoPairHasEachViewsCameraAndLabels) {
    const fs::path dir = test::testOutputDir("labels-stereo");
    const test::RunResult r =
        test::runVitreo({"render", kStudyScene, "--frames", "0:0", "--size", "320x240", "--labels",
                         "--stereo", "--quiet", "-o", dir.string()});
    ASSERT_EQ(r.exitCode, 0) << r.all();
    const nlohmann::json labels =
        nlohmann::json::parse(readFileText(dir / "labels" / "frame_0000.json"));
    const Scene scene = loadScene(kStudyScene);
    for (const char* view : {"left", "right"}) {
        ASSERT_TRUE(labels["cameras"].contains(view));
        checkView(labels["cameras"][view], labels, view, dir / "labels",
                  std::string("frame_0000_") + view, retinaRadiusMm(scene.eye));
    }
    // The views converge on the target behind the tip: the raised tip has crossed disparity.
    const nlohmann::json& tip = labels["instruments"][0]["tip_px"];
    EXPECT_GT(tip["left"][0].get<double>() - tip["right"][0].get<double>(), 0.0);
}

TEST(FrameLabels, ShadowImageIsTheVisibilityTheStudyMeasures) {
    const StudySetup setup = makeStudySetup(loadScene(kStudyScene));
    StudyConfig config{0, setup.defaults};
    at(config.values, StudyParam::TipHeight) = 1.5;
    Scene work;
    applyConfig(setup, config, work);
    constexpr int kW = 320, kH = 240;
    SceneRenderer renderer(work, render::GlBackend::OSMesa, kW, kH);
    const VitreousGrids gel = buildVitreous(work);
    const std::vector<PoseKey> poses = posesAt(work, 0.0);
    render::PixelLabels pixels;
    StudyImages images;
    images.full =
        renderer.renderFrame(gel.density.get(), poses, 0.0, false, StereoView::Centre, &pixels);
    renderer.setInstrumentShadows(false);
    images.noShadow = renderer.renderFrame(gel.density.get(), poses, 0.0);
    renderer.setInstrumentsVisible(false);
    images.noInstruments = renderer.renderFrame(gel.density.get(), poses, 0.0);
    work.instruments[setup.lightPipe].lamp->intensityCd = 0.0;
    images.noLamp = renderer.renderFrame(gel.density.get(), poses, 0.0);
    const cv::Mat measured = lampVisibility(images, MeasureSettings{}.minLampShare);
    const cv::Mat silhouette = silhouetteMask(images, MeasureSettings{}.silhouetteThreshold);

    // Over the retina the lamp lights, outside the instruments' silhouettes: the labels'
    // visibility against the one measured from the renders' luminance (8-bit sRGB renders:
    // a few hundredths of quantisation where the lamp's share is small).
    double sumAbs = 0;
    int n = 0, shadowBoth = 0, shadowEither = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const float m = measured.at<float>(y, x);
            if (!std::isfinite(m) || silhouette.at<std::uint8_t>(y, x) ||
                pixels.id.at<std::uint16_t>(y, x) != std::uint16_t(LabelId::Retina))
                continue;
            const float l = pixels.visibility.at<float>(y, x);
            sumAbs += std::abs(double(l) - double(m));
            ++n;
            shadowBoth += (l < 0.5f && m < 0.5f) ? 1 : 0;
            shadowEither += (l < 0.5f || m < 0.5f) ? 1 : 0;
        }
    ASSERT_GT(n, 10000);
    ASSERT_GT(shadowEither, 50);
    EXPECT_LT(sumAbs / n, 0.02);
    EXPECT_GT(double(shadowBoth) / shadowEither, 0.9) << "shadow regions' overlap";

    // The cue read from the label images (the instruments' pixels of the mask, the labels'
    // visibility on the retina) as the study reads it from the renders.
    cv::Mat labelSilhouette(kH, kW, CV_8UC1, cv::Scalar(0));
    cv::Mat labelVisibility(kH, kW, CV_32FC1, cv::Scalar(std::nanf("")));
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const std::uint16_t id = pixels.id.at<std::uint16_t>(y, x);
            if (id >= 1 && id <= work.instruments.size())
                labelSilhouette.at<std::uint8_t>(y, x) = 255;
            if (id == std::uint16_t(LabelId::Retina))
                labelVisibility.at<float>(y, x) = pixels.visibility.at<float>(y, x);
        }
    const PixelProjector projector(renderer.camera(0.0), kW, kH);
    const ShadowPredictor predictor(setup, work, renderer.instrumentMesh(setup.vitrector),
                                    projector);
    const ShadowPrediction p = predictor.predict();
    const CueGeometry where{projector, setup.retinaRadiusMm, p.apexPx, poses[setup.vitrector].tipMm,
                            &work.eye};
    const ShadowMeasurement fromRenders = measureShadow(images, where);
    const ShadowMeasurement fromLabels = readCue(labelSilhouette, labelVisibility, where);
    ASSERT_TRUE(fromRenders.ok) << fromRenders.failure;
    ASSERT_TRUE(fromLabels.ok) << fromLabels.failure;
    EXPECT_LT((fromLabels.shadowTipPx - fromRenders.shadowTipPx).norm(), 1.0);
    EXPECT_NEAR(fromLabels.gapPx, fromRenders.gapPx, 1.0);
    EXPECT_NEAR(fromLabels.penumbraPx, fromRenders.penumbraPx, 0.1 * fromRenders.penumbraPx + 0.5);

    // The labels' shadow tip (the apex's shadow from the lamp's centre) is seen.
    const std::vector<LabelledView> views{{"", renderer.camera(0.0), kW, kH, pixels}};
    const nlohmann::json j =
        frameLabelsJson(work, poses, 0, 0.0, views, nlohmann::json::object(), LabelSettings{});
    EXPECT_TRUE(j["instruments"][int(setup.vitrector)]["shadow_visible"].get<bool>());
}

TEST(FrameLabels, LabelOptionsAreCheckedBeforeAnythingIsWritten) {
    const fs::path dir = test::testOutputDir("labels-bad");
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"render", "--gel-threshold", "0.3"},
          {"render", "--labels", "--gel-threshold", "2"},
          {"render", std::string(VITREO_SOURCE_DIR) + "/scenes/wide_angle.json", "--labels"}}) {
        std::vector<std::string> a = args;
        a.insert(a.end(), {"--quiet", "-o", dir.string()});
        const test::RunResult r = test::runVitreo(a);
        EXPECT_EQ(r.exitCode, 2) << r.all();
        EXPECT_EQ(test::lineCount(r.err), 1) << r.err;
        EXPECT_FALSE(fs::exists(dir));
    }
}

}  // namespace frame_labels_test
}  // namespace vitreo
