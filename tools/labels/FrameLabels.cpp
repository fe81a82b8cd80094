// The labels of a frame: the geometry's points projected through K, checked against the
// label pass's depth, and the label images encoded.
#include "tools/labels/FrameLabels.h"

#include <cmath>
#include <numbers>

#include "tools/common/AtomicFile.h"
#include "tools/imaging/ImageFile.h"
#include "tools/imaging/codecs/ExrCodec.h"
#include "tools/scene/EyeModel.h"
#include "tools/scene/VitreousField.h"
#include "tools/studies/PixelProjector.h"

namespace vitreo {

namespace {

nlohmann::json toJson(const Eigen::Vector3d& v) {
    return {v.x(), v.y(), v.z()};
}
nlohmann::json toJson(const Eigen::Vector2d& v) {
    return {v.x(), v.y()};
}
template <int N>
nlohmann::json rowsOf(const Eigen::Matrix<double, N, N>& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < N; ++r) {
        nlohmann::json row = nlohmann::json::array();
        for (int c = 0; c < N; ++c) row.push_back(m(r, c));
        rows.push_back(row);
    }
    return rows;
}

// A point as one view sees it: its pixel through K, its depth along the view axis, and
// whether it is seen: the first surface on its pixel's ray is its own object's (`ownId`: an
// instrument's body lies in front of its apex when it points away) or lies no more than the
// tolerance in front of it.
struct SeenPoint {
    Eigen::Vector2d px{0, 0};
    double depthMm = 0;
    bool inImage = false, visible = false;
};

SeenPoint see(const LabelledView& view, const Eigen::Vector3d& world, std::uint16_t ownId,
              const LabelSettings& settings) {
    SeenPoint s;
    const Eigen::Affine3d cameraFromWorld = view.camera.worldFromCamera().cast<double>().inverse();
    const Eigen::Vector3d c = cameraFromWorld * world;
    s.depthMm = -c.z();
    if (!(s.depthMm > 0)) return s;
    const Eigen::Vector3d uvw =
        intrinsicsOf(view.camera, view.width, view.height) * Eigen::Vector3d(c.x(), -c.y(), -c.z());
    s.px = uvw.head<2>() / uvw.z();
    s.inImage = s.px.x() >= 0 && s.px.y() >= 0 && s.px.x() < view.width && s.px.y() < view.height;
    if (!s.inImage) return s;
    const int row = int(s.px.y()), col = int(s.px.x());
    const float first = view.pixels.depthMm.at<float>(row, col);
    s.visible = view.pixels.id.at<std::uint16_t>(row, col) == ownId ||
                double(first) >= s.depthMm - settings.occlusionToleranceMm;
    return s;
}

// One view's value, or the views' values by name; `value` takes the view's index.
template <typename F>
nlohmann::json perView(const std::vector<LabelledView>& views, F value) {
    if (views.size() == 1 && views[0].name.empty()) return value(std::size_t(0));
    nlohmann::json out = nlohmann::json::object();
    for (std::size_t v = 0; v < views.size(); ++v) out[views[v].name] = value(v);
    return out;
}

nlohmann::json cameraJson(const LabelledView& v) {
    return {{"K", rowsOf<3>(intrinsicsOf(v.camera, v.width, v.height))},
            {"world_from_camera",
             rowsOf<4>(Eigen::Matrix4d(v.camera.worldFromCamera().cast<double>().matrix()))},
            {"width", v.width},
            {"height", v.height},
            {"vertical_fov_deg", v.camera.verticalFovDeg}};
}

}  // namespace

Eigen::Matrix3d intrinsicsOf(const render::Camera& camera, int width, int height) {
    const double tanHalf = std::tan(0.5 * camera.verticalFovDeg * std::numbers::pi / 180.0);
    const double f = 0.5 * height / tanHalf;  // square pixels: the same along both axes
    Eigen::Matrix3d k;
    k << f, 0, 0.5 * width, 0, f, 0.5 * height, 0, 0, 1;
    return k;
}

nlohmann::json frameLabelsJson(const Scene& scene, const std::vector<PoseKey>& poses, int frame,
                               double timeS, const std::vector<LabelledView>& views,
                               const nlohmann::json& parameters, const LabelSettings& settings) {
    nlohmann::json out;
    if (views.size() == 1 && views[0].name.empty()) {
        out["camera"] = cameraJson(views[0]);
    } else {
        for (const LabelledView& v : views) out["cameras"][v.name] = cameraJson(v);
    }
    const double retinaR = retinaRadiusMm(scene.eye);
    // The lamp the shadows are of: the renderer's first spot, the first light pipe's.
    std::optional<std::size_t> lampOf;
    for (std::size_t i = 0; i < scene.instruments.size() && i < poses.size(); ++i)
        if (scene.instruments[i].lamp && !lampOf) lampOf = i;
    nlohmann::json instruments = nlohmann::json::array();
    for (std::size_t i = 0; i < scene.instruments.size() && i < poses.size(); ++i) {
        const InstrumentSpec& spec = scene.instruments[i];
        const Eigen::Vector3d tip = poses[i].tipMm;
        const std::uint16_t id = instrumentLabel(i);
        nlohmann::json t{{"id", id},
                         {"name", spec.name},
                         {"tip_mm", toJson(tip)},
                         {"direction", toJson(poses[i].direction.normalized())},
                         {"tip_to_retina_mm", retinaR - tip.norm()}};
        std::vector<SeenPoint> tips;
        for (const LabelledView& v : views) tips.push_back(see(v, tip, id, settings));
        t["tip_px"] = perView(views, [&](std::size_t v) { return toJson(tips[v].px); });
        t["tip_depth_mm"] = perView(views, [&](std::size_t v) { return tips[v].depthMm; });
        t["tip_visible"] = perView(views, [&](std::size_t v) { return tips[v].visible; });
        // The shadow of the tip: where the lamp's ray through it meets the retina. None for
        // the lamp's own instrument, an instrument that casts none, or without a lamp.
        std::optional<Eigen::Vector3d> shadow;
        if (lampOf && *lampOf != i && spec.castsShadow)
            shadow = rayExitSphere(poses[*lampOf].tipMm, tip, retinaR);
        if (shadow) {
            std::vector<SeenPoint> seen;
            for (const LabelledView& v : views)
                seen.push_back(see(v, *shadow, std::uint16_t(LabelId::Retina), settings));
            t["shadow_tip_mm"] = toJson(*shadow);
            t["shadow_tip_px"] = perView(views, [&](std::size_t v) { return toJson(seen[v].px); });
            t["shadow_visible"] = perView(views, [&](std::size_t v) { return seen[v].visible; });
        } else {
            t["shadow_tip_mm"] = nullptr;
            t["shadow_tip_px"] = nullptr;
            t["shadow_visible"] = perView(views, [](std::size_t) { return false; });
        }
        instruments.push_back(t);
    }
    out["instruments"] = instruments;
    if (lampOf) {
        const InstrumentSpec& spec = scene.instruments[*lampOf];
        out["lamp"] = {{"instrument_id", instrumentLabel(*lampOf)},
                       {"position_mm", toJson(poses[*lampOf].tipMm)},
                       {"direction", toJson(poses[*lampOf].direction.normalized())},
                       {"source_diameter_mm", spec.lamp->sourceSizeMm}};
    } else {
        out["lamp"] = nullptr;
    }
    nlohmann::json params{
        {"file", scene.file.filename().string()}, {"frame", frame}, {"time_s", timeS}};
    for (const auto& [key, value] : parameters.items()) params[key] = value;
    out["scene"] = params;
    out["mask_ids"] = {{"background", int(LabelId::None)},
                       {"instruments", "1 + the instrument's index in the scene"},
                       {"retina", int(LabelId::Retina)},
                       {"sclera", int(LabelId::Sclera)},
                       {"iris", int(LabelId::Iris)},
                       {"lens", int(LabelId::Lens)},
                       {"gel_bit", int(LabelId::Gel)},
                       {"gel_opacity_threshold", settings.gelOpacityThreshold}};
    return out;
}

cv::Mat labelMask(const render::PixelLabels& pixels, const LabelSettings& settings) {
    cv::Mat mask = pixels.id.clone();
    for (int y = 0; y < mask.rows; ++y) {
        auto* m = mask.ptr<std::uint16_t>(y);
        const float* gel = pixels.gelOpacity.ptr<float>(y);
        for (int x = 0; x < mask.cols; ++x)
            if (double(gel[x]) > settings.gelOpacityThreshold)
                m[x] = std::uint16_t(m[x] | std::uint16_t(LabelId::Gel));
    }
    return mask;
}

cv::Mat shadowImage(const render::PixelLabels& pixels) {
    cv::Mat out;
    pixels.visibility.convertTo(out, CV_16UC1, 65535.0);  // rounds and saturates
    return out;
}

void writeLabelImages(const std::filesystem::path& dir, const std::string& stem,
                      const render::PixelLabels& pixels, const LabelSettings& settings) {
    writeBytesAtomically(dir / (stem + "_mask.png"), encodePngBytes(labelMask(pixels, settings)));
    writeBytesAtomically(dir / (stem + "_shadow.png"), encodePngBytes(shadowImage(pixels)));
    writeBytesAtomically(dir / (stem + "_depth.exr"), codecs::encodeExr(pixels.depthMm, {"Z"}));
}

}  // namespace vitreo
