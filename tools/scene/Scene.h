// The scene: what a scene file (scenes/*.json, format "vitreo-scene" version 1) describes.
// Millimetres throughout; the eye's centre is the origin, +z points out of the cornea toward
// the surgical microscope, +y is superior (12 o'clock).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tools/scene/OutputPattern.h"

namespace vitreo {

/// A pose of an instrument at one time: its tip and the direction it points (handle -> tip).
struct PoseKey {
    double timeS = 0;
    Eigen::Vector3d tipMm = Eigen::Vector3d::Zero();
    Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();
};

/// The light pipe's lamp: the fibre's end at the tip, a beam of 50-100 degrees (scenes/README.md).
struct LampSpec {
    bool cone = false;  // profile "cone" (a hard-edged cone) instead of the default "lobe"
    /// lobe: the full angle at half intensity (the exponent of cos^n follows from it);
    /// cone: the full opening angle.
    double coneAngleDeg = 70;
    std::optional<double> exponent;  // lobe: cos^n's n, instead of the angle
    double falloff = 0.25;           // cone: share of its half angle over which light fades to 0
    /// The light leaving the fibre, lumens (published light pipes: 20-56 lm), unless
    /// `intensityCd` gives the intensity on the axis directly.
    double fluxLm = 25;
    std::optional<double> intensityCd;
    Eigen::Vector3d color{1.0, 0.96, 0.88};  // relative; scaled to a luminance of 1
    double sourceSizeMm = 0.4;  // diameter of the emitting fibre end: soft shadow edges
};

enum class InstrumentKind { Vitrector, LightPipe, Other };

struct InstrumentSpec {
    std::string name;
    InstrumentKind kind = InstrumentKind::Other;
    double gaugeMm = 0.6;        // outer diameter (23G)
    double lengthMm = 30;        // shaft length from the tip
    std::filesystem::path mesh;  // resolved file path; empty: generated procedurally
    Eigen::Vector3d color{0.75, 0.76, 0.78};
    bool castsShadow = true;
    // Vitrector.
    double portOffsetMm = 0.3;  // port centre behind the tip
    double portSizeMm = 0.3;
    double cutRateCpm = 5000;
    // Aspiration vacuum; the gel in the port is drawn in at kPortSpeedMmS * vacuum / 650
    // (see tools/scene/Vitrectomy.h).
    double vacuumMmHg = 300;
    // Light pipe.
    std::optional<LampSpec> lamp;
    std::vector<PoseKey> keys;
    std::optional<Eigen::Vector3d> portMm;  // trocar: keys without a direction point away from it
};

struct CameraKey {
    double timeS = 0;
    Eigen::Vector3d positionMm{0, 0, 40};
    Eigen::Vector3d targetMm{0, 0, -8};
    Eigen::Vector3d up{0, 1, 0};
    double fovDeg = 30;
};

struct EyeSpec {
    double globeDiameterMm = 24;
    double scleraThicknessMm = 0.5;
    double pupilDiameterMm = 8;         // dilated for surgery
    std::string fundus = "procedural";  // or an image path (resolved)
    // The procedural fundus (tools/scene/Fundus.h).
    std::uint32_t fundusSeed = 1;
    double pigmentation = 0.5, choroidTexture = 0.5;
    // A fundus image: the full angle through the eye's centre across its width.
    double fundusImageFieldDeg = 100;
    // The retina's specular lobe (normalised Blinn-Phong, render/Mesh.h): the sheen of the
    // inner limiting membrane.
    double retinaSpecular = 0.02, retinaShininess = 16;
    bool lens = true;
    bool iris = true;
    // Cutaway for side views: everything of the eye's shell with n.x > offset is removed.
    std::optional<Eigen::Vector4d> cutaway;  // (n, offset)
};

/// A region of different gel: a stiff membrane disc or a dense opacity.
struct GelRegion {
    enum class Shape { Sphere, Disc } shape = Shape::Sphere;
    Eigen::Vector3d centerMm = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    double radiusMm = 1;
    double thicknessMm = 0.5;  // discs
    double density = 0.8;
    std::string material;  // explicit material name, or empty: from the density table
};

/// ChainMail limits in units of the lattice spacing (seed paper, Fig. 3 and 4).
struct MaterialSpec {
    std::string name;
    double minDist = 0.6, maxDist = 1.6, maxShear = 0.5;
    double eqMinDist = 0.95, eqMaxDist = 1.05, eqMaxShear = 0.05;
    // Where a link breaks (absolute offsets like min/max/shear); unset: at the hard limits.
    std::optional<double> tearMin, tearMax, tearShear;
};

struct VitreousSpec {
    double spacingMm = 0.25;
    enum class Source { Procedural, Vdb, Image } source = Source::Procedural;
    std::filesystem::path file;        // .vdb or gray image
    std::string gridName = "density";  // in the .vdb
    double coreDensity = 0.35, cortexDensity = 0.7, cortexThicknessMm = 1.2;
    double hyaloidDensity = 0.9, hyaloidThicknessMm = 0.3;
    std::vector<GelRegion> regions;
    std::vector<MaterialSpec> materials;  // explicit, by name
    MaterialSpec rigid{"rigid", 0.95, 1.05, 0.05, 0.99, 1.01, 0.01, {}, {}, {}};
    MaterialSpec soft{"soft", 0.5, 2.0, 0.8, 0.95, 1.05, 0.05, {}, {}, {}};
    double anchorBaseWidthMm = 2.0;   // vitreous base band around the ora serrata
    double anchorDiscRadiusMm = 1.0;  // optic disc
    int relaxIterations = 2;
    // Transfer function: extinction per mm at density 1, scattering albedo, colour.
    double extinctionPerMm = 0.12;
    double albedo = 0.9;
    Eigen::Vector3d color{0.92, 0.95, 1.0};
    double specular = 0;      // gel highlights (render/TransferFunction.h), off by default
    double anisotropy = 0.8;  // Henyey-Greenstein g: forward scattering (scenes/README.md)
};

struct RenderSpec {
    int width = 640, height = 480;
    double stepVoxels = 1.0;
    std::string gl = "osmesa";
    double microscopeLux = 0;       // the microscope's coaxial illuminance; off in posterior work
    double whiteLuminance = 40000;  // cd/m^2 shown as white
    int shadowMapSize = 2048;
    bool interreflection = true;  // the globe's wall as an integrating sphere (scenes/README.md)
};

/// The operating microscope's stereo pair (`render --stereo`, `shadow-study --stereo`): two
/// views converging on the camera's target at the microscope's convergence angle
/// 2 atan(base / (2 working distance)). Defaults: an ophthalmic microscope's objective of
/// f = 200 mm and a stereo base of 22 mm (about 6.3 degrees; scenes/README.md).
struct StereoSpec {
    double baseMm = 22.0;
    double workingDistanceMm = 200.0;
};

/// How the camera projects: a pinhole (fov_deg vertical), or the wide-angle viewing system
/// (tools/scene/WideAngleLens.h; fov_deg the field across the image's circle, 60-150 degrees).
enum class CameraProjection { Perspective, WideAngle };

struct Scene {
    std::filesystem::path file;  // where it was read from ("<built-in>" otherwise)
    std::string title;
    EyeSpec eye;
    VitreousSpec vitreous;
    std::vector<InstrumentSpec> instruments;
    std::vector<CameraKey> camera;
    CameraProjection projection = CameraProjection::Perspective;
    StereoSpec stereo;
    RenderSpec render;
    int frames = 48;
    double fps = 24;
    OutputPattern outputPattern;  // the frame files' names (output/pattern)
};

/// The most entries of a scene's arrays: each costs work in every frame (a region is tested at
/// every lattice node, an instrument gets a mesh and a shadow map), so they are bounded.
inline constexpr std::size_t kMaxInstruments = 16;
inline constexpr std::size_t kMaxKeyframes = 10000;  // per instrument, and the camera's
inline constexpr std::size_t kMaxRegions = 256;
inline constexpr std::size_t kMaxMaterials = 64;

/// Reads and validates a scene file: every value, every file it names (regular files; images'
/// and meshes' sizes from their headers), before anything is made from it. Throws InputError
/// naming the file and place.
Scene loadScene(const std::filesystem::path& file);
/// The same for scene text that `file` names (relative paths are resolved from its folder).
Scene loadSceneText(const std::string& text, const std::filesystem::path& file);
/// The scene `tools/vitreo render` renders when given none (scenes/default.json).
std::filesystem::path defaultScenePath();

/// Smooth (Catmull-Rom) interpolation of instrument poses and camera keys at a time.
PoseKey poseAt(const std::vector<PoseKey>& keys, double timeS);
CameraKey cameraAt(const std::vector<CameraKey>& keys, double timeS);

/// Which of the microscope's views: the camera itself, or its left or right eye.
enum class StereoView { Centre, Left, Right };
/// The camera of a view: the left and right eyes sit at the camera's distance from its target,
/// turned about its up axis through the target by -/+ half the convergence angle (so that they
/// converge on the target, as the microscope's two paths converge on its focal plane).
CameraKey stereoViewOf(const CameraKey& c, const StereoSpec& stereo, StereoView view);

}  // namespace vitreo
