// `vitreo deform2d`: the seed paper's 2D demonstration (Schill et al. 1999, section 4 and
// Fig. 6), modelled in tools/studies/Deform2d.h. This file reads the options and the image,
// checks everything before the output folder is touched, and writes the frames and report.json.
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/ChainMail.h"
#include "core/Error.h"
#include "tools/commands/Commands.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/Cli.h"
#include "tools/common/FileExtension.h"
#include "tools/common/Progress.h"
#include "tools/common/ReadFile.h"
#include "tools/imaging/ImageFile.h"
#include "tools/studies/Deform2d.h"
#include "tools/studies/DemoImage.h"
#include "tools/studies/MaterialLut.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

// ---- Image files. The frames are gray (one channel) or colour (BGR), so they are encoded
// here rather than as the renderer's RGBA images.

void writeImageFile(const fs::path& path, const cv::Mat& image) {
    const std::string ext = lowerExtension(path);
    if (ext != ".png")
        throw UsageError(path.string() + ": unsupported image format '" + ext + "' (use .png)");
    cv::Mat rgb = image;
    if (image.channels() == 3) cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
    writeBytesAtomically(path, encodePngBytes(rgb));
}

cv::Mat readGray(const fs::path& file) {
    return decodeImage8(readFileBytes(file), file.string(), 1);
}

// ---- Command-line values.

MaterialLimits parseLimits(const ArgParser& p, const std::string& name) {
    const std::string text = p.get(name);
    const std::vector<double> v = ArgParser::toDoubles(text, name, 3);
    const MaterialLimits l{float(v[0]), float(v[1]), float(v[2])};
    try {
        materialOf(l).validate();
    } catch (const ValueError& e) {
        throw UsageError(name + " " + text + ": " + e.what() +
                         " (need 0 <= MIN <= 1 <= MAX and SHEAR >= 0)");
    }
    return l;
}

ImagePoint parsePoint(const std::string& text, const std::string& what) {
    const std::vector<double> v = ArgParser::toDoubles(text, what, 2);
    for (double c : v)
        if (std::fabs(c) > 1e6)
            throw UsageError(what + " " + text + ": coordinates beyond +-1e6 pixels");
    return {float(v[0]), float(v[1])};
}

std::vector<ImagePoint> parsePath(const std::string& text) {
    std::vector<ImagePoint> out;
    size_t start = 0;
    while (true) {
        const size_t semi = text.find(';', start);
        out.push_back(parsePoint(text.substr(start, semi - start), "--path"));
        if (semi == std::string::npos) break;
        start = semi + 1;
    }
    return out;
}

core::Order parseMode(const std::string& mode) {
    if (mode == "enhanced") return core::Order::Enhanced;
    if (mode == "heap") return core::Order::EnhancedHeap;
    if (mode == "classic") return core::Order::Classic;
    throw UsageError("--mode: expected enhanced, heap or classic, got '" + mode + "'");
}

void declareOptions(ArgParser& p) {
    p.positional("IMAGE", "input image (any format OpenCV reads; converted to gray)", false)
        .option({"--grab"}, "X,Y", "pixel whose element is grabbed (inside the image)")
        .option({"--to"}, "X,Y", "where the grabbed pixel is dragged to (may lie outside)")
        .option({"--path"}, "X,Y;X,Y;...",
                "waypoints between --grab and --to (quote the ';'); without --to the last one "
                "is the end")
        .option({"--frames"}, "N", "frames of the drag, evenly spaced by arc length", "30")
        .option({"--mode"}, "enhanced|classic|heap",
                "propagation order: enhanced (largest violation first, radix heap), heap (the "
                "same order with the paper's binary heap) or classic (Gibson 1997, first moved "
                "first processed)",
                "enhanced")
        .flag({"--compare"},
              "run classic and enhanced side by side (left classic, right enhanced), violated "
              "links in red")
        .option({"--lut"}, "linear|FILE",
                "gray -> material: linear (from --rigid at black to --soft at white) or a text "
                "file of rows 'GRAY MIN MAX SHEAR' (GRAY 0..255 increasing, linear between "
                "rows, '#' comments)",
                "linear")
        .option({"--rigid"}, "MIN,MAX,SHEAR", "limits of black with --lut linear", "1,1,0")
        .option({"--soft"}, "MIN,MAX,SHEAR", "limits of white with --lut linear", "0.6,1.8,0.6")
        .option({"--relax"}, "N",
                "elastic relaxation sweeps (Gibson 1997) after each frame's solve, the grabbed "
                "element held",
                "0")
        .option({"--release"}, "N",
                "frames after the drag with the grab released, each running --relax sweeps "
                "(needs --relax >= 1): the image moves back toward its rest shape",
                "0")
        .option({"--cell"}, "N", "pixels per element along each axis (N x N blocks, mean gray)",
                "1")
        .option({"--margin"}, "PX", "border around the image in the output frames", "0")
        .option({"--background"}, "GRAY", "output value where no cell lands", "64")
        .flag({"--mark"}, "mark violated links and the grab also without --compare (colour)")
        .option({"--threads"}, "N", "worker threads, 0 = all cores (1 for one-core timings)", "0")
        .option({"-o", "--output"}, "DIR", "output folder")
        .option({"--make-demo"}, "PATH",
                "write the demonstration image (black strands in soft surroundings) to PATH and "
                "exit")
        .option({"--size"}, "WxH", "size of the --make-demo image", "200x200")
        .flag({"--quiet"}, "print nothing but errors");
}

constexpr const char* kEpilog =
    "Each frame moves the grabbed element to its next point on the path (the sponsor),\n"
    "solves ChainMail from the previous frame's state, then runs --relax sweeps. Link\n"
    "limits are the average of both elements' limits (core/Material.h). A link is\n"
    "violated when an offset lies outside its hard limits by more than 1e-4 lattice\n"
    "units. Relaxation moves offsets toward their equilibrium intervals without\n"
    "enforcing the hard limits, so with --relax even enhanced frames may show some.\n"
    "report.json is a JSON array with one object per mode (two with --compare,\n"
    "classic first): {\"mode\", ..., \"frames\": [{\"frame\", \"moved\",\n"
    "\"violated_links\", \"ms\", ...}]}; ms is the wall time of the ChainMail solve,\n"
    "cpu_ms its process CPU time (the one-core time with --threads 1).\n\n"
    "examples:\n"
    "  vitreo deform2d scenes/images/hair_demo.png --grab 95,110 --to 155,110 \\\n"
    "      --compare --margin 20 -o out/deform2d\n"
    "  vitreo deform2d photo.jpg --cell 2 --grab 300,200 --path '340,180;380,200' \\\n"
    "      --to 400,260 --lut my.lut --relax 5 --release 20 -o out/photo\n"
    "a --lut file (linear between rows, so these 3 rows make gray 0..64 rigid):\n"
    "  # gray  min  max  shear\n"
    "  0       1    1    0\n"
    "  64      1    1    0\n"
    "  255     0.6  1.8  0.6";

int writeDemoImage(const ArgParser& p) {
    const auto [w, h] = ArgParser::toSize(p.get("--size"), "--size");
    const fs::path out = p.get("--make-demo");
    if (out.has_parent_path()) prepareOutputFolder(out.parent_path());
    writeImageFile(out, makeDemoImage(w, h));
    if (!p.has("--quiet"))
        std::cerr << "vitreo deform2d: wrote the " << w << "x" << h << " demo image "
                  << out.string() << "\n";
    return 0;
}

// Everything of the command line but the image, checked.
struct Deform2dOptions {
    fs::path imageFile, outDir;
    Deform2dSettings settings;
    GrayMaterials materials;
    std::string lutFile;  // with --lut FILE
    std::string modeName;
    int frames = 0, threads = 0;
    bool compare = false, quiet = false;
    std::vector<ImagePoint> polyline;
};

// The frame counts, relaxation, lattice and output numbers.
void readNumbers(const ArgParser& p, Deform2dOptions& o) {
    Deform2dSettings& s = o.settings;
    o.frames = int(p.getInt("--frames", 1, 100000));
    s.relaxSweeps = int(p.getInt("--relax", 0, 10000));
    s.releaseFrames = int(p.getInt("--release", 0, 100000));
    if (s.releaseFrames > 0 && s.relaxSweeps == 0)
        throw UsageError("--release " + p.get("--release") +
                         ": needs --relax N >= 1 sweeps per frame");
    s.cell = int(p.getInt("--cell", 1, 4096));
    s.margin = int(p.getInt("--margin", 0, 4096));
    s.background = int(p.getInt("--background", 0, 255));
    o.threads = int(p.getInt("--threads", 0, 1024));
}

// The propagation order(s) and the gray -> material table.
void readModel(const ArgParser& p, Deform2dOptions& o) {
    o.compare = p.has("--compare");
    if (o.compare && p.has("--mode"))
        throw UsageError("--compare runs both classic and enhanced; drop --mode");
    o.modeName = p.get("--mode");
    const core::Order order = parseMode(o.modeName);
    if (o.compare)
        o.settings.modes = {{"classic", core::Order::Classic}, {"enhanced", core::Order::Enhanced}};
    else
        o.settings.modes = {{o.modeName, order}};
    o.materials.linear = p.get("--lut") == "linear";
    if (!o.materials.linear && (p.has("--rigid") || p.has("--soft")))
        throw UsageError("--rigid / --soft set the linear table; a --lut file sets its own");
    if (!o.materials.linear) o.lutFile = p.get("--lut");
    o.materials.rigid = parseLimits(p, "--rigid");
    o.materials.soft = parseLimits(p, "--soft");
}

Deform2dOptions readOptions(const ArgParser& p) {
    if (!p.has("IMAGE")) throw UsageError("vitreo deform2d: missing IMAGE");
    if (!p.has("-o")) throw UsageError("vitreo deform2d: missing -o DIR");
    if (!p.has("--grab")) throw UsageError("vitreo deform2d: missing --grab X,Y");
    if (!p.has("--to") && !p.has("--path"))
        throw UsageError("vitreo deform2d: missing --to X,Y (or --path)");
    Deform2dOptions o;
    readNumbers(p, o);
    readModel(p, o);
    o.settings.grab = parsePoint(p.get("--grab"), "--grab");
    o.polyline = {o.settings.grab};
    if (p.has("--path"))
        for (const ImagePoint& q : parsePath(p.get("--path"))) o.polyline.push_back(q);
    if (p.has("--to")) o.polyline.push_back(parsePoint(p.get("--to"), "--to"));
    o.settings.mark = o.compare || p.has("--mark");
    o.imageFile = p.get("IMAGE");
    o.outDir = p.get("-o");
    o.quiet = p.has("--quiet");
    return o;
}

// The checks that need the image: the grab inside it, the lattice not too large.
void checkImage(const ArgParser& p, const Deform2dOptions& o, const cv::Mat& gray) {
    const int width = gray.cols, height = gray.rows, cell = o.settings.cell;
    const ImagePoint& grab = o.settings.grab;
    if (!(grab[0] >= 0 && grab[0] <= width - 1 && grab[1] >= 0 && grab[1] <= height - 1)) {
        std::ostringstream msg;
        msg << "--grab " << p.get("--grab") << ": outside the " << width << "x" << height
            << " image " << o.imageFile.string() << " (x in [0, " << width - 1 << "], y in [0, "
            << height - 1 << "])";
        throw UsageError(msg.str());
    }
    const int cols = (width + cell - 1) / cell, rows = (height + cell - 1) / cell;
    if (size_t(cols) * size_t(rows) > kMaxDeform2dElements)
        throw UsageError(o.imageFile.string() + " is " + std::to_string(width) + "x" +
                         std::to_string(height) + ": more than " +
                         std::to_string(kMaxDeform2dElements) + " elements; use a larger --cell");
}

// Runs the frames, writing each; returns how many were written (fewer when interrupted).
int writeFrames(Deform2d& demo, const fs::path& outDir, bool quiet) {
    Progress progress("deform2d", demo.frameCount(), quiet);
    int written = 0;
    for (int f = 0; f < demo.frameCount() && !interrupted(); ++f) {
        const cv::Mat frame = demo.step(f);
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", f);
        writeImageFile(outDir / name, frame);
        ++written;
        const Deform2dRunStatus last = demo.status().back();
        char detail[96];
        std::snprintf(detail, sizeof detail, "%s %.1f ms, %zu violated", last.mode.c_str(),
                      last.lastMs, last.violated);
        progress.step(f + 1, detail);
    }
    progress.finish();
    return written;
}

}  // namespace

int runDeform2d(const Args& args) {
    ArgParser p(
        "vitreo deform2d",
        "The paper's 2D demonstration (Schill et al. 1999, Fig. 6): a gray image becomes a\n"
        "ChainMail lattice, one element per pixel (or per --cell block), its material set by\n"
        "the gray value (black rigid, white soft). The element at --grab is dragged along the\n"
        "path to --to over --frames frames; each frame is the image warped by the deformed\n"
        "lattice, written as DIR/frame_0000.png ..., with DIR/report.json (per mode: for every\n"
        "frame the elements moved, the violated links and the ChainMail time in ms).");
    declareOptions(p);
    p.epilog(kEpilog);
    if (!p.parse(args)) return 0;
    if (p.has("--make-demo")) return writeDemoImage(p);

    // Everything is checked before the output folder is touched.
    Deform2dOptions o = readOptions(p);
    std::optional<tbb::global_control> threadLimit;
    if (o.threads > 0) threadLimit.emplace(tbb::global_control::max_allowed_parallelism, o.threads);
    cv::Mat gray = readGray(o.imageFile);
    checkImage(p, o, gray);
    if (!o.materials.linear) o.materials.lut = readLut(o.lutFile);
    core::Lattice lattice = latticeFromGray(gray, o.settings.cell, o.materials);
    const std::size_t elements = lattice.size();
    o.settings.drag = sampleDrag(o.polyline, o.frames);
    const int width = gray.cols, height = gray.rows;
    Deform2d demo(std::move(gray), std::move(lattice), o.settings);

    prepareOutputFolder(o.outDir);
    removeStaleTemporaries(o.outDir);
    installInterruptHandler();
    if (!o.quiet)
        std::cerr << "vitreo deform2d: " << o.imageFile.string() << " (" << width << "x" << height
                  << ", " << elements << " elements) "
                  << (o.compare ? "classic vs enhanced" : o.modeName) << ", " << o.frames << " + "
                  << o.settings.releaseFrames << " frames -> " << o.outDir.string() << "/\n";

    const int written = writeFrames(demo, o.outDir, o.quiet);
    writeTextAtomically(o.outDir / "report.json", demo.report(o.imageFile.string()).dump(2) + "\n");
    if (interrupted()) {
        std::cerr << "vitreo deform2d: interrupted after " << written
                  << " frames; report.json covers them\n";
        return 130;
    }
    if (!o.quiet) {
        std::cerr << "vitreo deform2d: wrote " << written << " frames to " << o.outDir.string()
                  << "/";
        for (const Deform2dRunStatus& run : demo.status())
            std::fprintf(stderr, "; %s: median %.2f ms/frame, at most %llu violated links",
                         run.mode.c_str(), run.medianMs,
                         static_cast<unsigned long long>(run.violatedMax));
        std::cerr << "\n";
    }
    return 0;
}

}  // namespace vitreo
