// vitreo render-vdb IN.vdb OUT.png: one .vdb file with vdb_render's options and meanings
// (absorb/scatter per voxel of path, -light direction to the light and colour, steps in
// voxels), on the GPU path of vitreo_render, so the two can be compared on the same work.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>

#include "core/Error.h"
#include "render/Renderer.h"
#include "tools/commands/Commands.h"
#include "tools/common/Cli.h"
#include "tools/common/FileExtension.h"
#include "tools/common/Timing.h"
#include "tools/imaging/ImageFile.h"
#include "tools/scene/VolumeFromGrid.h"

namespace vitreo {

namespace {

Eigen::Vector3f vec3(const std::string& text, const std::string& what) {
    const std::vector<double> v = ArgParser::toDoubles(text, what, 3);
    return Eigen::Vector3f(float(v[0]), float(v[1]), float(v[2]));
}

ArgParser makeParser() {
    ArgParser p("vitreo render-vdb",
                "Render one .vdb density grid to an image, with vdb_render's options.");
    p.positional("IN", "input .vdb file");
    p.positional("OUT", "output image (.png: 8-bit sRGB RGBA; .exr: linear float RGBA)");
    p.option({"-res"}, "WxH", "image size in pixels", "1920x1080");
    p.option({"-translate", "-t"}, "X,Y,Z", "camera position (world units)", "0,0,0");
    p.option({"-lookat"}, "X,Y,Z", "point the camera at (default: the volume's centre)");
    p.option({"-rotate", "-r"}, "X,Y,Z",
             "camera rotation in degrees about x, then y, then z (instead of -lookat)");
    p.option({"-up"}, "X,Y,Z", "up direction with -lookat", "0,1,0");
    p.option({"-fov"}, "DEG", "horizontal field of view in degrees", "44.8");
    p.option({"-near"}, "F", "camera near plane", "0.001");
    p.option({"-far"}, "F", "camera far plane", "1e30");
    p.option({"-absorb"}, "R,G,B", "absorption per voxel of path and unit density", "0.1,0.1,0.1");
    p.option({"-scatter"}, "R,G,B", "scattering per voxel of path and unit density", "1.5,1.5,1.5");
    p.option({"-light"}, "X,Y,Z[,R,G,B]", "direction to the directional light, and its colour",
             "0.3,0.3,0,0.7,0.7,0.7");
    p.option({"-step"}, "F", "step along camera rays, in voxels", "1");
    p.option({"-shadowstep"}, "F", "step along light rays, in voxels", "3");
    p.option({"-cutoff"}, "F", "density and transmittance cutoff", "0.005");
    p.option({"-gain"}, "F", "in-scattering along light rays (vdb_render's multi-scatter hack)",
             "0.2");
    p.option({"-name"}, "S", "name of the float grid (default: the first float grid)", "");
    p.option({"-cpus"}, "N", "llvmpipe threads (LP_NUM_THREADS); 0: all CPUs", "0");
    p.option({"--gl"}, "osmesa|egl", "OpenGL backend", "osmesa");
    p.option({"--light-res"}, "N", "largest dimension of the light-transmittance volume (voxels)",
             "64");
    p.option(
        {"--radiometry"}, "vdb_render|physical",
        "vdb_render: its convention, a phase function of 1 at g = 0 (the -light colour is 4 pi "
        "times an irradiance); physical: the -light colour is the irradiance and the phase "
        "function is normalised (1 / 4 pi), so that the image is radiance",
        "vdb_render");
    p.flag({"-v"}, "verbose: print timings");
    p.flag({"--linear-png"},
           "write PNG values linearly (no sRGB curve), RGB only, as vdb_render does");
    p.epilog(
        "Example (as in vdb_render):\n"
        "  vitreo render-vdb sphere.vdb out.png -res 640x480 -translate 0,0,30 -lookat 0,0,0 \\\n"
        "      -absorb 0.01,0.01,0.01 -scatter 0.02,0.02,0.02 -light 0.3,0.3,1,0.7,0.7,0.7 \\\n"
        "      -step 1 -shadowstep 3 -cpus 2 -v\n"
        "Differences from vdb_render: trilinear sampling of the grid's active bounding box on\n"
        "the GPU; light transmittance from a per-frame light volume of --light-res voxels, not\n"
        "a shadow ray per sample; PNG output is sRGB-encoded.");
    return p;
}

render::Lights sunLight(const std::string& text) {
    const auto commas = std::count(text.begin(), text.end(), ',');
    const std::vector<double> v = ArgParser::toDoubles(text, "-light", commas == 2 ? 3 : 6);
    render::Lights lights;
    render::DirectionalLight sun;
    sun.directionToLight = Eigen::Vector3f(float(v[0]), float(v[1]), float(v[2]));
    if (v.size() == 6) sun.colour = Eigen::Vector3f(float(v[3]), float(v[4]), float(v[5]));
    sun.castsShadows = false;  // no meshes here: the gel shadows itself via the light volume
    lights.directionals.push_back(sun);
    return lights;
}

render::Camera cameraFromOptions(const ArgParser& p, const render::VolumeData& volume, int width,
                                 int height) {
    render::Camera camera;
    camera.eye = vec3(p.get("-translate"), "-translate");
    camera.up = vec3(p.get("-up"), "-up");
    if (p.has("-rotate")) {
        const Eigen::Vector3f deg = vec3(p.get("-rotate"), "-rotate");
        const float k = std::numbers::pi_v<float> / 180.0f;
        // vdb_render accumulates post-rotations about x, y, then z.
        const Eigen::Matrix3f worldFromCameraRotation =
            (Eigen::AngleAxisf(deg.z() * k, Eigen::Vector3f::UnitZ()) *
             Eigen::AngleAxisf(deg.y() * k, Eigen::Vector3f::UnitY()) *
             Eigen::AngleAxisf(deg.x() * k, Eigen::Vector3f::UnitX()))
                .toRotationMatrix();
        camera.target = camera.eye - worldFromCameraRotation.col(2);
        camera.up = worldFromCameraRotation.col(1);
    } else if (p.has("-lookat")) {
        camera.target = vec3(p.get("-lookat"), "-lookat");
    } else if (!volume.empty()) {
        camera.target =
            volume.worldFromIndex * (0.5f * (volume.dims.cast<float>() - Eigen::Vector3f::Ones()));
    } else {
        camera.target = camera.eye - Eigen::Vector3f::UnitZ();
    }
    const float aspect = float(width) / float(height);
    camera.verticalFovDeg = render::Camera::verticalFromHorizontalFov(
        static_cast<float>(p.getDouble("-fov", 1e-3, 179.0)), aspect);
    camera.nearMm = static_cast<float>(p.getDouble("-near", 1e-9, 1e30));
    // A finite far plane keeps the depth buffer meaningful; rays ignore it.
    camera.farMm = static_cast<float>(std::min(p.getDouble("-far", 1e-9, 1e38), 1e6));

    return camera;
}

render::RenderSettings settingsFromOptions(const ArgParser& p, int width, int height) {
    render::RenderSettings rs;
    rs.width = width;
    rs.height = height;
    rs.stepVoxels = static_cast<float>(p.getDouble("-step", 1e-3, 1e3));
    rs.shadowStepVoxels = static_cast<float>(p.getDouble("-shadowstep", 1e-3, 1e3));
    rs.lightVolumeMaxDim = static_cast<int>(p.getInt("--light-res", 4, 2048));
    rs.minTransmittance = static_cast<float>(std::sqrt(p.getDouble("-cutoff", 0.0, 1.0)));
    rs.countSamples = p.has("-v");

    return rs;
}

render::TransferFunction transferFromOptions(const ArgParser& p, float voxelMm) {
    render::TransferFunction tf;
    tf.absorption = vec3(p.get("-absorb"), "-absorb") / voxelMm;
    tf.scattering = vec3(p.get("-scatter"), "-scatter") / voxelMm;
    tf.densityCutoff = static_cast<float>(p.getDouble("-cutoff", 0.0, 1.0));
    tf.shadowGain = static_cast<float>(p.getDouble("-gain", 0.0, 1e6));
    tf.anisotropy = 0.0f;
    const std::string radiometry = p.get("--radiometry");
    if (radiometry != "vdb_render" && radiometry != "physical")
        throw UsageError("--radiometry " + radiometry + ": expected vdb_render or physical");
    tf.vdbRenderPhase = radiometry == "vdb_render";
    tf.specular = 0.0f;

    return tf;
}

// vdb_render's PNGs: linear values, saturated and rounded, opaque.
render::Image linearPng(const render::Image& linear) {
    cv::Mat rgb8(linear.size(), CV_8UC4);
    linear.convertTo(rgb8, CV_8UC4, 255.0);
    for (int y = 0; y < rgb8.rows; ++y)
        for (int x = 0; x < rgb8.cols; ++x) rgb8.at<cv::Vec4b>(y, x)[3] = 255;
    return rgb8;
}

}  // namespace

int runRenderVdb(const Args& args) {
    ArgParser p = makeParser();
    if (!p.parse(args)) return 0;
    const auto t0 = SteadyClock::now();
    const auto secondsSince = [](SteadyClock::time_point t) { return msSince(t) / 1e3; };

    const auto [width, height] = ArgParser::toSize(p.get("-res"), "-res");
    const long cpus = p.getInt("-cpus", 0, 1024);
    const std::string out = p.get("OUT");
    const std::string ext = lowerExtension(out);
    if (ext != ".png" && ext != ".exr")
        throw UsageError("OUT " + out + ": expected a .png or .exr file name");
    // llvmpipe reads LP_NUM_THREADS when the context's screen is created.
    if (cpus > 0) setenv("LP_NUM_THREADS", std::to_string(cpus).c_str(), 1);
    render::GlBackend backend;
    try {
        backend = render::parseGlBackend(p.get("--gl"));
    } catch (const Error& e) {
        throw UsageError(std::string("--gl: ") + e.what());
    }
    const render::Lights lights = sunLight(p.get("-light"));

    render::VolumeData volume = loadVdbVolume(p.get("IN"), p.get("-name"));
    const double tLoad = secondsSince(t0);
    const float voxelMm = volume.empty() ? 1.0f : volume.voxelSize();
    const render::Camera camera = cameraFromOptions(p, volume, width, height);

    auto context = render::createGlContext(backend);
    render::Renderer renderer(*context, settingsFromOptions(p, width, height));
    renderer.setTransferFunction(transferFromOptions(p, voxelMm));
    renderer.setVolume(&volume);
    const double tSetup = secondsSince(t0);
    const bool exr = ext == ".exr";
    const bool vdbRenderPng = p.has("--linear-png") && !exr;
    render::Image image = exr || vdbRenderPng ? renderer.renderLinear(camera, lights)
                                              : renderer.render(camera, lights);
    const double tRender = secondsSince(t0);
    if (vdbRenderPng) image = linearPng(image);
    writeImage(out, image);
    if (p.has("-v")) {
        const render::FrameStats& s = renderer.lastFrameStats();
        std::cout << "vitreo render-vdb: " << context->description() << "\n"
                  << "  grid " << volume.dims.transpose() << " voxels of " << voxelMm
                  << " mm, image " << width << "x" << height << "\n"
                  << "  load " << tLoad << " s, set-up " << (tSetup - tLoad) << " s, render "
                  << (tRender - tSetup) << " s (light volume " << s.lightVolumeMs / 1e3
                  << " s, march " << s.volumeMs / 1e3 << " s), total " << secondsSince(t0) << " s\n"
                  << "  " << s.volumeSamples << " volume samples ("
                  << s.volumeSamples / std::max(s.volumeMs / 1e3, 1e-9) << " per second)\n";
    }
    return 0;
}

}  // namespace vitreo
