#include "tools/studies/StudySetup.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/Error.h"
#include "render/Camera.h"
#include "tools/scene/EyeModel.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/scene/VitreousField.h"
#include "tools/studies/NeedleGauge.h"
#include "tools/studies/PixelProjector.h"
#include "tools/studies/impl/Numbers.h"

namespace vitreo {

using shadow_impl::formatG;
using shadow_impl::kDeg;
using shadow_impl::tidy;

namespace {

// "configuration 3 (tip_height=1, source_size=0.8)": the values that differ from the scene's,
// and always the tip's height, so that a message names the configuration a user asked for.
std::string describe(const StudyConfig& c, const StudySetup& s) {
    std::string out = "configuration " + std::to_string(c.index) + " (";
    bool first = true;
    for (const StudyParamInfo& p : studyParams()) {
        const double v = at(c.values, p.param), d = at(s.defaults, p.param);
        if (std::abs(v - d) < 1e-12 && p.param != StudyParam::TipHeight) continue;
        out += (first ? "" : ", ") + std::string(p.name) + "=" + formatG(v);
        first = false;
    }
    return out + ")";
}

// The parameters' values as the scene has them.
StudyValues sceneDefaults(const StudySetup& s, const Scene& scene, const PoseKey& tip,
                          const Eigen::Vector3d& offset, const Eigen::Vector3d& aimNormal) {
    StudyValues v{};
    const LampSpec& l = *scene.instruments[s.lightPipe].lamp;
    at(v, StudyParam::TipHeight) = tidy((tip.tipMm - s.pole).dot(s.normal));
    at(v, StudyParam::LampDistance) = tidy(offset.norm());
    at(v, StudyParam::LampAngle) =
        tidy(std::acos(std::clamp(offset.normalized().dot(aimNormal), -1.0, 1.0)) / kDeg);
    at(v, StudyParam::ConeAngle) = l.coneAngleDeg;
    at(v, StudyParam::SourceSize) = l.sourceSizeMm;
    at(v, StudyParam::Gauge) = gaugeForDiameter(scene.instruments[s.vitrector].gaugeMm);
    at(v, StudyParam::Density) = 1.0;
    return v;
}

[[noreturn]] void refuse(const StudySetup& setup, const StudyConfig& config, StudyParam p,
                         const std::string& why) {
    throw UsageError(describe(config, setup) + ": " + studyParamInfo(p).name + " " +
                     formatG(at(config.values, p)) + " " + why);
}

// The ranges of the values, each on its own.
void validateRanges(const StudySetup& setup, const StudyConfig& config) {
    const StudyValues& v = config.values;
    const double R = setup.retinaRadiusMm;
    auto fail = [&](StudyParam p, const std::string& why) { refuse(setup, config, p, why); };
    const double h = at(v, StudyParam::TipHeight);
    if (h < 0) fail(StudyParam::TipHeight, "puts the tip into the retina (needs >= 0 mm)");
    if (h >= 2 * R)
        fail(StudyParam::TipHeight,
             "puts the tip outside the eye (needs < " + formatG(2 * R) + " mm)");
    const double angle = at(v, StudyParam::LampAngle);
    if (angle < 0 || angle >= 90) fail(StudyParam::LampAngle, "must be in [0, 90) degrees");
    if (at(v, StudyParam::LampDistance) <= 0) fail(StudyParam::LampDistance, "must be > 0 mm");
    const double cone = at(v, StudyParam::ConeAngle);
    if (cone < 1 || cone > 170) fail(StudyParam::ConeAngle, "must be in [1, 170] degrees");
    const double source = at(v, StudyParam::SourceSize);
    if (source < 0 || source > 5) fail(StudyParam::SourceSize, "must be in [0, 5] mm");
    if (!gaugeDiameterMm(at(v, StudyParam::Gauge)))
        fail(StudyParam::Gauge, "is not a needle gauge of the table (18-30)");
    if (at(v, StudyParam::Density) < 0) fail(StudyParam::Density, "must be >= 0");
}

}  // namespace

StudySetup makeStudySetup(Scene scene) {
    StudySetup s;
    const std::string where = scene.file.string();
    bool haveVitrector = false, haveLamp = false;
    for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
        const InstrumentSpec& t = scene.instruments[i];
        if (!haveVitrector && t.kind == InstrumentKind::Vitrector)
            s.vitrector = i, haveVitrector = true;
        if (!haveLamp && t.lamp) s.lightPipe = i, haveLamp = true;
    }
    if (!haveVitrector)
        throw InputError(where +
                         ": /instruments: shadow-study needs a vitrector (type \"vitrector\")");
    if (!haveLamp)
        throw InputError(where + ": /instruments: shadow-study needs a light pipe with a lamp");
    s.retinaRadiusMm = retinaRadiusMm(scene.eye);
    s.pole = Eigen::Vector3d(0, 0, -s.retinaRadiusMm);
    s.normal = Eigen::Vector3d::UnitZ();
    const std::vector<PoseKey> poses = posesAt(scene, 0.0);
    const PoseKey& tip = poses[s.vitrector];
    const PoseKey& lamp = poses[s.lightPipe];
    const auto aim = rayExitSphere(lamp.tipMm, lamp.tipMm + lamp.direction, s.retinaRadiusMm);
    if (!aim)
        throw InputError(where + ": /instruments/" + std::to_string(s.lightPipe) +
                         ": the lamp must be inside the globe");
    s.lampAim = *aim;
    const Eigen::Vector3d aimNormal = -s.lampAim.normalized();
    const Eigen::Vector3d offset = lamp.tipMm - s.lampAim;
    Eigen::Vector3d side = offset - offset.dot(aimNormal) * aimNormal;
    if (side.norm() < 1e-9) side = -Eigen::Vector3d::UnitX() + aimNormal.x() * aimNormal;
    s.lampSide = side.normalized();
    s.extinctionPerMm = scene.vitreous.extinctionPerMm;
    s.defaults = sceneDefaults(s, scene, tip, offset, aimNormal);
    s.scene = std::move(scene);
    return s;
}

void applyConfig(const StudySetup& setup, const StudyConfig& config, Scene& scene) {
    scene = setup.scene;
    const StudyValues& v = config.values;
    InstrumentSpec& vit = scene.instruments[setup.vitrector];
    const std::vector<PoseKey> poses = posesAt(setup.scene, 0.0);
    PoseKey tip;
    tip.tipMm = setup.pole + at(v, StudyParam::TipHeight) * setup.normal;
    tip.direction = vit.portMm ? Eigen::Vector3d((tip.tipMm - *vit.portMm).normalized())
                               : poses[setup.vitrector].direction;
    vit.keys = {tip};
    if (const auto mm = gaugeDiameterMm(at(v, StudyParam::Gauge))) vit.gaugeMm = *mm;

    InstrumentSpec& pipe = scene.instruments[setup.lightPipe];
    const Eigen::Vector3d aimNormal = -setup.lampAim.normalized();
    const double angle = at(v, StudyParam::LampAngle) * kDeg;
    PoseKey lamp;
    lamp.tipMm =
        setup.lampAim + at(v, StudyParam::LampDistance) *
                            (std::cos(angle) * aimNormal + std::sin(angle) * setup.lampSide);
    lamp.direction = (setup.lampAim - lamp.tipMm).normalized();
    pipe.keys = {lamp};
    pipe.lamp->coneAngleDeg = at(v, StudyParam::ConeAngle);
    pipe.lamp->sourceSizeMm = at(v, StudyParam::SourceSize);
    scene.vitreous.extinctionPerMm = setup.extinctionPerMm * at(v, StudyParam::Density);
}

void validateConfig(const StudySetup& setup, const StudyConfig& config, int width, int height) {
    validateRanges(setup, config);
    const StudyValues& v = config.values;
    const double R = setup.retinaRadiusMm;
    auto fail = [&](StudyParam p, const std::string& why) { refuse(setup, config, p, why); };
    const double angle = at(v, StudyParam::LampAngle);
    const double cone = at(v, StudyParam::ConeAngle);

    // Then where the configured scene puts the lamp, the tip and its shadow.
    Scene scene;
    applyConfig(setup, config, scene);
    const PoseKey lamp = scene.instruments[setup.lightPipe].keys.front();
    if (lamp.tipMm.norm() >= R)
        fail(StudyParam::LampDistance,
             "with lamp_angle " + formatG(angle) + " puts the lamp outside the globe (" +
                 formatG(lamp.tipMm.norm()) + " mm from the centre, the retina is at " +
                 formatG(R) + " mm)");
    const Eigen::Vector3d apex = scene.instruments[setup.vitrector].keys.front().tipMm;
    if ((apex - lamp.tipMm).norm() < 0.5) fail(StudyParam::TipHeight, "puts the tip into the lamp");
    const auto shadow = rayExitSphere(lamp.tipMm, apex, R);
    const CameraKey cam = cameraAt(scene.camera, 0.0);
    const PixelProjector projector(
        render::Camera::lookAt(cam.positionMm.cast<float>(), cam.targetMm.cast<float>(),
                               cam.up.cast<float>(), float(cam.fovDeg)),
        width, height,
        scene.projection == CameraProjection::WideAngle
            ? std::optional<WideAngleLens>(WideAngleLens{cam.fovDeg, width, height})
            : std::nullopt);
    auto inView = [&](const Eigen::Vector3d& p) {
        const auto px = projector.project(p);
        return px && px->x() >= 0.05 * width && px->x() <= 0.95 * width &&
               px->y() >= 0.05 * height && px->y() <= 0.95 * height;
    };
    if (!inView(apex)) fail(StudyParam::TipHeight, "puts the tip out of the camera's view");
    if (!shadow || !inView(*shadow) || (*shadow - apex).dot(apex - lamp.tipMm) < -1e-9)
        fail(StudyParam::TipHeight, "puts the tip's shadow out of the camera's view");
    // In the image's frame is not enough: the camera looks in through the globe's opening.
    if (eyeWallHides(scene.eye, cam.positionMm, apex))
        fail(StudyParam::TipHeight, "puts the tip behind the eye's wall, out of the camera's view");
    if (eyeWallHides(scene.eye, cam.positionMm, *shadow))
        fail(StudyParam::TipHeight,
             "puts the tip's shadow behind the eye's wall, out of the camera's view");
    auto inCone = [&](const Eigen::Vector3d& p) {
        const double offAxis =
            std::acos(std::clamp((p - lamp.tipMm).normalized().dot(lamp.direction), -1.0, 1.0));
        return offAxis <= 0.5 * cone * kDeg * 0.9;
    };
    if (!inCone(*shadow))
        fail(StudyParam::ConeAngle, "leaves the tip's shadow outside the lamp's cone");
    // The cue is read along the shadow's first millimetre and a half (its tip, and the
    // penumbra's section 1 mm behind it): where the view cuts the shaft's shadow off just past the
    // apex's, the piece left is the tip's own shadow with no end to tell from the cut.
    const Eigen::Vector3d up = -posesAt(scene, 0.0)[setup.vitrector].direction.normalized();
    for (const double back : {0.5, 1.0, 1.5}) {
        const auto s = rayExitSphere(lamp.tipMm, apex + back * up, R);
        if (!s || !inView(*s) || eyeWallHides(scene.eye, cam.positionMm, *s) || !inCone(*s))
            fail(StudyParam::TipHeight,
                 "leaves the shadow of the shaft's first 1.5 mm behind the eye's wall, out of the "
                 "camera's view or outside the lamp's cone");
    }
}

}  // namespace vitreo
