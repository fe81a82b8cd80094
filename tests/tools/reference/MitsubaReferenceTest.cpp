// Vitreo's radiometry against Mitsuba 3, a physically based renderer, on scenes both express
// exactly. First, a heterogeneous density grid under a directional light, rendered by the
// command a user types (`vitreo render-vdb --radiometry physical`). Then a light pipe's disc lamp
// (Lambertian, facing down) over the inside of a diffuse retina sphere, an instrument cylinder
// casting its shadow, without and with a homogeneous forward-scattering gel filling the sphere. The
// same meshes (PLY files written here), the same camera; Mitsuba (the `mitsuba` package, installed
// into a virtual environment under the build tree on first use;
// tests/reference/mitsuba_reference.py) computes direct light and single scattering by Monte Carlo,
// and, with paths of up to 64 events, the gel's multiple scattering and the light the globe's wall
// interreflects (render/Interreflection.h).
// Compared in linear radiance, no factor taken out: the mean relative error over the lit pixels,
// the shadow's 50 % edges and its penumbra's width.
#include <gtest/gtest.h>

#include <openvdb/openvdb.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "render/GlContext.h"
#include "render/Interreflection.h"
#include "render/Renderer.h"
#include "tests/tools/RunVitreo.h"
#include "tools/common/ShellQuote.h"

namespace fs = std::filesystem;
using namespace vitreo;
using namespace vitreo::render;

namespace {

constexpr int kWidth = 160, kHeight = 120;
constexpr float kFovDeg = 50.0f;
const Eigen::Vector3f kEye(0.0f, -3.0f, 6.0f), kTarget(1.0f, 0.0f, -10.0f), kUp(0, 1, 0);
constexpr float kGlobeMm = 10.0f;
const Eigen::Vector3f kLamp(-2.0f, 0.0f, 2.0f), kLampAxis(0.0f, 0.0f, -1.0f);
constexpr float kLampRadiusMm = 0.3f, kLampRadiance = 100.0f;
const Eigen::Vector3f kTip(0.5f, 0.0f, -5.0f), kHandle(6.0f, 0.0f, 5.0f);
constexpr float kRetinaAlbedo = 0.6f, kShaftAlbedo = 0.3f;

// Mitsuba's Python, in a virtual environment made on first use; empty when it cannot be made.
// The tests of this file run in parallel: the first makes the environment under a lock, the
// others wait for it, and an environment counts only once its installation completed.
std::string mitsubaPython(std::string& why) {
    const fs::path venv = fs::path(VITREO_BINARY_DIR) / "mitsuba-venv";
    const std::string python = (venv / "bin" / "python").string();
    const fs::path complete = venv / ".installed";
    if (fs::exists(complete)) return python;
    const std::string v = shellQuote(venv.string());
    const test::RunResult made =
        test::runShell("flock " + shellQuote(venv.string() + ".lock") + " sh -c " +
                       shellQuote("test -f " + shellQuote(complete.string()) + " || { rm -rf " + v +
                                  " && python3 -m venv " + v + " && " + shellQuote(python) +
                                  " -m pip install -q mitsuba==3.9.1 numpy && touch " +
                                  shellQuote(complete.string()) + "; }"));
    if (made.exitCode != 0 || !fs::exists(complete)) {
        why = made.err;
        return "";
    }
    return python;
}

void writePly(const fs::path& file, const Mesh& m) {
    std::ofstream out(file);
    out << "ply\nformat ascii 1.0\nelement vertex " << m.positions.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\n"
           "property float ny\nproperty float nz\nelement face "
        << m.triangleCount() << "\nproperty list uchar int vertex_indices\nend_header\n";
    out.precision(9);
    for (std::size_t i = 0; i < m.positions.size(); ++i)
        out << m.positions[i].x() << ' ' << m.positions[i].y() << ' ' << m.positions[i].z() << ' '
            << m.normals[i].x() << ' ' << m.normals[i].y() << ' ' << m.normals[i].z() << '\n';
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
        out << "3 " << m.indices[3 * t] << ' ' << m.indices[3 * t + 1] << ' '
            << m.indices[3 * t + 2] << '\n';
}

// The instrument: a closed cylinder from the tip towards the handle, in world coordinates.
Mesh shaft() {
    Mesh m = makeCylinder(0.3f, (kHandle - kTip).norm(), 48);
    const Eigen::Quaternionf turn =
        Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), (kHandle - kTip).normalized());
    for (Eigen::Vector3f& p : m.positions) p = turn * p + kTip;
    for (Eigen::Vector3f& n : m.normals) n = turn * n;
    return m;
}

// What fills the globe (sigma_t 0: nothing) and which light is compared.
struct Gel {
    float sigmaT = 0, albedo = 0, g = 0;
    // Paths of up to 64 events in Mitsuba. With gel: Vitreo's similarity approximation of its
    // multiple scattering, the retina black so that the gel's own light is compared. Without:
    // Vitreo's interreflection of the retina (render/Interreflection.h).
    bool allOrders = false;
};

// Paths of any length without gel: direct light plus the globe's interreflection.
const Gel kBounces{0.0f, 0.0f, 0.0f, true};

bool hasGel(const Gel* gel) {
    return gel && gel->sigmaT > 0;
}

// Vitreo's image (linear radiance, green channel, rows from the top).
std::vector<float> renderVitreo(const Mesh& globe, const Mesh& rod, const Gel* gel) {
    static std::unique_ptr<GlContext> ctx = createGlContext(GlBackend::OSMesa);
    RenderSettings rs;
    rs.width = kWidth;
    rs.height = kHeight;
    rs.stepVoxels = 0.5f;
    rs.shadowMapSize = 2048;
    Renderer r(*ctx, rs);
    MeshInstance a, b;
    a.mesh = &globe;
    a.material.baseColor =
        Eigen::Vector3f::Constant(hasGel(gel) && gel->allOrders ? 0.0f : kRetinaAlbedo);
    a.material.specular = 0.0f;
    a.material.castsShadow = false;
    b.mesh = &rod;
    b.material.baseColor = Eigen::Vector3f::Constant(kShaftAlbedo);
    b.material.specular = 0.0f;
    r.setMeshes({a, b});
    VolumeData volume;
    if (hasGel(gel)) {
        // The gel's box around the globe: rays and light paths stay inside the sphere, where
        // the box and Mitsuba's sphere hold the same gel.
        const int n = 88;
        Eigen::Affine3f worldFromIndex = Eigen::Affine3f::Identity();
        worldFromIndex.scale(0.25f);
        worldFromIndex.pretranslate(Eigen::Vector3f::Constant(-0.125f * float(n - 1)));
        volume = VolumeData::filled({n, n, n}, 1.0f, worldFromIndex);
        r.setVolume(&volume);
        TransferFunction tf;
        tf.scattering = Eigen::Vector3f::Constant(gel->sigmaT * gel->albedo);
        tf.absorption = Eigen::Vector3f::Constant(gel->sigmaT * (1 - gel->albedo));
        tf.anisotropy = gel->g;
        tf.densityCutoff = 1e-4f;
        tf.similarityTransport = gel->allOrders;
        r.setTransferFunction(tf);
    }
    Lights lights;
    SpotLight lamp;
    lamp.position = kLamp;
    lamp.direction = kLampAxis;
    lamp.profile = SpotProfile::CosineLobe;
    lamp.exponent = 1.0f;  // a Lambertian disc: I(theta) = L pi R^2 cos(theta)
    lamp.intensity = kLampRadiance * std::numbers::pi_v<float> * kLampRadiusMm * kLampRadiusMm;
    lamp.sourceRadiusMm = kLampRadiusMm;
    lamp.colour = Eigen::Vector3f::Ones();
    lights.spots.push_back(lamp);
    if (gel && !hasGel(gel)) {
        const SphericalEnclosure globeWall = makeSphericalEnclosure(
            Eigen::Vector3f::Zero(), kGlobeMm, 4096,
            [](Eigen::Vector3f) { return Eigen::Vector3f::Constant(kRetinaAlbedo); });
        lights.interreflection = interreflectedIrradiance(globeWall, lights.spots, {a, b});
    }
    const Image img = r.renderLinear(Camera::lookAt(kEye, kTarget, kUp, kFovDeg), lights);
    std::vector<float> g(std::size_t(kWidth) * kHeight);
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x)
            g[std::size_t(y) * kWidth + x] = img.at<cv::Vec4f>(y, x)[1];
    return g;
}

std::vector<float> renderMitsuba(const std::string& python, const fs::path& dir, const Gel* gel,
                                 int spp) {
    nlohmann::json job{{"camera",
                        {{"eye", {kEye.x(), kEye.y(), kEye.z()}},
                         {"target", {kTarget.x(), kTarget.y(), kTarget.z()}},
                         {"up", {kUp.x(), kUp.y(), kUp.z()}},
                         {"fov_deg", kFovDeg},
                         {"width", kWidth},
                         {"height", kHeight}}},
                       {"meshes",
                        {{{"ply", (dir / "globe.ply").string()},
                          {"albedo", {kRetinaAlbedo, kRetinaAlbedo, kRetinaAlbedo}}},
                         {{"ply", (dir / "shaft.ply").string()},
                          {"albedo", {kShaftAlbedo, kShaftAlbedo, kShaftAlbedo}}}}},
                       {"disc_lamp",
                        {{"position", {kLamp.x(), kLamp.y(), kLamp.z()}},
                         {"direction", {kLampAxis.x(), kLampAxis.y(), kLampAxis.z()}},
                         {"radius", kLampRadiusMm},
                         {"radiance", kLampRadiance}}},
                       {"spp", spp},
                       {"out", (dir / (gel ? "mitsuba_gel.raw" : "mitsuba.raw")).string()}};
    if (hasGel(gel))
        job["gel"] = {{"sigma_t", gel->sigmaT}, {"albedo", gel->albedo}, {"g", gel->g}};
    if (gel && gel->allOrders) job["max_depth"] = 64;
    if (hasGel(gel) && gel->allOrders) {
        job["meshes"][0]["albedo"] = {0, 0, 0};
        job["out"] = (dir / "mitsuba_all_orders.raw").string();
    }
    if (gel && !hasGel(gel)) job["out"] = (dir / "mitsuba_bounces.raw").string();
    const fs::path jobFile = dir / (!gel             ? "job.json"
                                    : !hasGel(gel)   ? "job_bounces.json"
                                    : gel->allOrders ? "job_all_orders.json"
                                                     : "job_gel.json");
    std::ofstream(jobFile) << job.dump(1);
    const test::RunResult r = test::runShell(shellJoin(
        {python, (fs::path(VITREO_SOURCE_DIR) / "tests/reference/mitsuba_reference.py").string(),
         jobFile.string()}));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    std::vector<float> rgb(std::size_t(kWidth) * kHeight * 3), g(std::size_t(kWidth) * kHeight);
    std::ifstream(job["out"].get<std::string>(), std::ios::binary)
        .read(reinterpret_cast<char*>(rgb.data()), std::streamsize(rgb.size() * sizeof(float)));
    for (std::size_t i = 0; i < g.size(); ++i) g[i] = rgb[3 * i + 1];
    return g;
}

// Pixel of a world point, for the camera above (rows from the top).
Eigen::Vector2d pixelOf(const Eigen::Vector3f& p) {
    const Eigen::Vector3f f = (kTarget - kEye).normalized(), r = f.cross(kUp).normalized();
    const Eigen::Vector3f u = r.cross(f), d = p - kEye;
    const double t = std::tan(0.5 * kFovDeg * std::numbers::pi / 180.0), z = d.dot(f);
    const double nx = d.dot(r) / z / (t * double(kWidth) / kHeight), ny = d.dot(u) / z / t;
    return {(nx + 1) * 0.5 * kWidth - 0.5, (1 - ny) * 0.5 * kHeight - 0.5};
}

float at(const std::vector<float>& img, int x, int y) {
    return img[std::size_t(std::clamp(y, 0, kHeight - 1)) * kWidth + std::clamp(x, 0, kWidth - 1)];
}

// Mean relative error over the lit pixels away from edges (where neither image changes by more
// than a fifth to a neighbour: shadow and silhouette edges are compared by position below).
double meanRelativeError(const std::vector<float>& ours, const std::vector<float>& ref, int& n,
                         double& bias) {
    std::vector<float> sorted = ref;
    std::sort(sorted.begin(), sorted.end());
    const float lit = 0.05f * sorted[sorted.size() * 99 / 100];
    double sum = 0, signedSum = 0;
    n = 0;
    for (int y = 1; y < kHeight - 1; ++y)
        for (int x = 1; x < kWidth - 1; ++x) {
            const float m = at(ref, x, y);
            if (m < lit) continue;
            bool edge = false;
            for (const auto& img : {&ours, &ref})
                for (int k = 0; k < 4; ++k) {
                    const float o = at(*img, x + (k == 0) - (k == 1), y + (k == 2) - (k == 3));
                    edge |= std::abs(o - at(*img, x, y)) > 0.2f * at(*img, x, y);
                }
            if (edge) continue;
            sum += std::abs(at(ours, x, y) - m) / m;
            signedSum += (at(ours, x, y) - m) / m;
            ++n;
        }
    bias = n ? signedSum / n : 1.0;
    return n ? sum / n : 1.0;
}

// Across the shadow along the image column through `px`, at sub-pixel precision: the two 50 %
// crossings between the lit floor on either side and the shadow's minimum, and the mean of the
// two edges' 10-90 % widths.
struct Edges {
    double upper50 = 0, lower50 = 0, penumbra = 0;
};

Edges shadowEdges(const std::vector<float>& img, const Eigen::Vector2d& px) {
    const int x = int(std::lround(px.x())), yc = int(std::lround(px.y()));
    std::vector<double> col(kHeight);
    for (int y = 0; y < kHeight; ++y)
        col[std::size_t(y)] = (at(img, x - 1, y) + at(img, x, y) + at(img, x + 1, y)) / 3;
    int ymin = yc;
    for (int y = yc - 8; y <= yc + 8; ++y)
        if (col[std::size_t(std::clamp(y, 0, kHeight - 1))] < col[std::size_t(ymin)])
            ymin = std::clamp(y, 0, kHeight - 1);
    const double low = col[std::size_t(ymin)];
    auto crossing = [&](int dir, double level) {
        for (int y = ymin; y + dir >= 0 && y + dir < kHeight; y += dir) {
            const double a = col[std::size_t(y)], b = col[std::size_t(y + dir)];
            if ((a - level) * (b - level) <= 0 && a != b) return y + dir * (level - a) / (b - a);
        }
        return double(ymin);
    };
    auto lit = [&](int dir) {  // the lit level 25 rows out, past the penumbra
        return col[std::size_t(std::clamp(ymin + 25 * dir, 0, kHeight - 1))];
    };
    Edges e;
    const double hiU = lit(-1), hiL = lit(1);
    e.upper50 = crossing(-1, low + 0.5 * (hiU - low));
    e.lower50 = crossing(1, low + 0.5 * (hiL - low));
    const double wU =
        std::abs(crossing(-1, low + 0.9 * (hiU - low)) - crossing(-1, low + 0.1 * (hiU - low)));
    const double wL =
        std::abs(crossing(1, low + 0.9 * (hiL - low)) - crossing(1, low + 0.1 * (hiL - low)));
    e.penumbra = 0.5 * (wU + wL);
    return e;
}

// Both images side by side (Vitreo left, Mitsuba right) as an 8-bit sRGB PNG, for the eye.
void writeSideBySide(const fs::path& file, const std::vector<float>& ours,
                     const std::vector<float>& ref) {
    std::vector<float> sorted = ref;
    std::sort(sorted.begin(), sorted.end());
    const float white = sorted[sorted.size() * 995 / 1000];
    cv::Mat out(kHeight, 2 * kWidth, CV_8UC1);
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < 2 * kWidth; ++x) {
            const float v =
                std::clamp(at(x < kWidth ? ours : ref, x % kWidth, y) / white, 0.0f, 1.0f);
            const float srgb =
                v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
            out.at<std::uint8_t>(y, x) = std::uint8_t(std::lround(255 * srgb));
        }
    cv::imwrite(file.string(), out);
}

}  // namespace

// Both tests need Mitsuba's Python; without it (no network) they are skipped, saying why.
class MitsubaReference : public ::testing::Test {
protected:
    void SetUp() override {
        std::string why;
        python = mitsubaPython(why);
        if (python.empty()) GTEST_SKIP() << "Mitsuba 3 could not be installed from PyPI: " << why;
    }
    std::string python;
};

TEST_F(MitsubaReference, DiscLampShadowAndGelMatchInLinearRadiance) {
    const fs::path dir = test::testOutputDir("mitsuba-reference");
    fs::create_directories(dir);
    const Mesh globe = makeSphere(kGlobeMm, 256, 128), rod = shaft();
    writePly(dir / "globe.ply", globe);
    writePly(dir / "shaft.ply", rod);

    // Where the shadow of the shaft's point 2 mm from the tip falls on the retina.
    const Eigen::Vector3f onShaft = kTip + 2.0f * (kHandle - kTip).normalized();
    const Eigen::Vector3f d = (onShaft - kLamp).normalized();
    const float b = kLamp.dot(d), c = kLamp.squaredNorm() - kGlobeMm * kGlobeMm;
    const Eigen::Vector2d shadowPx = pixelOf(kLamp + (-b + std::sqrt(b * b - c)) * d);

    const Gel gel{0.04f, 0.8f, 0.8f}, allOrders{0.04f, 0.8f, 0.8f, true};
    int k = 0;
    for (const Gel* g : {static_cast<const Gel*>(nullptr), &gel, &allOrders, &kBounces}) {
        const std::vector<float> ours = renderVitreo(globe, rod, g);
        const std::vector<float> ref = renderMitsuba(python, dir, g, g ? 512 : 256);
        const std::string name = !g             ? "without gel"
                                 : !hasGel(g)   ? "interreflection"
                                 : g->allOrders ? "all orders"
                                                : "with gel";
        writeSideBySide(dir / ("side_by_side_" + std::to_string(k++) + ".png"), ours, ref);
        int n = 0;
        double bias = 0;  // the signed mean: what is left once the reference's noise averages out
        const double err = meanRelativeError(ours, ref, n, bias);
        std::cout << name << ": mean relative error " << err << " (signed " << bias << ") over "
                  << n << " lit pixels";
        if (hasGel(g) && g->allOrders) {
            // The gel's glow alone is dim, so Mitsuba's noise dominates the mean of |error|
            // even at 512 samples a pixel: its signed mean is the measure of the approximation.
            std::cout << "\n";
            EXPECT_GT(n, 1000);
            EXPECT_LE(std::abs(bias), 0.05);
            continue;
        }
        const Edges eo = shadowEdges(ours, shadowPx), em = shadowEdges(ref, shadowPx);
        std::cout << "; shadow edges " << eo.upper50 << "/" << eo.lower50 << " px (Mitsuba "
                  << em.upper50 << "/" << em.lower50 << "), penumbra " << eo.penumbra
                  << " px (Mitsuba " << em.penumbra << ")\n";
        EXPECT_GT(n, 2000);
        EXPECT_LE(err, 0.05);
        EXPECT_LE(std::abs(bias), 0.02);
        EXPECT_NEAR(eo.upper50, em.upper50, 1.0);
        EXPECT_NEAR(eo.lower50, em.lower50, 1.0);
        EXPECT_NEAR(eo.penumbra / em.penumbra, 1.0, 0.10);
    }
}

TEST_F(MitsubaReference, HeterogeneousGridUnderASunThroughRenderVdb) {
    const fs::path dir = test::testOutputDir("mitsuba-reference-grid");
    fs::create_directories(dir);
    // A smooth blob with ripples, zero at the grid's edge: 40^3 voxels of 0.5 mm about the
    // origin, written as a .vdb for Vitreo and as raw floats (x fastest) for Mitsuba.
    constexpr int n = 40;
    constexpr double voxel = 0.5;
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
    std::vector<float> raw(std::size_t(n) * n * n);
    auto acc = grid->getAccessor();
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const double px = (x - 19.5) / 19.5, py = (y - 19.5) / 19.5, pz = (z - 19.5) / 19.5;
                const double r2 = px * px + py * py + pz * pz;
                const double d =
                    std::max(0.0, 1.0 - r2) * (0.7 + 0.3 * std::sin(6 * px) * std::cos(5 * py));
                raw[(std::size_t(z) * n + std::size_t(y)) * n + std::size_t(x)] = float(d);
                if (d > 0) acc.setValue({x, y, z}, float(d));
            }
    openvdb::io::File(dir.string() + "/blob.vdb").write({grid});
    std::ofstream(dir / "blob.raw", std::ios::binary)
        .write(reinterpret_cast<const char*>(raw.data()),
               std::streamsize(raw.size() * sizeof(float)));
    // Per mm: sigma_s 0.6, sigma_a 0.2 (render-vdb's -absorb and -scatter are per voxel).
    const double sigmaS = 0.6, sigmaA = 0.2;
    const Eigen::Vector3d toLight = Eigen::Vector3d(0.4, 0.7, 0.6).normalized();
    const double hFov = 40.0,
                 vFov = 2 * std::atan(std::tan(hFov * M_PI / 360) * kHeight / kWidth) * 180 / M_PI;
    // The grid's voxel centres run from 0 to 19.5 mm; the camera looks at its middle.
    const Eigen::Vector3d centre = Eigen::Vector3d::Constant(19.5 * voxel),
                          eye = centre + Eigen::Vector3d(0, -8, 40);
    char light[128], tr[96], at[96];
    std::snprintf(light, sizeof light, "%.9g,%.9g,%.9g,1,1,1", toLight.x(), toLight.y(),
                  toLight.z());
    std::snprintf(tr, sizeof tr, "%.9g,%.9g,%.9g", eye.x(), eye.y(), eye.z());
    std::snprintf(at, sizeof at, "%.9g,%.9g,%.9g", centre.x(), centre.y(), centre.z());
    const test::RunResult r =
        test::runVitreo({"render-vdb",
                         (dir / "blob.vdb").string(),
                         (dir / "vitreo.exr").string(),
                         "-res",
                         std::to_string(kWidth) + "x" + std::to_string(kHeight),
                         "-translate",
                         tr,
                         "-lookat",
                         at,
                         "-fov",
                         std::to_string(hFov),
                         "-absorb",
                         std::to_string(sigmaA * voxel) + "," + std::to_string(sigmaA * voxel) +
                             "," + std::to_string(sigmaA * voxel),
                         "-scatter",
                         std::to_string(sigmaS * voxel) + "," + std::to_string(sigmaS * voxel) +
                             "," + std::to_string(sigmaS * voxel),
                         "-light",
                         light,
                         "-step",
                         "0.25",
                         "-shadowstep",
                         "0.5",
                         "-cutoff",
                         "0",
                         "-gain",
                         "0",
                         "--light-res",
                         "40",
                         "--radiometry",
                         "physical"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1);
    const cv::Mat exr = cv::imread((dir / "vitreo.exr").string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(exr.empty());
    std::vector<float> ours(std::size_t(kWidth) * kHeight);
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const float* px = exr.ptr<float>(y) + x * exr.channels();
            ours[std::size_t(y) * kWidth + x] = px[1];  // green (BGR order in OpenCV)
        }
    nlohmann::json job{
        {"camera",
         {{"eye", {eye.x(), eye.y(), eye.z()}},
          {"target", {centre.x(), centre.y(), centre.z()}},
          {"up", {0, 1, 0}},
          {"fov_deg", vFov},
          {"width", kWidth},
          {"height", kHeight}}},
        {"grid",
         {{"file", (dir / "blob.raw").string()},
          {"dims", {n, n, n}},
          // The box the voxels fill: from the first voxel's lower face to the last's upper.
          {"lo", {-0.5 * voxel, -0.5 * voxel, -0.5 * voxel}},
          {"hi", {(n - 0.5) * voxel, (n - 0.5) * voxel, (n - 0.5) * voxel}},
          {"sigma_t", sigmaS + sigmaA},
          {"albedo", sigmaS / (sigmaS + sigmaA)}}},
        {"sun", {{"to_light", {toLight.x(), toLight.y(), toLight.z()}}, {"irradiance", 1.0}}},
        {"spp", 512},
        {"out", (dir / "mitsuba.raw").string()}};
    std::ofstream(dir / "job.json") << job.dump(1);
    const test::RunResult m = test::runShell(shellJoin(
        {python, (fs::path(VITREO_SOURCE_DIR) / "tests/reference/mitsuba_reference.py").string(),
         (dir / "job.json").string()}));
    ASSERT_EQ(m.exitCode, 0) << m.err;
    std::vector<float> rgb(std::size_t(kWidth) * kHeight * 3), ref(std::size_t(kWidth) * kHeight);
    std::ifstream(dir / "mitsuba.raw", std::ios::binary)
        .read(reinterpret_cast<char*>(rgb.data()), std::streamsize(rgb.size() * sizeof(float)));
    for (std::size_t i = 0; i < ref.size(); ++i) ref[i] = rgb[3 * i + 1];
    writeSideBySide(dir / "side_by_side.png", ours, ref);
    int count = 0;
    double bias = 0;
    const double err = meanRelativeError(ours, ref, count, bias);
    std::cout << "grid: mean relative error " << err << " (signed " << bias << ") over " << count
              << " lit pixels\n";
    EXPECT_GT(count, 2000);
    EXPECT_LE(err, 0.05);
    EXPECT_LE(std::abs(bias), 0.02);
}
