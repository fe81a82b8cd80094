#include "tools/imaging/VideoFile.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>

#include "core/Error.h"
#include "tools/common/FileExtension.h"
#include "tools/common/StderrCapture.h"
#include "tools/imaging/ImageFile.h"
#include "tools/imaging/impl/VideoEncoder.h"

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
    std::unique_ptr<impl::VideoEncoder> writer;
    bool finished = false;
};

namespace {

// OPENCV_FFMPEG_WRITER_OPTIONS is read when a writer opens: one writer opens at a time.
std::mutex gOpenMutex;

// The encoder module, loaded once (and kept: FFmpeg's libraries stay for the process). It is
// looked for in the build's and an installation's layout, bin/../lib/, then beside the
// program, then where the dynamic linker looks.
impl::OpenVideoEncoder videoEncoderEntry(const fs::path& forFile) {
    static impl::OpenVideoEncoder entry = nullptr;
    static std::string failure;
    static std::once_flag once;
    std::call_once(once, [] {
        std::error_code ec;
        const fs::path exeDir = fs::read_symlink("/proc/self/exe", ec).parent_path();
        void* module = nullptr;
        for (const fs::path& candidate :
             {exeDir / ".." / "lib" / impl::kVideoModuleName, exeDir / impl::kVideoModuleName,
              fs::path(impl::kVideoModuleName)}) {
            if ((module = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL))) break;
            if (failure.empty()) failure = dlerror();
        }
        if (!module) return;
        entry =
            reinterpret_cast<impl::OpenVideoEncoder>(dlsym(module, impl::kOpenVideoEncoderSymbol));
        if (!entry) failure = dlerror();
    });
    if (!entry)
        throw IoError(forFile.string() + ": cannot load the video encoder module " +
                      impl::kVideoModuleName + " (" + failure + ")");
    return entry;
}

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
    const impl::OpenVideoEncoder openEncoder = videoEncoderEntry(path);
    std::lock_guard lock(gOpenMutex);
    const char* userOptions = std::getenv("OPENCV_FFMPEG_WRITER_OPTIONS");
    const std::string saved = userOptions ? userOptions : "";
    if (!userOptions) setenv("OPENCV_FFMPEG_WRITER_OPTIONS", codec.options.c_str(), 1);
    // OpenCV warns on stderr about the tag it then maps itself; FFmpeg's own complaints become
    // part of the error.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    std::string said;
    try {
        s.writer.reset(withStderrCaptured(
            [&] {
                const std::string& f = codec.fourcc;
                const int fourcc = f[0] | (f[1] << 8) | (f[2] << 16) | (f[3] << 24);
                return openEncoder(s.tmp.c_str(), fourcc, fps, size.width, size.height);
            },
            "the video encoder"));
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
    if (!s.writer) {
        std::error_code ec;
        fs::remove(s.tmp, ec);
        throw IoError(path.string() + ": cannot open the " + codec.fourcc + " video encoder" +
                      (said.empty() ? "" : ": " + said));
    }
}

VideoFile::~VideoFile() {
    if (mState->finished) return;
    if (mState->writer) mState->writer->release();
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
    s.writer->write(bgr);
}

void VideoFile::finish() {
    State& s = *mState;
    s.writer->release();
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
