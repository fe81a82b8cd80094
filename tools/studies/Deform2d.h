// The seed paper's 2D demonstration (Schill, Gibson, Bender, Maenner 1999, section 4 and
// Fig. 6), behind `vitreo deform2d`. A gray image becomes a 2D ChainMail lattice whose gray
// values set the material (MaterialLut.h); one element is grabbed and dragged along a path, and
// each frame is the image warped by the deformed lattice (ImageWarp.h). Gibson's classic order
// (first moved, first processed) can run beside the enhanced one (largest violation first),
// with the links the classic order leaves violated marked: the tears the paper reports for
// inhomogeneous material.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/ChainMail.h"
#include "core/Lattice.h"
#include "tools/studies/ImageWarp.h"
#include "tools/studies/MaterialLut.h"

namespace vitreo {

/// Image pixel coordinates, pixel centres at integers.
using ImagePoint = std::array<float, 2>;

/// The most elements a lattice of the demonstration may have.
constexpr std::size_t kMaxDeform2dElements = std::size_t{1} << 24;

/// How gray levels become materials: linear between `rigid` (black) and `soft` (white), or the
/// rows of a lookup-table file.
struct GrayMaterials {
    bool linear = true;
    MaterialLimits rigid{1, 1, 0}, soft{0.6f, 1.8f, 0.6f};
    std::vector<LutRow> lut;
};

/// The lattice of a gray image (CV_8UC1): one element per pixel, or per `cell` x `cell` block
/// (mean gray), its material from the gray level.
core::Lattice latticeFromGray(const cv::Mat& gray, int cell, const GrayMaterials& materials);

/// The targets of a drag along `polyline` in `frames` frames: frame k at arc length (k + 1) /
/// frames of its length, the last exactly at its end.
std::vector<ImagePoint> sampleDrag(const std::vector<ImagePoint>& polyline, int frames);

struct Deform2dSettings {
    /// One run per mode, in this order, each with its own copy of the lattice; two or more are
    /// drawn side by side with their labels.
    std::vector<std::pair<std::string, core::Order>> modes;
    int cell = 1;
    ImagePoint grab{0, 0};         // the grabbed pixel
    std::vector<ImagePoint> drag;  // its target in each drag frame (sampleDrag)
    int releaseFrames = 0;         // frames after the drag with the grab released
    int relaxSweeps = 0;           // elastic relaxation sweeps after each frame's solve
    int margin = 0, background = 64;
    bool mark = false;  // colour frames: violated links in red, the grab as a green ring
};

/// Where a run stands after the latest frame.
struct Deform2dRunStatus {
    std::string mode;
    double lastMs = 0;         // wall time of the latest ChainMail solve
    std::size_t violated = 0;  // links violated now
    double medianMs = 0;       // median wall time of the solves so far
    std::uint64_t violatedMax = 0;
};

/// The demonstration's runs over the frames.
class Deform2d {
public:
    /// `gray`: the image (CV_8UC1) the lattice was built from (latticeFromGray).
    Deform2d(cv::Mat gray, core::Lattice lattice, Deform2dSettings settings);
    ~Deform2d();
    Deform2d(const Deform2d&) = delete;
    Deform2d& operator=(const Deform2d&) = delete;

    /// Drag frames and release frames.
    int frameCount() const;
    /// Runs frame `f` (0, 1, ... in order) in every mode and returns its image: the warped gray
    /// image, or in colour with the marks (`mark`, or several modes side by side under a strip
    /// of labels).
    cv::Mat step(int f);
    std::vector<Deform2dRunStatus> status() const;
    /// report.json: per mode, the settings and, for every frame run, the elements moved, the
    /// violated links and the times. `imageName` names the input image.
    nlohmann::json report(const std::string& imageName) const;

private:
    struct Run;
    void advance(Run& run, int f);
    cv::Mat markedPanel(const Run& run, bool showGrab) const;

    cv::Mat mGray;
    Deform2dSettings mSettings;
    ImageLatticeMap mMap;
    int mGrabI = 0, mGrabJ = 0;
    std::uint32_t mGrabbed = 0;
    std::vector<std::unique_ptr<Run>> mRuns;
};

}  // namespace vitreo
