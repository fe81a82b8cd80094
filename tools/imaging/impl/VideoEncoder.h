// The one seam between the program and OpenCV's video I/O, which links FFmpeg and, through it,
// more than two hundred libraries: loading them costs every process a tenth of a second at
// start-up, so they live in a module (libvitreo_video.so, VideoEncoderModule.cpp) that
// VideoFile.cpp loads when a command first writes a video.
#pragma once

#include <opencv2/core.hpp>

namespace vitreo::impl {

class VideoEncoder {
public:
    virtual ~VideoEncoder() = default;
    /// Appends an 8-bit BGR frame of the size the encoder was opened for.
    virtual void write(const cv::Mat& bgr) = 0;
    /// Flushes and closes the file.
    virtual void release() = 0;
};

/// The module's entry point, `vitreo_open_video_encoder`: an encoder for `path` through
/// FFmpeg with the four-character `fourcc`, or nullptr when FFmpeg cannot open it. May throw
/// cv::Exception.
using OpenVideoEncoder = VideoEncoder* (*)(const char* path, int fourcc, double fps, int width,
                                           int height);
inline constexpr const char* kVideoModuleName = "libvitreo_video.so";
inline constexpr const char* kOpenVideoEncoderSymbol = "vitreo_open_video_encoder";

}  // namespace vitreo::impl
