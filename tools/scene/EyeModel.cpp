#include "tools/scene/EyeModel.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <opencv2/imgproc.hpp>

#include "core/Error.h"
#include "tools/common/ReadFile.h"
#include "tools/common/StderrCapture.h"
#include "tools/imaging/ImageFile.h"
#include "tools/imaging/Srgb.h"
#include "tools/scene/Fundus.h"
#include "tools/scene/Iris.h"
#include "tools/scene/VitreousField.h"

namespace vitreo {

namespace {

constexpr float kPi = 3.14159265358979f;
// Anterior opening of the globe's shell (cornea and anterior chamber are not drawn): the shell
// covers z < kShellFront * radius, which leaves a view through the pupil.
constexpr float kShellFront = 0.8f;
constexpr float kMeshLengthMm = 30.0f;  // length of the instrument mesh files
// The procedural fundus texture's side: 27 um a texel at the default eye, a quarter of the
// main vessels' calibre.
constexpr int kFundusTexels = 2048;
// Patches of the globe's wall for its interreflection (render/Interreflection.h): 0.45 mm
// apart at the default eye, each the mean of the fundus texels around it.
constexpr int kWallPatches = 2048;
constexpr int kPatchTexelRadius = 4;

// A sphere of `radius` around the origin from the polar angle acos(frontCos) (1: the whole
// sphere) to its back, normals inward or outward, without the triangles whose centroid `keep`
// rejects. The first ring lies exactly on the front edge, so that the mesh's opening is the one
// eyeWallHides tests against (a centroid test alone would leave half a ring beyond it).
render::Mesh sphereShell(float radius, bool inward,
                         const std::function<bool(Eigen::Vector3f)>& keep, float frontCos = 1.0f,
                         int segments = 96, int rings = 64) {
    render::Mesh m;
    const float front = std::acos(frontCos);
    for (int r = 0; r <= rings; ++r) {
        const float theta = front + (kPi - front) * float(r) / float(rings);  // from +z
        for (int s = 0; s <= segments; ++s) {
            const float phi = 2 * kPi * float(s) / float(segments);
            const Eigen::Vector3f n(std::sin(theta) * std::cos(phi),
                                    std::sin(theta) * std::sin(phi), std::cos(theta));
            m.positions.push_back(radius * n);
            m.normals.push_back(inward ? -n : n);
            m.uvs.emplace_back(float(s) / float(segments), float(r) / float(rings));
        }
    }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const uint32_t a = uint32_t(r * (segments + 1) + s), b = a + 1;
            const uint32_t c = a + uint32_t(segments + 1), d = c + 1;
            const Eigen::Vector3f centroid =
                (m.positions[a] + m.positions[b] + m.positions[c] + m.positions[d]) / 4;
            if (!keep(centroid)) continue;
            // Counter-clockwise seen from the side the normal points to.
            if (inward)
                m.indices.insert(m.indices.end(), {a, b, c, b, d, c});
            else
                m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
        }
    return m;
}

// A flat ring in the plane z = zMm facing +z (the iris, seen through the cornea).
render::Mesh annulus(float inner, float outer, float zMm, int segments = 96) {
    render::Mesh m;
    for (int s = 0; s <= segments; ++s) {
        const float phi = 2 * kPi * float(s) / float(segments);
        const Eigen::Vector3f d(std::cos(phi), std::sin(phi), 0);
        m.positions.push_back(inner * d + Eigen::Vector3f(0, 0, zMm));
        m.positions.push_back(outer * d + Eigen::Vector3f(0, 0, zMm));
        m.normals.insert(m.normals.end(), 2, Eigen::Vector3f::UnitZ());
        // u around the ring, v from the pupil's edge (0) outwards (1).
        m.uvs.emplace_back(float(s) / float(segments), 0.0f);
        m.uvs.emplace_back(float(s) / float(segments), 1.0f);
    }
    for (int s = 0; s < segments; ++s) {
        const uint32_t a = uint32_t(2 * s), b = a + 1, c = a + 2, d = a + 3;
        m.indices.insert(m.indices.end(), {a, b, c, b, d, c});
    }
    return m;
}

// The retina's linear albedo towards `direction` (from the globe's centre): its texture, read
// as the shader reads it (TextureMapping::AboutPole), averaged over the texels about that point.
struct RetinaAlbedo {
    const render::SurfaceMaterial& material;
    cv::Mat rgb;  // 8-bit sRGB, rows from the top; empty: baseColor

    Eigen::Vector3f operator()(const Eigen::Vector3f& direction) const {
        if (rgb.empty()) return material.baseColor;
        const Eigen::Vector2f uv = render::aboutPoleUv(material, direction);
        if (uv.x() < 0 || uv.x() > 1 || uv.y() < 0 || uv.y() > 1) return Eigen::Vector3f::Zero();
        const int cx = int(uv.x() * float(rgb.cols)), cy = int((1.0f - uv.y()) * float(rgb.rows));
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int n = 0;
        for (int y = cy - kPatchTexelRadius; y <= cy + kPatchTexelRadius; ++y)
            for (int x = cx - kPatchTexelRadius; x <= cx + kPatchTexelRadius; ++x) {
                const cv::Vec3b& c = rgb.at<cv::Vec3b>(std::clamp(y, 0, rgb.rows - 1),
                                                       std::clamp(x, 0, rgb.cols - 1));
                sum +=
                    Eigen::Vector3f(srgb8ToLinear(c[0]), srgb8ToLinear(c[1]), srgb8ToLinear(c[2]));
                ++n;
            }
        return sum / float(n);
    }
};

// The fundus as 8-bit sRGB RGB rows from the top.
cv::Mat fundusRgb(const render::TextureImage& t) {
    cv::Mat rgb;
    cv::cvtColor(cv::Mat(t.height, t.width, CV_8UC4, const_cast<std::uint8_t*>(t.rgba.data())), rgb,
                 cv::COLOR_RGBA2RGB);
    return rgb;
}

// A fundus photograph, decoded here so that the renderer takes pixels, not files.
std::shared_ptr<render::TextureImage> readFundusPhotograph(const Scene& scene) {
    const std::string& path = scene.eye.fundus;
    cv::Mat rgb;
    try {
        rgb = decodeImage8(readFileBytes(path), path, 3);
    } catch (const Error& e) {
        throw InputError(scene.file.string() + ": /eye/fundus_image: " + e.what());
    }
    auto image = std::make_shared<render::TextureImage>();
    image->width = rgb.cols;
    image->height = rgb.rows;
    image->rgba.resize(std::size_t(rgb.cols) * std::size_t(rgb.rows) * 4);
    cv::Mat rgba(rgb.rows, rgb.cols, CV_8UC4, image->rgba.data());
    cv::cvtColor(rgb, rgba, cv::COLOR_RGB2RGBA);
    return image;
}

}  // namespace

bool eyeWallHides(const EyeSpec& eye, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    const Eigen::Vector3d d = to - from;
    const double len2 = d.squaredNorm();
    if (len2 <= 0) return false;
    for (const double r : {eye.globeDiameterMm / 2, retinaRadiusMm(eye)}) {
        // |from + t d| = r: the crossings strictly between the ends.
        const double b = from.dot(d) / len2, c = (from.squaredNorm() - r * r) / len2;
        const double disc = b * b - c;
        if (disc < 0) continue;
        for (const double t : {-b - std::sqrt(disc), -b + std::sqrt(disc)}) {
            if (t <= 1e-6 || t >= 1 - 1e-6) continue;
            const Eigen::Vector3d p = from + t * d;
            const bool open = p.z() > kShellFront * r ||
                              (eye.cutaway && p.dot(eye.cutaway->head<3>()) > (*eye.cutaway)[3]);
            if (!open) return true;
        }
    }
    return false;
}

Eigen::Affine3f instrumentWorldFromObject(const InstrumentSpec& spec, const PoseKey& pose) {
    // Object +z runs from the tip to the handle: world -direction.
    const Eigen::Vector3f zAxis = -pose.direction.cast<float>().normalized();
    Eigen::Vector3f helper =
        std::abs(zAxis.z()) < 0.9f ? Eigen::Vector3f::UnitZ() : Eigen::Vector3f::UnitX();
    const Eigen::Vector3f xAxis = helper.cross(zAxis).normalized();
    const Eigen::Vector3f yAxis = zAxis.cross(xAxis);
    Eigen::Matrix3f rotation;
    rotation << xAxis, yAxis, zAxis;
    Eigen::Affine3f worldFromObject = Eigen::Affine3f::Identity();
    worldFromObject.translate(pose.tipMm.cast<float>());
    worldFromObject.rotate(rotation);
    worldFromObject.scale(Eigen::Vector3f(float(spec.gaugeMm), float(spec.gaugeMm),
                                          float(spec.lengthMm) / kMeshLengthMm));
    return worldFromObject;
}

EyeMeshes buildEyeMeshes(const Scene& scene) {
    EyeMeshes out;
    const EyeSpec& eye = scene.eye;
    const float globeRadius = float(eye.globeDiameterMm / 2);
    const float retinaRadius = float(retinaRadiusMm(eye));
    auto keep = [&](float radius) {
        return [&, radius](Eigen::Vector3f p) {
            if (p.z() > kShellFront * radius) return false;
            if (eye.cutaway) {
                const Eigen::Vector3f n = eye.cutaway->head<3>().cast<float>();
                if (p.dot(n) > float((*eye.cutaway)[3])) return false;
            }
            return true;
        };
    };
    auto add = [&](render::Mesh mesh, render::SurfaceMaterial material, LabelId id) {
        out.meshes.push_back(std::make_unique<render::Mesh>(std::move(mesh)));
        render::MeshInstance instance;
        instance.mesh = out.meshes.back().get();
        instance.material = material;
        instance.labelId = std::uint16_t(id);
        out.eye.push_back(instance);
    };

    render::SurfaceMaterial retina;
    retina.baseColor = {0.62f, 0.22f, 0.12f};
    retina.specular = float(eye.retinaSpecular);
    retina.shininess = float(eye.retinaShininess);
    retina.castsShadow = false;
    // The fundus about the posterior pole (-z), nasal towards +x, superior +y.
    retina.mapping = render::TextureMapping::AboutPole;
    retina.poleAxis = -Eigen::Vector3f::UnitZ();
    retina.poleRight = Eigen::Vector3f::UnitX();
    if (eye.fundus == "procedural") {
        // The texture covers the whole shell: out to the angle of its front edge.
        retina.poleMaxAngleRad = std::acos(-kShellFront);
        const FundusSpec spec{eye.fundusSeed, eye.pigmentation, eye.choroidTexture};
        retina.textureImage = std::make_shared<render::TextureImage>(paintFundus(
            makeFundusAnatomy(spec), spec, retinaRadius, retina.poleMaxAngleRad, kFundusTexels));
    } else {
        retina.textureImage = readFundusPhotograph(scene);
        retina.poleMaxAngleRad = float(eye.fundusImageFieldDeg * M_PI / 360.0);
    }
    add(sphereShell(retinaRadius, true, keep(retinaRadius), kShellFront), retina, LabelId::Retina);
    {
        const RetinaAlbedo albedo{retina, fundusRgb(*retina.textureImage)};
        const auto covered = keep(retinaRadius);
        out.globe = render::makeSphericalEnclosure(
            Eigen::Vector3f::Zero(), retinaRadius, kWallPatches, [&](const Eigen::Vector3f& d) {
                return covered(retinaRadius * d) ? albedo(d) : Eigen::Vector3f::Zero();
            });
    }

    render::SurfaceMaterial sclera;
    sclera.baseColor = {0.85f, 0.83f, 0.78f};
    sclera.specular = 0.1f;
    sclera.castsShadow = false;
    add(sphereShell(globeRadius, false, keep(globeRadius), kShellFront), sclera, LabelId::Sclera);

    const float irisZ = globeRadius - 3.6f;  // lens front, 3.6 mm behind the corneal apex
    if (eye.iris) {
        render::SurfaceMaterial iris;
        iris.baseColor = Eigen::Vector3f::Ones();  // the texture gives the colour
        iris.textureImage =
            std::make_shared<render::TextureImage>(paintIris(eye.fundusSeed, 1024, 128));
        iris.specular = 0.05f;
        iris.castsShadow = false;
        add(annulus(float(eye.pupilDiameterMm / 2), 6.0f, irisZ), iris, LabelId::Iris);
    }
    if (eye.lens) {
        // Schematic lens: 9.5 mm wide, 4 mm thick, between 3.6 and 7.2 mm behind the apex.
        render::Mesh lens = sphereShell(
            1.0f, false, [](Eigen::Vector3f) { return true; }, 1.0f, 48, 24);
        for (Eigen::Vector3f& p : lens.positions)
            p = p.cwiseProduct(Eigen::Vector3f(4.75f, 4.75f, 1.8f));
        for (Eigen::Vector3f& n : lens.normals)
            n = n.cwiseQuotient(Eigen::Vector3f(4.75f, 4.75f, 1.8f)).normalized();
        for (Eigen::Vector3f& p : lens.positions) p.z() += globeRadius - 5.4f;
        render::SurfaceMaterial m;
        m.baseColor = {0.8f, 0.75f, 0.55f};
        m.specular = 0.6f;
        m.shininess = 64;
        m.castsShadow = false;
        add(std::move(lens), m, LabelId::Lens);
    }

    for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
        const InstrumentSpec& t = scene.instruments[i];
        if (!t.mesh.empty()) {
            try {
                out.meshes.push_back(std::make_unique<render::Mesh>(withStderrCaptured(
                    [&] { return render::loadMesh(t.mesh.string()); }, "assimp")));
            } catch (const Error& e) {
                throw InputError(scene.file.string() + ": /instruments/" + std::to_string(i) +
                                 "/mesh: " + e.what());
            }
        } else {
            // No file: the same shape as the committed meshes, a unit-diameter cylinder.
            out.meshes.push_back(
                std::make_unique<render::Mesh>(render::makeCylinder(0.5f, kMeshLengthMm)));
        }
        out.instruments.push_back(out.meshes.back().get());
    }
    return out;
}

}  // namespace vitreo
