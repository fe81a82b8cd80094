#include "tools/studies/Deform2d.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <span>
#include <utility>

#include "core/Material.h"
#include "core/Relaxation.h"
#include "tools/common/Timing.h"

namespace vitreo {

namespace {

constexpr float kLinkTolerance = 1e-4f;  // voxels; core::checkLinks' default
constexpr float kRelaxStep = 0.5f;       // strictly decreasing energy (core/Relaxation.h)
const cv::Scalar kRed(0, 0, 255), kGreen(0, 200, 0);

// The mean gray (0..1) of each cell x cell block, row-major.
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

// CPU time of the whole process (all threads), ms: with one thread the ChainMail time on one
// core, unaffected by other processes competing for it.
double cpuMs() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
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

}  // namespace

// One simulated mode (classic or enhanced) with its own lattice.
struct Deform2d::Run {
    std::string mode;
    core::Lattice lattice;
    core::ChainMailSolver solver;
    nlohmann::json frames = nlohmann::json::array();
    std::vector<double> solveMs, solveCpuMs;
    uint64_t violatedMax = 0;
    cv::Mat warped;
    std::vector<std::pair<uint32_t, uint32_t>> violated;
};

core::Lattice latticeFromGray(const cv::Mat& gray, int cell, const GrayMaterials& materials) {
    const int cols = (gray.cols + cell - 1) / cell, rows = (gray.rows + cell - 1) / cell;
    const std::vector<float> values = blockMeans(gray, cell, cols, rows);
    if (materials.linear)
        return core::Lattice::fromImage(
            values, cols, rows,
            core::MaterialTable::linearRamp(materialOf(materials.rigid), materialOf(materials.soft),
                                            256));
    return latticeFromTable(values, cols, rows, tableFromLut(materials.lut));
}

std::vector<ImagePoint> sampleDrag(const std::vector<ImagePoint>& polyline, int frames) {
    std::vector<double> length{0};
    for (size_t k = 1; k < polyline.size(); ++k)
        length.push_back(length.back() + std::hypot(double(polyline[k][0]) - polyline[k - 1][0],
                                                    double(polyline[k][1]) - polyline[k - 1][1]));
    std::vector<ImagePoint> out;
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
        const ImagePoint& a = polyline[seg - 1];
        const ImagePoint& b = polyline[seg];
        out.push_back({float(a[0] + t * (b[0] - a[0])), float(a[1] + t * (b[1] - a[1]))});
    }
    if (!out.empty()) out.back() = polyline.back();  // end exactly where asked
    return out;
}

Deform2d::Deform2d(cv::Mat gray, core::Lattice lattice, Deform2dSettings settings)
    : mGray(std::move(gray)),
      mSettings(std::move(settings)),
      mMap(lattice, mGray.cols, mGray.rows, mSettings.cell) {
    mGrabI = int(std::lround(mSettings.grab[0])) / mSettings.cell;
    mGrabJ = int(std::lround(mSettings.grab[1])) / mSettings.cell;
    mGrabbed = mMap.element(mGrabI, mGrabJ);
    for (const auto& [name, order] : mSettings.modes) {
        auto run = std::make_unique<Run>();
        run->mode = name;
        run->lattice = lattice;
        core::SolveOptions options;
        options.order = order;
        run->solver.setOptions(options);
        mRuns.push_back(std::move(run));
    }
}

Deform2d::~Deform2d() = default;

int Deform2d::frameCount() const {
    return int(mSettings.drag.size()) + mSettings.releaseFrames;
}

void Deform2d::advance(Run& run, int f) {
    const bool dragging = f < int(mSettings.drag.size());
    const ImagePoint& grab = mSettings.grab;
    nlohmann::json entry{{"frame", f}, {"phase", dragging ? "drag" : "release"}};
    double ms = 0, cpu = 0, relaxMs = 0;
    uint64_t moved = 0;
    if (dragging) {
        // The sponsor: the grabbed element, moved as far as the drag has come.
        const ImagePoint& to = mSettings.drag[std::size_t(f)];
        const ImagePoint rest = mMap.restImagePosition(mGrabI, mGrabJ);
        const ImagePoint target{rest[0] + to[0] - grab[0], rest[1] + to[1] - grab[1]};
        const core::Sponsor sponsor{mGrabbed, mMap.latticePosition(mGrabI, mGrabJ, target)};
        const auto t0 = SteadyClock::now();
        const double c0 = cpuMs();
        moved = run.solver.solve(run.lattice, {&sponsor, 1}).elementsTouched;
        ms = msSince(t0);
        cpu = cpuMs() - c0;
        entry["target"] = {to[0], to[1]};
    }
    if (mSettings.relaxSweeps > 0) {
        const auto t0 = SteadyClock::now();
        core::RelaxOptions options;
        options.iterations = mSettings.relaxSweeps;
        options.step = kRelaxStep;
        const std::array<uint32_t, 1> held{mGrabbed};
        core::relax(run.lattice, options,
                    dragging ? std::span<const uint32_t>(held) : std::span<const uint32_t>());
        relaxMs = msSince(t0);
    }
    const core::LinkCheck check = core::checkLinks(run.lattice, kLinkTolerance);
    run.violated = violatedLinks(run.lattice, kLinkTolerance);
    const auto t0 = SteadyClock::now();
    const double c0 = cpuMs();
    const int margin = mSettings.margin;
    const cv::Size canvas(mGray.cols + 2 * margin, mGray.rows + 2 * margin);
    run.warped = cv::Mat(canvas, CV_8UC1, cv::Scalar(mSettings.background));
    warpImage(mGray, mMap.mesh(run.lattice, {float(margin), float(margin)}), run.warped);
    const double warpMs = msSince(t0), warpCpuMs = cpuMs() - c0;
    entry["moved"] = moved;
    entry["violated_links"] = run.violated.size();
    entry["max_excess"] = std::max(0.0f, check.maxExcess);
    entry["ms"] = ms;
    entry["cpu_ms"] = cpu;
    entry["relax_ms"] = relaxMs;
    entry["warp_ms"] = warpMs;
    entry["warp_cpu_ms"] = warpCpuMs;
    entry["energy"] = core::elasticEnergy(run.lattice);
    const auto [meanDisp, shapeDisp] = meanDisplacement(run.lattice, mSettings.cell);
    entry["mean_displacement"] = meanDisp;
    entry["shape_displacement"] = shapeDisp;
    run.frames.push_back(std::move(entry));
    if (dragging) {
        run.solveMs.push_back(ms);
        run.solveCpuMs.push_back(cpu);
    }
    run.violatedMax = std::max<uint64_t>(run.violatedMax, run.violated.size());
}

// The warped gray image as colour, with the violated links in red and the grabbed element as a
// green ring.
cv::Mat Deform2d::markedPanel(const Run& run, bool showGrab) const {
    cv::Mat panel;
    cv::cvtColor(run.warped, panel, cv::COLOR_GRAY2BGR);
    constexpr int kShift = 4;  // sub-pixel line end points, 1/16 pixel
    const float margin = float(mSettings.margin);
    const auto fixed = [&](const ImagePoint& p) {
        return cv::Point(int(std::lround((p[0] + margin) * 16)),
                         int(std::lround((p[1] + margin) * 16)));
    };
    if (!run.violated.empty()) {
        // Half-transparent, so the torn image stays visible under the marks.
        cv::Mat marks = panel.clone();
        for (const auto& [a, b] : run.violated)
            cv::line(marks, fixed(mMap.imagePosition(run.lattice, a)),
                     fixed(mMap.imagePosition(run.lattice, b)), kRed, 1, cv::LINE_8, kShift);
        cv::addWeighted(marks, 0.6, panel, 0.4, 0.0, panel);
    }
    if (showGrab)
        cv::circle(panel, fixed(mMap.imagePosition(run.lattice, mGrabbed)), 4 * 16, kGreen, 1,
                   cv::LINE_AA, kShift);
    return panel;
}

cv::Mat Deform2d::step(int f) {
    for (auto& run : mRuns) advance(*run, f);
    const bool dragging = f < int(mSettings.drag.size());
    if (mRuns.size() == 1)
        return mSettings.mark ? markedPanel(*mRuns[0], dragging) : mRuns[0]->warped;
    // A strip with the labels, then the modes side by side with a gap between them.
    constexpr int kHeader = 20, kGap = 8;
    const cv::Size canvas = mRuns[0]->warped.size();
    const int n = int(mRuns.size());
    cv::Mat frame(canvas.height + kHeader, n * canvas.width + (n - 1) * kGap, CV_8UC3,
                  cv::Scalar(32, 32, 32));
    for (size_t r = 0; r < mRuns.size(); ++r) {
        const Run& run = *mRuns[r];
        const int x = int(r) * (canvas.width + kGap);
        markedPanel(run, dragging).copyTo(frame(cv::Rect(x, kHeader, canvas.width, canvas.height)));
        const std::string label =
            run.mode + ": " + std::to_string(run.violated.size()) + " violated";
        cv::putText(frame, label, {x + 3, kHeader - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                    run.violated.empty() ? cv::Scalar(230, 230, 230) : kRed, 1, cv::LINE_AA);
    }
    return frame;
}

std::vector<Deform2dRunStatus> Deform2d::status() const {
    std::vector<Deform2dRunStatus> out;
    for (const auto& run : mRuns) {
        Deform2dRunStatus s;
        s.mode = run->mode;
        s.lastMs = run->frames.empty() ? 0.0 : run->frames.back()["ms"].get<double>();
        s.violated = run->violated.size();
        s.medianMs = median(run->solveMs);
        s.violatedMax = run->violatedMax;
        out.push_back(s);
    }
    return out;
}

nlohmann::json Deform2d::report(const std::string& imageName) const {
    nlohmann::json report = nlohmann::json::array();
    for (const auto& run : mRuns) {
        report.push_back({{"mode", run->mode},
                          {"image", imageName},
                          {"width", mGray.cols},
                          {"height", mGray.rows},
                          {"cell", mSettings.cell},
                          {"elements", run->lattice.size()},
                          {"grab", {mSettings.grab[0], mSettings.grab[1]}},
                          {"relax", mSettings.relaxSweeps},
                          {"ms_median", median(run->solveMs)},
                          {"cpu_ms_median", median(run->solveCpuMs)},
                          {"violated_links_max", run->violatedMax},
                          {"frames", run->frames}});
    }
    return report;
}

}  // namespace vitreo
