#include "tools/imaging/VideoFile.h"

#include <unistd.h>

#include <cstdlib>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/Error.h"
#include "tools/common/FileExtension.h"
#include "tools/common/StderrCapture.h"
#include "tools/imaging/ImageFile.h"

namespace vitreo {

namespace fs = std::filesystem;

VideoCodec videoCodecFor(const fs::path& path) {
    const std::string ext = lowerExtension(path);
    // x264's constant rate factor 18 is its "visually lossless" setting; VP9's constant quality
    // mode needs the target bit rate 0.
    if (ext == ".mp4" || ext == ".mkv") return {"avc1", "crf;18"};
    if (ext == ".webm") return {"VP90", "crf;24|b;0|cpu-used;4|row-mt;1"};
    throw InputError(path.string() + ": unsupported video format '" + ext +
                     "' (use .mp4, .mkv or .webm)");
}

struct VideoFile::State {
    fs::path target, tmp;
    cv::Size size;
    cv::VideoWriter writer;
    bool finished = false;
};

namespace {

// OPENCV_FFMPEG_WRITER_OPTIONS is read when a writer opens: one writer opens at a time.
std::mutex gOpenMutex;

}  // namespace

VideoFile::VideoFile(const fs::path& path, cv::Size size, double fps)
    : mState(std::make_unique<State>()) {
    const VideoCodec codec = videoCodecFor(path);
    State& s = *mState;
    s.target = path;
    // The extension stays last: FFmpeg chooses the container by it.
    s.tmp = path.parent_path() / ("." + path.stem().string() + ".tmp" + std::to_string(getpid()) +
                                  path.extension().string());
    s.size = size;
    std::lock_guard lock(gOpenMutex);
    const char* userOptions = std::getenv("OPENCV_FFMPEG_WRITER_OPTIONS");
    const std::string saved = userOptions ? userOptions : "";
    if (!userOptions) setenv("OPENCV_FFMPEG_WRITER_OPTIONS", codec.options.c_str(), 1);
    // OpenCV warns on stderr about the tag it then maps itself; FFmpeg's own complaints become
    // part of the error.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    bool opened = false;
    std::string said;
    try {
        opened = withStderrCaptured(
            [&] {
                const std::string& f = codec.fourcc;
                return s.writer.open(s.tmp.string(), cv::CAP_FFMPEG,
                                     cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]), fps, size,
                                     {cv::VIDEOWRITER_PROP_IS_COLOR, 1});
            },
            "the video encoder");
    } catch (const Error& e) {
        said = e.what();
    } catch (const cv::Exception& e) {
        said = e.what();
    }
    cv::utils::logging::setLogLevel(level);
    if (userOptions)
        setenv("OPENCV_FFMPEG_WRITER_OPTIONS", saved.c_str(), 1);
    else
        unsetenv("OPENCV_FFMPEG_WRITER_OPTIONS");
    if (!opened || !s.writer.isOpened()) {
        std::error_code ec;
        fs::remove(s.tmp, ec);
        throw IoError(path.string() + ": cannot open the " + codec.fourcc + " video encoder" +
                      (said.empty() ? "" : ": " + said));
    }
}

VideoFile::~VideoFile() {
    if (mState->finished) return;
    mState->writer.release();
    std::error_code ec;
    fs::remove(mState->tmp, ec);
}

void VideoFile::write(const cv::Mat& rgba) {
    State& s = *mState;
    if (rgba.size() != s.size || (rgba.type() != CV_8UC4 && rgba.type() != CV_32FC4))
        throw ValueError(s.target.string() + ": a frame of another size or type than the video's");
    const cv::Mat srgb = rgba.type() == CV_32FC4 ? linearToSrgb8(rgba) : rgba;
    cv::Mat bgr;
    cv::cvtColor(srgb, bgr, cv::COLOR_RGBA2BGR);
    s.writer.write(bgr);
}

void VideoFile::finish() {
    State& s = *mState;
    s.writer.release();
    std::error_code ec;
    if (fs::file_size(s.tmp, ec) == 0 || ec) {
        fs::remove(s.tmp, ec);
        throw IoError(s.target.string() + ": the video encoder wrote nothing");
    }
    fs::rename(s.tmp, s.target, ec);
    if (ec) {
        fs::remove(s.tmp, ec);
        throw IoError(s.target.string() + ": cannot write: " + ec.message());
    }
    s.finished = true;
}

}  // namespace vitreo
