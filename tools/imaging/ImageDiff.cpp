// Comparing image files and folders of frames: reading both sides, the metrics and verdict of
// each pair, the diff images, and matching frames by name.
#include "tools/imaging/ImageDiff.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <system_error>

#include "core/Error.h"
#include "tools/common/AtomicFile.h"
#include "tools/imaging/ImageFile.h"

namespace fs = std::filesystem;

namespace vitreo::diff {

namespace {

std::string quoted(const fs::path& p) {
    return "'" + p.string() + "'";
}

std::string shapeName(int channels) {
    switch (channels) {
        case 1:
            return "gray";
        case 2:
            return "gray+alpha";
        case 3:
            return "RGB";
        case 4:
            return "RGBA";
        default:
            return std::to_string(channels) + " channels";
    }
}

// The visible difference as a PNG: the FLIP map through magma, or the scaled |ref - test|.
std::vector<unsigned char> renderDiff(const Image& ref, const Image& test,
                                      const std::vector<float>& flipMap,
                                      const DiffOutputs& outputs) {
    const int w = ref.width, h = ref.height;
    if (outputs.style == DiffStyle::Flip) {
        cv::Mat u8(h, w, CV_8U);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                u8.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(
                    std::clamp(flipMap[static_cast<std::size_t>(y) * w + x], 0.0f, 1.0f) * 255));
        cv::Mat bgr, rgb;
        cv::applyColorMap(u8, bgr, cv::COLORMAP_MAGMA);
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        return encodePngBytes(rgb);
    }
    const int nc = ref.colourChannels();
    std::vector<std::uint8_t> values(static_cast<std::size_t>(w) * h * nc);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                const double d = std::abs(ref.at(x, y, c) - test.at(x, y, c)) * outputs.absScale;
                values[(static_cast<std::size_t>(y) * w + x) * nc + c] =
                    static_cast<std::uint8_t>(std::lround(std::clamp(d, 0.0, 1.0) * 255));
            }
    return encodePng(w, h, nc, values);
}

// Atomically, creating the folder first.
void writeDiffImage(const fs::path& file, std::span<const unsigned char> png) {
    if (file.has_parent_path()) prepareOutputFolder(file.parent_path());
    writeBytesAtomically(file, png);
}

bool isPng(const fs::directory_entry& e) {
    if (!e.is_regular_file()) return false;
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.') return false;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext == ".png";
}

std::set<std::string> listPngs(const fs::path& dir) {
    std::set<std::string> names;
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    if (ec) throw IoError("cannot list folder " + quoted(dir) + ": " + ec.message());
    for (; it != end; it.increment(ec)) {
        if (ec) throw IoError("cannot list folder " + quoted(dir) + ": " + ec.message());
        if (isPng(*it)) names.insert(it->path().filename().string());
    }
    return names;
}

// The frame present in only one of the folders.
FrameResult missingFrame(const std::string& name, bool inRef, const fs::path& ref,
                         const fs::path& test) {
    FrameResult f;
    f.name = name;
    (inRef ? f.reference : f.test) = (inRef ? ref : test) / name;
    f.verdict = Verdict::Fail;
    f.message = "frame " + name + " is missing in the " +
                (inRef ? "test folder " + quoted(test) : "reference folder " + quoted(ref));
    return f;
}

}  // namespace

Verdict DiffResult::verdict() const {
    Verdict worst = Verdict::Pass;
    for (const FrameResult& f : frames) worst = std::max(worst, f.verdict);
    return worst;
}

FrameResult compareFiles(const fs::path& ref, const fs::path& test, const Thresholds& thresholds,
                         const DiffOutputs& outputs) {
    FrameResult r;
    r.name = test.filename().string();
    r.reference = ref;
    r.test = test;
    Image a, b;
    try {
        a = readImage(ref);
        r.width = a.width, r.height = a.height, r.channels = a.channels, r.bitDepth = a.bitDepth;
        b = readImage(test);
    } catch (const IoError& e) {
        r.verdict = Verdict::Unreadable;
        r.message = e.what();
        return r;
    }
    if (a.width != b.width || a.height != b.height) {
        r.verdict = Verdict::Mismatch;
        r.message = "size mismatch: reference " + std::to_string(a.width) + "x" +
                    std::to_string(a.height) + ", test " + std::to_string(b.width) + "x" +
                    std::to_string(b.height);
        return r;
    }
    if (a.channels != b.channels) {
        r.verdict = Verdict::Mismatch;
        r.message = "channel mismatch: reference " + shapeName(a.channels) + ", test " +
                    shapeName(b.channels);
        return r;
    }
    std::vector<float> flipMap;
    r.metrics = compareImages(a, b, thresholds, &flipMap);
    r.verdict = judge(*r.metrics, thresholds);
    if (!outputs.diffImages.empty() || outputs.keepDiffPng) {
        std::vector<unsigned char> png = renderDiff(a, b, flipMap, outputs);
        if (!outputs.diffImages.empty()) {
            writeDiffImage(outputs.diffImages, png);
            r.diffImage = outputs.diffImages;
        }
        if (outputs.keepDiffPng) r.diffPng = std::move(png);
    }
    return r;
}

DiffResult compareFolders(const fs::path& ref, const fs::path& test, const Thresholds& thresholds,
                          const DiffOutputs& outputs) {
    DiffResult result;
    result.reference = ref;
    result.test = test;
    result.thresholds = thresholds;
    const std::set<std::string> refNames = listPngs(ref), testNames = listPngs(test);
    std::set<std::string> all = refNames;
    all.insert(testNames.begin(), testNames.end());
    const std::vector<std::string> names(all.begin(), all.end());
    if (!outputs.diffImages.empty()) prepareOutputFolder(outputs.diffImages);
    result.frames.resize(names.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, names.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              const std::string& name = names[i];
                              const bool inRef = refNames.count(name) != 0;
                              if (!inRef || !testNames.count(name)) {
                                  result.frames[i] = missingFrame(name, inRef, ref, test);
                                  continue;
                              }
                              DiffOutputs o = outputs;
                              if (!o.diffImages.empty()) o.diffImages /= name;
                              result.frames[i] =
                                  compareFiles(ref / name, test / name, thresholds, o);
                          }
                      });
    return result;
}

DiffResult comparePaths(const fs::path& ref, const fs::path& test, const Thresholds& thresholds,
                        const DiffOutputs& outputs) {
    std::error_code ec;
    const bool refDir = fs::is_directory(ref, ec), testDir = fs::is_directory(test, ec);
    if (refDir && testDir) return compareFolders(ref, test, thresholds, outputs);
    DiffResult result;
    result.reference = ref;
    result.test = test;
    result.thresholds = thresholds;
    const fs::path refFile = refDir ? ref / test.filename() : ref;
    const fs::path testFile = testDir ? test / ref.filename() : test;
    result.frames.push_back(compareFiles(refFile, testFile, thresholds, outputs));
    return result;
}

}  // namespace vitreo::diff
