// `vitreo deform2d`: the paper's 2D demonstration (Schill et al. 1999, section 4 and Fig. 6).
// A gray image becomes a 2D ChainMail lattice whose gray values set the material through a
// lookup table (black rigid, white soft); one element is grabbed and dragged along a path, and
// each frame is the image warped by the deformed lattice. --compare runs Gibson's classic order
// (first moved, first processed) beside the enhanced one (largest violation first) and marks
// the links the classic order leaves violated: the tears the paper reports for inhomogeneous
// material.
#include <tbb/global_control.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "core/ChainMail.h"
#include "core/Error.h"
#include "core/Lattice.h"
#include "core/Material.h"
#include "core/Relaxation.h"
#include "tools/AtomicFile.h"
#include "tools/Cli.h"
#include "tools/Commands.h"
#include "tools/Error.h"
#include "tools/ImageWarp.h"
#include "tools/Progress.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

using Point = std::array<float, 2>;  // image pixel coordinates, pixel centres at integers

constexpr size_t kMaxElements = size_t{1} << 24;
constexpr float kLinkTolerance = 1e-4f;  // voxels; core::checkLinks' default
constexpr float kRelaxStep = 0.5f;       // strictly decreasing energy (core/Relaxation.h)

// ---- Materials: gray value -> ChainMail limits.

struct Limits {
    float minDist, maxDist, maxShear;
};

core::Material materialOf(const Limits& l) {
    return core::Material::isotropic(l.minDist, l.maxDist, l.maxShear);
}

Limits parseLimits(const ArgParser& p, const std::string& name) {
    const std::string text = p.get(name);
    const std::vector<double> v = ArgParser::toDoubles(text, name, 3);
    const Limits l{float(v[0]), float(v[1]), float(v[2])};
    try {
        materialOf(l).validate();
    } catch (const core::ValueError& e) {
        throw UsageError(name + " " + text + ": " + e.what() +
                         " (need 0 <= MIN <= 1 <= MAX and SHEAR >= 0)");
    }
    return l;
}

struct LutRow {
    int gray;
    Limits limits;
};

// A --lut file: one row "GRAY MIN MAX SHEAR" per line (blanks or commas between the fields,
// '#' starts a comment), GRAY an integer 0..255 strictly increasing from row to row. Gray
// levels between two rows interpolate every limit linearly; below the first / above the last
// row they take that row's limits.
std::vector<LutRow> readLut(const fs::path& file) {
    std::ifstream in(file);
    if (!in) throw IoError(file.string() + ": cannot read the lookup table");
    std::vector<LutRow> rows;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const std::string where = file.string() + ":" + std::to_string(number) + ": ";
        if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream fields(line);
        std::vector<std::string> f;
        for (std::string s; fields >> s;) f.push_back(s);
        if (f.empty()) continue;
        if (f.size() != 4)
            throw InputError(where + "expected 4 fields GRAY MIN MAX SHEAR, got " +
                             std::to_string(f.size()));
        LutRow row{};
        std::array<double, 4> v{};
        for (size_t k = 0; k < 4; ++k) {
            try {
                v[k] = ArgParser::toDouble(f[k], "field", -1e30, 1e30);
            } catch (const UsageError&) {
                throw InputError(where + "field " + std::to_string(k + 1) + " '" + f[k] +
                                 "' is not a finite number");
            }
        }
        if (v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > 255)
            throw InputError(where + "GRAY must be an integer in [0, 255], got " + f[0]);
        row.gray = int(v[0]);
        row.limits = {float(v[1]), float(v[2]), float(v[3])};
        if (!rows.empty() && row.gray <= rows.back().gray)
            throw InputError(where + "GRAY " + f[0] + " does not increase (previous row " +
                             std::to_string(rows.back().gray) + ")");
        try {
            materialOf(row.limits).validate();
        } catch (const core::ValueError& e) {
            throw InputError(where + e.what());
        }
        rows.push_back(row);
    }
    if (rows.empty()) throw InputError(file.string() + ": the lookup table has no rows");
    return rows;
}

// One material per gray level 0..255, interpolated between the rows.
core::MaterialTable tableFromLut(const std::vector<LutRow>& rows) {
    core::MaterialTable table;
    for (int g = 0; g < 256; ++g) {
        size_t k = 0;
        while (k + 1 < rows.size() && rows[k + 1].gray <= g) ++k;
        core::Material m = materialOf(rows[k].limits);
        if (g > rows[k].gray && k + 1 < rows.size()) {
            const float t = float(g - rows[k].gray) / float(rows[k + 1].gray - rows[k].gray);
            m = core::lerp(m, materialOf(rows[k + 1].limits), t);
        }
        table.add(m);
    }
    return table;
}

// ---- The lattice: one element per pixel, or per cell x cell block (mean gray).

std::vector<float> blockMeans(const cv::Mat& gray8, int cell, int cols, int rows) {
    std::vector<float> out(static_cast<size_t>(cols) * rows);
    for (int j = 0; j < rows; ++j) {
        for (int i = 0; i < cols; ++i) {
            double sum = 0;
            int count = 0;
            for (int y = j * cell; y < std::min((j + 1) * cell, gray8.rows); ++y) {
                const uint8_t* r = gray8.ptr<uint8_t>(y);
                for (int x = i * cell; x < std::min((i + 1) * cell, gray8.cols); ++x, ++count)
                    sum += r[x];
            }
            out[static_cast<size_t>(j) * cols + i] = float(sum / count / 255.0);
        }
    }
    return out;
}

// The lattice of a lookup-table file: the block layout of core::Lattice::fromImage (8x8 pixel
// blocks, one voxel thick; word x & 7, bit (y & 7) * 8), material index = gray level.
core::Lattice latticeFromTable(const std::vector<float>& gray, int cols, int rows,
                               core::MaterialTable table) {
    std::vector<core::VoxelBlock> blocks;
    std::vector<float> density;
    std::vector<uint16_t> material;
    for (int bx = 0; bx < cols; bx += 8) {
        for (int by = 0; by < rows; by += 8) {
            core::VoxelBlock block;
            block.origin = {bx, by, 0};
            for (int x = bx; x < std::min(bx + 8, cols); ++x) {
                for (int y = by; y < std::min(by + 8, rows); ++y) {
                    block.mask[x & 7] |= uint64_t{1} << ((y & 7) << 3);
                    const float v = gray[static_cast<size_t>(y) * cols + x];
                    density.push_back(v);
                    material.push_back(static_cast<uint16_t>(std::lround(v * 255.0f)));
                }
            }
            blocks.push_back(block);
        }
    }
    return core::Lattice::fromBlocks(std::move(blocks), std::move(density), std::move(material),
                                     std::move(table),
                                     {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
}

// ---- The demonstration image.

// A rigid structure in soft surroundings, like the hair at the left border of the paper's
// Fig. 6: five black strands near the left edge, a half-stiff gray inclusion, on a light soft
// background with a faint grid that shows the deformation. Scales with the size.
cv::Mat makeDemoImage(int width, int height) {
    cv::Mat img(height, width, CV_8UC1, cv::Scalar(238));
    const double s = std::min(width, height) / 200.0;
    const int spacing = std::max(4, int(std::lround(10 * s)));
    for (int x = spacing / 2; x < width; x += spacing)
        cv::line(img, {x, 0}, {x, height - 1}, cv::Scalar(212), 1);
    for (int y = spacing / 2; y < height; y += spacing)
        cv::line(img, {0, y}, {width - 1, y}, cv::Scalar(212), 1);
    const int thickness = std::max(1, int(std::lround(3 * s)));
    for (int k = 0; k < 5; ++k) {
        std::vector<cv::Point> strand;
        for (int y = -10; y <= height + 10; ++y) {
            const double x = (14 + 11 * k) * s +
                             7 * s * std::sin(2 * M_PI * y / (80 * s) + 1.3 * k) +
                             0.08 * k * (y - height / 2.0);
            strand.emplace_back(int(std::lround(x)), y);
        }
        cv::polylines(img, strand, false, cv::Scalar(0), thickness, cv::LINE_8);
    }
    cv::circle(img, {int(0.66 * width), int(0.28 * height)}, int(std::lround(16 * s)),
               cv::Scalar(110), cv::FILLED, cv::LINE_8);
    return img;
}

// ---- Output files.

void writeImageFile(const fs::path& path, const cv::Mat& image) {
    std::string ext = path.extension().string();
    if (ext.empty()) ext = ".png";
    std::vector<uchar> bytes;
    bool ok = false;
    try {
        ok = cv::imencode(ext, image, bytes);
    } catch (const cv::Exception&) {
        ok = false;
    }
    if (!ok) throw IoError(path.string() + ": cannot encode an image as '" + ext + "'");
    writeAtomically(path, [&](const fs::path& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        out.close();
        if (!out) throw IoError(path.string() + ": cannot write");
    });
}

cv::Mat readGray(const fs::path& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw IoError(file.string() + ": no such image file");
    std::ifstream in(file, std::ios::binary);
    std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
    if (!in && !in.eof()) throw IoError(file.string() + ": cannot read");
    cv::Mat gray;
    try {
        if (!bytes.empty()) gray = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
        gray.release();
    }
    if (gray.empty())
        throw IoError(file.string() + ": cannot read as an image (not a format OpenCV reads)");
    return gray;
}

// ---- Command-line values.

Point parsePoint(const std::string& text, const std::string& what) {
    const std::vector<double> v = ArgParser::toDoubles(text, what, 2);
    for (double c : v)
        if (std::fabs(c) > 1e6)
            throw UsageError(what + " " + text + ": coordinates beyond +-1e6 pixels");
    return {float(v[0]), float(v[1])};
}

std::vector<Point> parsePath(const std::string& text) {
    std::vector<Point> out;
    size_t start = 0;
    while (true) {
        const size_t semi = text.find(';', start);
        out.push_back(parsePoint(text.substr(start, semi - start), "--path"));
        if (semi == std::string::npos) break;
        start = semi + 1;
    }
    return out;
}

// Frame k of n on the polyline, at arc length (k + 1) / n of its length.
std::vector<Point> sampleDrag(const std::vector<Point>& polyline, int frames) {
    std::vector<double> length{0};
    for (size_t k = 1; k < polyline.size(); ++k)
        length.push_back(length.back() + std::hypot(double(polyline[k][0]) - polyline[k - 1][0],
                                                    double(polyline[k][1]) - polyline[k - 1][1]));
    std::vector<Point> out;
    size_t seg = 1;
    for (int f = 0; f < frames; ++f) {
        const double s = length.back() * (f + 1) / frames;
        while (seg + 1 < polyline.size() && length[seg] < s) ++seg;
        if (polyline.size() < 2 || length.back() == 0) {
            out.push_back(polyline.back());
            continue;
        }
        const double span = length[seg] - length[seg - 1];
        const double t = span > 0 ? std::clamp((s - length[seg - 1]) / span, 0.0, 1.0) : 1.0;
        const Point& a = polyline[seg - 1];
        const Point& b = polyline[seg];
        out.push_back({float(a[0] + t * (b[0] - a[0])), float(a[1] + t * (b[1] - a[1]))});
    }
    if (!out.empty()) out.back() = polyline.back();  // end exactly where asked
    return out;
}

// CPU time of the whole process (all threads), ms: with --threads 1 the ChainMail time on one
// core, unaffected by other processes competing for it.
double cpuMs() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// Mean displacement of the elements from rest, in pixels, and the same after removing the mean
// (a translation): the second measures how far the lattice is from its rest *shape*.
std::pair<double, double> meanDisplacement(const core::Lattice& lattice, int cell) {
    const size_t n = lattice.size();
    std::array<double, 2> mean{0, 0};
    std::vector<std::array<float, 2>> d(n);
    lattice.forEachElement([&](size_t e, const core::Coord3& r) {
        d[e] = {lattice.positions(0)[e] - float(r[0]), lattice.positions(1)[e] - float(r[1])};
        mean[0] += d[e][0];
        mean[1] += d[e][1];
    });
    mean = {mean[0] / double(n), mean[1] / double(n)};
    double all = 0, shape = 0;
    for (const auto& v : d) {
        all += std::hypot(v[0], v[1]);
        shape += std::hypot(v[0] - mean[0], v[1] - mean[1]);
    }
    return {cell * all / double(n), cell * shape / double(n)};
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// ---- One simulated mode (classic or enhanced) with its own lattice.

struct Run {
    std::string mode;
    core::Lattice lattice;
    core::ChainMailSolver solver;
    nlohmann::json frames = nlohmann::json::array();
    std::vector<double> solveMs, solveCpuMs;
    uint64_t violatedMax = 0;
    cv::Mat warped;
    std::vector<std::pair<uint32_t, uint32_t>> violated;
};

core::Order parseMode(const std::string& mode) {
    if (mode == "enhanced") return core::Order::Enhanced;
    if (mode == "heap") return core::Order::EnhancedHeap;
    if (mode == "classic") return core::Order::Classic;
    throw UsageError("--mode: expected enhanced, heap or classic, got '" + mode + "'");
}

const cv::Scalar kRed(0, 0, 255), kGreen(0, 200, 0);

// The warped gray image as colour, with the violated links in red and the grabbed element as a
// green ring.
cv::Mat markedPanel(const Run& run, const ImageLatticeMap& map, Point offset, uint32_t grabbed,
                    bool showGrab) {
    cv::Mat panel;
    cv::cvtColor(run.warped, panel, cv::COLOR_GRAY2BGR);
    constexpr int kShift = 4;  // sub-pixel line end points, 1/16 pixel
    const auto fixed = [&](const Point& p) {
        return cv::Point(int(std::lround((p[0] + offset[0]) * 16)),
                         int(std::lround((p[1] + offset[1]) * 16)));
    };
    if (!run.violated.empty()) {
        // Half-transparent, so the torn image stays visible under the marks.
        cv::Mat marks = panel.clone();
        for (const auto& [a, b] : run.violated)
            cv::line(marks, fixed(map.imagePosition(run.lattice, a)),
                     fixed(map.imagePosition(run.lattice, b)), kRed, 1, cv::LINE_8, kShift);
        cv::addWeighted(marks, 0.6, panel, 0.4, 0.0, panel);
    }
    if (showGrab)
        cv::circle(panel, fixed(map.imagePosition(run.lattice, grabbed)), 4 * 16, kGreen, 1,
                   cv::LINE_AA, kShift);
    return panel;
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
        .flag({"--quiet"}, "print nothing but errors")
        .epilog(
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
            "  255     0.6  1.8  0.6");
    if (!p.parse(args)) return 0;

    if (p.has("--make-demo")) {
        const auto [w, h] = ArgParser::toSize(p.get("--size"), "--size");
        const fs::path out = p.get("--make-demo");
        if (out.has_parent_path()) prepareOutputFolder(out.parent_path());
        writeImageFile(out, makeDemoImage(w, h));
        if (!p.has("--quiet"))
            std::cerr << "vitreo deform2d: wrote the " << w << "x" << h << " demo image "
                      << out.string() << "\n";
        return 0;
    }

    // Everything is checked before the output folder is touched.
    if (!p.has("IMAGE")) throw UsageError("vitreo deform2d: missing IMAGE");
    if (!p.has("-o")) throw UsageError("vitreo deform2d: missing -o DIR");
    if (!p.has("--grab")) throw UsageError("vitreo deform2d: missing --grab X,Y");
    if (!p.has("--to") && !p.has("--path"))
        throw UsageError("vitreo deform2d: missing --to X,Y (or --path)");
    const int frames = int(p.getInt("--frames", 1, 100000));
    const int relaxSweeps = int(p.getInt("--relax", 0, 10000));
    const int releaseFrames = int(p.getInt("--release", 0, 100000));
    if (releaseFrames > 0 && relaxSweeps == 0)
        throw UsageError("--release " + p.get("--release") +
                         ": needs --relax N >= 1 sweeps per frame");
    const int cell = int(p.getInt("--cell", 1, 4096));
    const int margin = int(p.getInt("--margin", 0, 4096));
    const int background = int(p.getInt("--background", 0, 255));
    const int threads = int(p.getInt("--threads", 0, 1024));
    const bool compare = p.has("--compare");
    if (compare && p.has("--mode"))
        throw UsageError("--compare runs both classic and enhanced; drop --mode");
    const core::Order order = parseMode(p.get("--mode"));
    const bool linear = p.get("--lut") == "linear";
    if (!linear && (p.has("--rigid") || p.has("--soft")))
        throw UsageError("--rigid / --soft set the linear table; a --lut file sets its own");
    const Limits rigid = parseLimits(p, "--rigid");
    const Limits soft = parseLimits(p, "--soft");
    const Point grab = parsePoint(p.get("--grab"), "--grab");
    std::vector<Point> polyline{grab};
    if (p.has("--path"))
        for (const Point& q : parsePath(p.get("--path"))) polyline.push_back(q);
    if (p.has("--to")) polyline.push_back(parsePoint(p.get("--to"), "--to"));
    const fs::path imageFile = p.get("IMAGE");
    const fs::path outDir = p.get("-o");
    const bool quiet = p.has("--quiet");

    std::optional<tbb::global_control> threadLimit;
    if (threads > 0) threadLimit.emplace(tbb::global_control::max_allowed_parallelism, threads);

    const cv::Mat gray = readGray(imageFile);
    const int width = gray.cols, height = gray.rows;
    if (!(grab[0] >= 0 && grab[0] <= width - 1 && grab[1] >= 0 && grab[1] <= height - 1)) {
        std::ostringstream msg;
        msg << "--grab " << p.get("--grab") << ": outside the " << width << "x" << height
            << " image " << imageFile.string() << " (x in [0, " << width - 1 << "], y in [0, "
            << height - 1 << "])";
        throw UsageError(msg.str());
    }
    const int cols = (width + cell - 1) / cell, rows = (height + cell - 1) / cell;
    if (size_t(cols) * size_t(rows) > kMaxElements)
        throw UsageError(imageFile.string() + " is " + std::to_string(width) + "x" +
                         std::to_string(height) + ": more than " + std::to_string(kMaxElements) +
                         " elements; use a larger --cell");
    const std::vector<float> values = blockMeans(gray, cell, cols, rows);
    core::Lattice lattice =
        linear ? core::Lattice::fromImage(
                     values, cols, rows,
                     core::MaterialTable::linearRamp(materialOf(rigid), materialOf(soft), 256))
               : latticeFromTable(values, cols, rows, tableFromLut(readLut(p.get("--lut"))));
    const ImageLatticeMap map(lattice, width, height, cell);
    const int gi = int(std::lround(grab[0])) / cell, gj = int(std::lround(grab[1])) / cell;
    const uint32_t grabbed = map.element(gi, gj);
    const std::vector<Point> drag = sampleDrag(polyline, frames);

    std::vector<std::unique_ptr<Run>> runs;
    const auto addRun = [&](core::Order o, const std::string& name) {
        auto run = std::make_unique<Run>();
        run->mode = name;
        run->lattice = lattice;
        core::SolveOptions options;
        options.order = o;
        run->solver.setOptions(options);
        runs.push_back(std::move(run));
    };
    if (compare) {
        addRun(core::Order::Classic, "classic");
        addRun(core::Order::Enhanced, "enhanced");
    } else {
        addRun(order, p.get("--mode"));
    }
    lattice = core::Lattice();  // each run holds its own copy

    prepareOutputFolder(outDir);
    removeStaleTemporaries(outDir);
    installInterruptHandler();
    if (!quiet)
        std::cerr << "vitreo deform2d: " << imageFile.string() << " (" << width << "x" << height
                  << ", " << cols * rows << " elements) "
                  << (compare ? "classic vs enhanced" : p.get("--mode")) << ", " << frames << " + "
                  << releaseFrames << " frames -> " << outDir.string() << "/\n";

    const Point offset{float(margin), float(margin)};
    const cv::Size canvas(width + 2 * margin, height + 2 * margin);
    const bool mark = compare || p.has("--mark");
    const int total = frames + releaseFrames;
    const std::array<uint32_t, 1> held{grabbed};
    Progress progress("deform2d", total, quiet);
    int written = 0;
    for (int f = 0; f < total && !interrupted(); ++f) {
        const bool dragging = f < frames;
        for (auto& run : runs) {
            nlohmann::json entry{{"frame", f}, {"phase", dragging ? "drag" : "release"}};
            double ms = 0, cpu = 0, relaxMs = 0;
            uint64_t moved = 0;
            if (dragging) {
                const Point target{map.restImagePosition(gi, gj)[0] + drag[f][0] - grab[0],
                                   map.restImagePosition(gi, gj)[1] + drag[f][1] - grab[1]};
                const core::Sponsor sponsor{grabbed, map.latticePosition(gi, gj, target)};
                const auto t0 = std::chrono::steady_clock::now();
                const double c0 = cpuMs();
                moved = run->solver.solve(run->lattice, {&sponsor, 1}).elementsTouched;
                ms = msSince(t0);
                cpu = cpuMs() - c0;
                entry["target"] = {drag[f][0], drag[f][1]};
            }
            if (relaxSweeps > 0) {
                const auto t0 = std::chrono::steady_clock::now();
                core::RelaxOptions options;
                options.iterations = relaxSweeps;
                options.step = kRelaxStep;
                core::relax(
                    run->lattice, options,
                    dragging ? std::span<const uint32_t>(held) : std::span<const uint32_t>());
                relaxMs = msSince(t0);
            }
            const core::LinkCheck check = core::checkLinks(run->lattice, kLinkTolerance);
            run->violated = violatedLinks(run->lattice, kLinkTolerance);
            const auto t0 = std::chrono::steady_clock::now();
            const double c0 = cpuMs();
            run->warped = cv::Mat(canvas, CV_8UC1, cv::Scalar(background));
            warpImage(gray, map.mesh(run->lattice, offset), run->warped);
            const double warpMs = msSince(t0), warpCpuMs = cpuMs() - c0;
            entry["moved"] = moved;
            entry["violated_links"] = run->violated.size();
            entry["max_excess"] = std::max(0.0f, check.maxExcess);
            entry["ms"] = ms;
            entry["cpu_ms"] = cpu;
            entry["relax_ms"] = relaxMs;
            entry["warp_ms"] = warpMs;
            entry["warp_cpu_ms"] = warpCpuMs;
            entry["energy"] = core::elasticEnergy(run->lattice);
            const auto [meanDisp, shapeDisp] = meanDisplacement(run->lattice, cell);
            entry["mean_displacement"] = meanDisp;
            entry["shape_displacement"] = shapeDisp;
            run->frames.push_back(std::move(entry));
            if (dragging) {
                run->solveMs.push_back(ms);
                run->solveCpuMs.push_back(cpu);
            }
            run->violatedMax = std::max<uint64_t>(run->violatedMax, run->violated.size());
        }

        cv::Mat frame;
        if (!compare && !mark) {
            frame = runs[0]->warped;
        } else if (!compare) {
            frame = markedPanel(*runs[0], map, offset, grabbed, dragging);
        } else {
            // Header with the labels, then classic | gap | enhanced.
            constexpr int kHeader = 20, kGap = 8;
            frame = cv::Mat(canvas.height + kHeader, 2 * canvas.width + kGap, CV_8UC3,
                            cv::Scalar(32, 32, 32));
            for (size_t r = 0; r < runs.size(); ++r) {
                const int x = int(r) * (canvas.width + kGap);
                markedPanel(*runs[r], map, offset, grabbed, dragging)
                    .copyTo(frame(cv::Rect(x, kHeader, canvas.width, canvas.height)));
                const std::string label =
                    runs[r]->mode + ": " + std::to_string(runs[r]->violated.size()) + " violated";
                cv::putText(frame, label, {x + 3, kHeader - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                            runs[r]->violated.empty() ? cv::Scalar(230, 230, 230) : kRed, 1,
                            cv::LINE_AA);
            }
        }
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", f);
        writeImageFile(outDir / name, frame);
        ++written;
        char detail[96];
        std::snprintf(detail, sizeof detail, "%s %.1f ms, %zu violated", runs.back()->mode.c_str(),
                      runs.back()->frames.back()["ms"].get<double>(), runs.back()->violated.size());
        progress.step(f + 1, detail);
    }
    progress.finish();

    nlohmann::json report = nlohmann::json::array();
    for (const auto& run : runs) {
        report.push_back({{"mode", run->mode},
                          {"image", imageFile.string()},
                          {"width", width},
                          {"height", height},
                          {"cell", cell},
                          {"elements", run->lattice.size()},
                          {"grab", {grab[0], grab[1]}},
                          {"relax", relaxSweeps},
                          {"ms_median", median(run->solveMs)},
                          {"cpu_ms_median", median(run->solveCpuMs)},
                          {"violated_links_max", run->violatedMax},
                          {"frames", run->frames}});
    }
    writeTextAtomically(outDir / "report.json", report.dump(2) + "\n");
    if (interrupted()) {
        std::cerr << "vitreo deform2d: interrupted after " << written
                  << " frames; report.json covers them\n";
        return 130;
    }
    if (!quiet) {
        std::cerr << "vitreo deform2d: wrote " << written << " frames to " << outDir.string()
                  << "/";
        for (const auto& run : runs)
            std::fprintf(stderr, "; %s: median %.2f ms/frame, at most %llu violated links",
                         run->mode.c_str(), median(run->solveMs),
                         static_cast<unsigned long long>(run->violatedMax));
        std::cerr << "\n";
    }
    return 0;
}

}  // namespace vitreo
