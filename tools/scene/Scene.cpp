#include "tools/scene/Scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/Error.h"
#include "render/Light.h"
#include "tools/imaging/ImageProbe.h"
#include "tools/scene/MeshProbe.h"
#include "tools/scene/OutputPattern.h"
#include "tools/scene/SceneJson.h"

#ifndef VITREO_SCENES_DIR
#error "VITREO_SCENES_DIR must point at the scenes/ folder"
#endif

namespace vitreo {

namespace {

constexpr int kFormatVersion = 1;

std::filesystem::path resolveFile(JsonObject& o, const std::string& key,
                                  const std::filesystem::path& sceneDir) {
    const std::string name = o.string(key, std::nullopt);
    if (name.empty()) o.fail(key, "a file name");
    std::filesystem::path p(name);
    if (p.is_relative()) p = sceneDir / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
        throw InputError(o.where(key) + ": file not found: " + p.string());
    return p;
}

MaterialSpec readMaterial(JsonObject o, MaterialSpec m) {
    m.name = o.string("name", m.name);
    m.minDist = o.number("min", m.minDist, 0, 10);
    m.maxDist = o.number("max", m.maxDist, 0, 10);
    m.maxShear = o.number("shear", m.maxShear, 0, 10);
    m.eqMinDist = o.number("eq_min", m.eqMinDist, 0, 10);
    m.eqMaxDist = o.number("eq_max", m.eqMaxDist, 0, 10);
    m.eqMaxShear = o.number("eq_shear", m.eqMaxShear, 0, 10);
    if (m.minDist > 1 || m.maxDist < 1) o.fail("min", "min <= 1 <= max (the rest spacing)");
    if (m.eqMinDist < m.minDist || m.eqMaxDist > m.maxDist || m.eqMaxShear > m.maxShear)
        o.fail("eq_min", "equilibrium limits inside [min, max] and shear");
    if (m.eqMinDist > 1 || m.eqMaxDist < 1) o.fail("eq_min", "eq_min <= 1 <= eq_max");
    if (o.has("tear_min")) m.tearMin = o.number("tear_min", m.minDist, 0, m.minDist);
    if (o.has("tear_max")) m.tearMax = o.number("tear_max", m.maxDist, m.maxDist, 20);
    if (o.has("tear_shear")) m.tearShear = o.number("tear_shear", m.maxShear, m.maxShear, 20);
    o.finish();
    return m;
}

std::vector<PoseKey> readPoseKeys(JsonObject& parent, const std::string& key,
                                  const std::optional<Eigen::Vector3d>& port) {
    std::vector<PoseKey> keys;
    for (JsonObject k : parent.objects(key, true, 1, kMaxKeyframes)) {
        PoseKey p;
        p.timeS = k.number("time", 0.0, 0, 1e6);
        p.tipMm = k.vec3("tip_mm", std::nullopt, -100, 100);
        // An instrument pivots in its trocar: without an explicit direction it points from
        // the port to the tip.
        if (port && !k.has("direction")) {
            if ((p.tipMm - *port).norm() < 1e-6) k.fail("tip_mm", "a tip away from the port");
            p.direction = (p.tipMm - *port).normalized();
        } else {
            p.direction = k.direction("direction", std::nullopt);
        }
        if (!keys.empty() && p.timeS <= keys.back().timeS)
            k.fail("time", "times increasing from key to key");
        k.finish();
        keys.push_back(p);
    }
    return keys;
}

EyeSpec readEye(JsonObject eye, const std::filesystem::path& dir) {
    EyeSpec e;
    e.globeDiameterMm = eye.number("globe_diameter_mm", e.globeDiameterMm, 8, 40);
    e.scleraThicknessMm = eye.number("sclera_thickness_mm", e.scleraThicknessMm, 0.05, 3);
    e.pupilDiameterMm = eye.number("pupil_diameter_mm", e.pupilDiameterMm, 1, 10);
    if (eye.has("fundus_image")) {
        e.fundus = resolveFile(eye, "fundus_image", dir).string();
        checkImageFile(e.fundus, eye.where("fundus_image") + " (" + e.fundus + ")");
        e.fundusImageFieldDeg =
            eye.number("fundus_image_field_deg", e.fundusImageFieldDeg, 10, 286);
    } else if (eye.has("fundus_image_field_deg")) {
        eye.fail("fundus_image_field_deg", "a fundus_image for it to describe");
    }
    e.fundusSeed = std::uint32_t(eye.integer("fundus_seed", 1, 0, 2147483647));
    e.pigmentation = eye.number("pigmentation", e.pigmentation, 0, 1);
    e.choroidTexture = eye.number("choroid_texture", e.choroidTexture, 0, 1);
    e.retinaSpecular = eye.number("retina_specular", e.retinaSpecular, 0, 1);
    e.retinaShininess = eye.number("retina_shininess", e.retinaShininess, 1, 10000);
    e.lens = eye.boolean("lens", e.lens);
    e.iris = eye.boolean("iris", e.iris);
    if (auto cut = eye.optionalObject("cutaway")) {
        const Eigen::Vector3d n = cut->direction("normal", Eigen::Vector3d::UnitX());
        const double offset = cut->number("offset_mm", 0.0, -20, 20);
        cut->finish();
        e.cutaway = Eigen::Vector4d(n.x(), n.y(), n.z(), offset);
    }
    eye.finish();
    return e;
}

GelRegion readRegion(JsonObject& r, const VitreousSpec& v) {
    GelRegion g;
    const std::string shape = r.string("shape", std::nullopt, {"sphere", "disc"});
    g.shape = shape == "disc" ? GelRegion::Shape::Disc : GelRegion::Shape::Sphere;
    g.centerMm = r.vec3("center_mm", std::nullopt, -20, 20);
    g.radiusMm = r.number("radius_mm", std::nullopt, 0.01, 20);
    if (g.shape == GelRegion::Shape::Disc) {
        g.normal = r.direction("normal", Eigen::Vector3d::UnitZ());
        g.thicknessMm = r.number("thickness_mm", g.thicknessMm, 0.01, 10);
    }
    g.density = r.number("density", g.density, 0, 1);
    g.material = r.string("material", "");
    if (!g.material.empty() &&
        std::none_of(v.materials.begin(), v.materials.end(),
                     [&](const MaterialSpec& m) { return m.name == g.material; }))
        r.fail("material", "the name of a material in /vitreous/materials");
    r.finish();
    return g;
}

VitreousSpec readVitreous(JsonObject gel, const std::filesystem::path& dir) {
    VitreousSpec v;
    v.spacingMm = gel.number("spacing_mm", v.spacingMm, 0.02, 5);
    const std::string source = gel.string("source", "procedural", {"procedural", "vdb", "image"});
    if (source == "vdb") {
        v.source = VitreousSpec::Source::Vdb;
        v.file = resolveFile(gel, "file", dir);
        v.gridName = gel.string("grid", v.gridName);
    } else if (source == "image") {
        v.source = VitreousSpec::Source::Image;
        v.file = resolveFile(gel, "file", dir);
        checkImageFile(v.file, gel.where("file") + " (" + v.file.string() + ")");
    }
    v.coreDensity = gel.number("core_density", v.coreDensity, 0, 1);
    v.cortexDensity = gel.number("cortex_density", v.cortexDensity, 0, 1);
    v.cortexThicknessMm = gel.number("cortex_thickness_mm", v.cortexThicknessMm, 0, 10);
    v.hyaloidDensity = gel.number("hyaloid_density", v.hyaloidDensity, 0, 1);
    v.hyaloidThicknessMm = gel.number("hyaloid_thickness_mm", v.hyaloidThicknessMm, 0, 5);
    for (JsonObject m : gel.objects("materials", false, 0, kMaxMaterials)) {
        MaterialSpec spec = readMaterial(m, MaterialSpec{});
        if (spec.name.empty()) m.fail("name", "a material name");
        v.materials.push_back(spec);
    }
    if (auto lut = gel.optionalObject("density_to_material")) {
        v.rigid = readMaterial(lut->object("rigid"), v.rigid);
        v.soft = readMaterial(lut->object("soft"), v.soft);
        lut->finish();
    }
    for (JsonObject r : gel.objects("regions", false, 0, kMaxRegions))
        v.regions.push_back(readRegion(r, v));
    if (auto anchors = gel.optionalObject("anchors")) {
        v.anchorBaseWidthMm = anchors->number("vitreous_base_width_mm", v.anchorBaseWidthMm, 0, 10);
        v.anchorDiscRadiusMm = anchors->number("optic_disc_radius_mm", v.anchorDiscRadiusMm, 0, 5);
        anchors->finish();
    }
    v.relaxIterations = gel.integer("relax_iterations", v.relaxIterations, 0, 100);
    if (auto tf = gel.optionalObject("optics")) {
        v.extinctionPerMm = tf->number("extinction_per_mm", v.extinctionPerMm, 0, 100);
        v.albedo = tf->number("albedo", v.albedo, 0, 1);
        v.color = tf->vec3("color", v.color, 0, 1);
        v.specular = tf->number("specular", v.specular, 0, 10);
        v.anisotropy = tf->number("g", v.anisotropy, -0.95, 0.95);
        tf->finish();
    }
    gel.finish();
    return v;
}

InstrumentSpec readInstrument(JsonObject& in, const EyeSpec& eye,
                              const std::filesystem::path& dir) {
    InstrumentSpec t;
    const std::string kind = in.string("type", std::nullopt, {"vitrector", "light_pipe", "other"});
    t.kind = kind == "vitrector"    ? InstrumentKind::Vitrector
             : kind == "light_pipe" ? InstrumentKind::LightPipe
                                    : InstrumentKind::Other;
    t.name = in.string("name", kind);
    t.gaugeMm = in.number("diameter_mm", t.gaugeMm, 0.1, 3);
    t.lengthMm = in.number("length_mm", t.lengthMm, 1, 100);
    if (in.has("mesh")) {
        t.mesh = resolveFile(in, "mesh", dir);
        checkMeshFile(t.mesh, in.where("mesh"));
    }
    t.color = in.vec3("color", t.color, 0, 1);
    t.castsShadow = in.boolean("casts_shadow", true);
    if (t.kind == InstrumentKind::Vitrector) {
        t.portOffsetMm = in.number("port_offset_mm", t.portOffsetMm, 0, 5);
        t.portSizeMm = in.number("port_size_mm", t.portSizeMm, 0.05, 2);
        t.cutRateCpm = in.number("cut_rate_cpm", t.cutRateCpm, 0, 20000);
        for (const char* old : {"suction_strength", "suction_radius_mm"})
            if (in.has(old))
                in.fail(old, "vacuum_mmhg (the aspiration vacuum, 0 to 650 mmHg) in its place");
        t.vacuumMmHg = in.number("vacuum_mmhg", t.vacuumMmHg, 0, 650);
    }
    if (t.kind == InstrumentKind::LightPipe) {
        LampSpec lamp;
        if (auto l = in.optionalObject("lamp")) {
            lamp.cone = l->string("profile", "lobe", {"lobe", "cone"}) == "cone";
            lamp.coneAngleDeg = l->number("cone_angle_deg", lamp.coneAngleDeg, 1, 170);
            if (l->has("exponent")) {
                if (lamp.cone) l->fail("exponent", "no exponent with the cone profile");
                lamp.exponent = l->number("exponent", std::nullopt, 0, 10000);
            }
            if (l->has("falloff") && !lamp.cone)
                l->fail("falloff", "no falloff with the lobe profile (it is smooth)");
            lamp.falloff = l->number("falloff", lamp.falloff, 0, 1);
            if (l->has("flux_lm") && l->has("intensity"))
                l->fail("intensity", "either flux_lm or intensity, not both");
            lamp.fluxLm = l->number("flux_lm", lamp.fluxLm, 0, 1e4);
            if (l->has("intensity"))
                lamp.intensityCd = l->number("intensity", std::nullopt, 0, 1e6);
            lamp.color = l->vec3("color", lamp.color, 0, 10);
            lamp.sourceSizeMm = l->number("source_size_mm", lamp.sourceSizeMm, 0, 5);
            l->finish();
        }
        t.lamp = lamp;
    }
    if (in.has("port_mm")) t.portMm = in.vec3("port_mm", std::nullopt, -30, 30);
    t.keys = readPoseKeys(in, "keyframes", t.portMm);
    const double limit = eye.globeDiameterMm / 2;
    for (std::size_t i = 0; i < t.keys.size(); ++i)
        if (t.keys[i].tipMm.norm() > limit)
            throw InputError(in.where("keyframes/" + std::to_string(i) + "/tip_mm") +
                             ": expected a tip inside the globe (|tip| < " + std::to_string(limit) +
                             " mm)");
    in.finish();
    return t;
}

std::vector<CameraKey> readCamera(JsonObject cam, StereoSpec& stereo,
                                  CameraProjection& projection) {
    projection =
        cam.string("projection", "perspective", {"perspective", "wide_angle"}) == "wide_angle"
            ? CameraProjection::WideAngle
            : CameraProjection::Perspective;
    stereo.baseMm = cam.number("stereo_base_mm", stereo.baseMm, 0.1, 200);
    stereo.workingDistanceMm =
        cam.number("working_distance_mm", stereo.workingDistanceMm, 10, 2000);
    std::vector<CameraKey> keys;
    for (JsonObject k : cam.objects("keyframes", true, 1, kMaxKeyframes)) {
        CameraKey c;
        c.timeS = k.number("time", 0.0, 0, 1e6);
        c.positionMm = k.vec3("position_mm", std::nullopt, -1000, 1000);
        c.targetMm = k.vec3("target_mm", std::nullopt, -1000, 1000);
        c.up = k.direction("up", Eigen::Vector3d::UnitY());
        c.fovDeg = projection == CameraProjection::WideAngle
                       ? k.number("fov_deg", 120.0, 60, 150)
                       : k.number("fov_deg", c.fovDeg, 1, 150);
        if ((c.targetMm - c.positionMm).norm() < 1e-6)
            k.fail("target_mm", "a target away from the position");
        // The camera's frame is built from the view direction and `up`: parallel ones leave
        // it undefined.
        if (c.up.cross((c.targetMm - c.positionMm).normalized()).norm() < 1e-6)
            k.fail("up", "an up vector not parallel to the view direction");
        if (!keys.empty() && c.timeS <= keys.back().timeS)
            k.fail("time", "times increasing from key to key");
        k.finish();
        keys.push_back(c);
    }
    cam.finish();
    return keys;
}

RenderSpec readRender(JsonObject r) {
    RenderSpec rs;
    rs.width = r.integer("width", rs.width, 1, 8192);
    rs.height = r.integer("height", rs.height, 1, 8192);
    rs.stepVoxels = r.number("step_voxels", rs.stepVoxels, 0.05, 8);
    rs.gl = r.string("gl", rs.gl, {"osmesa", "egl"});
    if (r.has("microscope_light"))
        r.fail("microscope_light",
               "microscope_lux (the microscope's illuminance, lux) in its place");
    rs.microscopeLux = r.number("microscope_lux", rs.microscopeLux, 0, 1e6);
    rs.whiteLuminance = r.number("white_luminance", rs.whiteLuminance, 1e-3, 1e9);
    rs.shadowMapSize = r.integer("shadow_map_size", rs.shadowMapSize, 64, 8192);
    rs.interreflection = r.boolean("interreflection", rs.interreflection);
    r.finish();
    return rs;
}

Scene readScene(const nlohmann::json& doc, const std::filesystem::path& path) {
    const std::string file = path.string();
    const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
    JsonObject root(doc, file, "");
    Scene s;
    s.file = path;

    if (root.string("format", std::nullopt, {"vitreo-scene"}).empty()) root.fail("format", "");
    const int version = root.integer("version", std::nullopt, 1, 1000);
    if (version != kFormatVersion)
        root.fail("version", "version " + std::to_string(kFormatVersion) +
                                 " (this vitreo reads format version 1)");
    s.title = root.string("title", "");
    root.string("$schema", "");  // editors' hint (scenes/scene.schema.json); not required

    if (auto eye = root.optionalObject("eye")) s.eye = readEye(*eye, dir);

    if (auto gel = root.optionalObject("vitreous")) s.vitreous = readVitreous(*gel, dir);

    int lamps = 0;
    for (JsonObject in : root.objects("instruments", false, 0, kMaxInstruments)) {
        s.instruments.push_back(readInstrument(in, s.eye, dir));
        // The renderer casts shadows from a fixed number of spot lights.
        if (s.instruments.back().lamp && ++lamps > render::Lights::kMaxSpotLights)
            throw InputError(in.where("type") + ": a light pipe beyond the " +
                             std::to_string(render::Lights::kMaxSpotLights) +
                             " lamps the renderer shades (expected at most " +
                             std::to_string(render::Lights::kMaxSpotLights) + " light pipes)");
    }

    if (auto cam = root.optionalObject("camera"))
        s.camera = readCamera(*cam, s.stereo, s.projection);
    if (s.camera.empty()) s.camera.push_back(CameraKey{});

    if (auto r = root.optionalObject("render")) s.render = readRender(*r);
    if (auto t = root.optionalObject("timeline")) {
        s.frames = t->integer("frames", s.frames, 1, 100000);
        s.fps = t->number("fps", s.fps, 0.1, 1000);
        t->finish();
    }
    if (auto o = root.optionalObject("output")) {
        const std::string pattern = o->string("pattern", s.outputPattern.text());
        try {
            s.outputPattern = OutputPattern(pattern);
        } catch (const ValueError& e) {
            throw InputError(o->where("pattern") + ": " + e.what());
        }
        o->finish();
    }
    root.finish();
    return s;
}

}  // namespace

std::filesystem::path defaultScenePath() {
    return std::filesystem::path(VITREO_SCENES_DIR) / "default.json";
}

Scene loadScene(const std::filesystem::path& path) {
    return readScene(parseJsonFile(path), path);
}

Scene loadSceneText(const std::string& text, const std::filesystem::path& path) {
    return readScene(parseJsonText(text, path.string()), path);
}

namespace {

// Uniform Catmull-Rom between keys: C1-smooth and passing through every key (the end
// tangents mirror the neighbouring segment).
Eigen::Vector3d spline(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& p2, const Eigen::Vector3d& p3, double t) {
    const double t2 = t * t, t3 = t2 * t;
    return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 +
                  (-p0 + 3 * p1 - 3 * p2 + p3) * t3);
}

// Finds the segment [i, i+1] holding `time` and the local parameter in [0, 1].
template <typename K>
std::pair<std::size_t, double> segment(const std::vector<K>& keys, double time) {
    if (keys.size() < 2 || time <= keys.front().timeS) return {0, 0.0};
    if (time >= keys.back().timeS) return {keys.size() - 2, 1.0};
    std::size_t i = 0;
    while (keys[i + 1].timeS < time) ++i;
    return {i, (time - keys[i].timeS) / (keys[i + 1].timeS - keys[i].timeS)};
}

template <typename K, typename F>
Eigen::Vector3d interpolate(const std::vector<K>& keys, std::size_t i, double t, F field) {
    const std::size_t n = keys.size();
    const Eigen::Vector3d p1 = field(keys[i]), p2 = field(keys[std::min(i + 1, n - 1)]);
    const Eigen::Vector3d p0 = i > 0 ? field(keys[i - 1]) : 2 * p1 - p2;
    const Eigen::Vector3d p3 = i + 2 < n ? field(keys[i + 2]) : 2 * p2 - p1;
    return spline(p0, p1, p2, p3, t);
}

}  // namespace

PoseKey poseAt(const std::vector<PoseKey>& keys, double timeS) {
    if (keys.size() == 1) return keys.front();
    auto [i, t] = segment(keys, timeS);
    PoseKey p;
    p.timeS = timeS;
    p.tipMm = interpolate(keys, i, t, [](const PoseKey& k) { return k.tipMm; });
    Eigen::Vector3d d = interpolate(keys, i, t, [](const PoseKey& k) { return k.direction; });
    p.direction = d.norm() > 1e-9 ? d.normalized() : keys[i].direction;
    return p;
}

CameraKey cameraAt(const std::vector<CameraKey>& keys, double timeS) {
    if (keys.size() == 1) return keys.front();
    auto [i, t] = segment(keys, timeS);
    CameraKey c = keys[i];
    c.timeS = timeS;
    c.positionMm = interpolate(keys, i, t, [](const CameraKey& k) { return k.positionMm; });
    c.targetMm = interpolate(keys, i, t, [](const CameraKey& k) { return k.targetMm; });
    c.up = interpolate(keys, i, t, [](const CameraKey& k) { return k.up; }).normalized();
    c.fovDeg =
        keys[i].fovDeg + t * (keys[std::min(i + 1, keys.size() - 1)].fovDeg - keys[i].fovDeg);
    return c;
}

CameraKey stereoViewOf(const CameraKey& c, const StereoSpec& stereo, StereoView view) {
    if (view == StereoView::Centre) return c;
    const Eigen::Vector3d offset = c.positionMm - c.targetMm;
    const Eigen::Vector3d back = offset.normalized();
    const Eigen::Vector3d right = (-back).cross(c.up).normalized();
    const double half = std::atan(stereo.baseMm / (2.0 * stereo.workingDistanceMm));
    const double side = view == StereoView::Left ? -1.0 : 1.0;
    CameraKey out = c;
    out.positionMm =
        c.targetMm + offset.norm() * (std::cos(half) * back + side * std::sin(half) * right);
    return out;
}

}  // namespace vitreo
