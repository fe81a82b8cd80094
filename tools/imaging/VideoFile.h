// Video files: a rendered sequence encoded as it renders, through OpenCV's FFmpeg backend.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace vitreo {

/// The codec a video file's extension selects, and its quality setting (FFmpeg's options):
/// .mp4 and .mkv hold H.264 (libx264, constant rate factor 18, visually lossless for these
/// images), .webm VP9 (libvpx, constant quality 24). Throws InputError naming `path` for
/// another extension.
struct VideoCodec {
    std::string fourcc;   // as OpenCV names it
    std::string options;  // OPENCV_FFMPEG_WRITER_OPTIONS: key;value|key;value
};
VideoCodec videoCodecFor(const std::filesystem::path& path);

/// Writes frames to a temporary name beside `path` (same extension, so that FFmpeg picks the
/// container), renamed to `path` by finish(); a writer destroyed unfinished removes it.
class VideoFile {
public:
    /// Opens the encoder for frames of `size` at `fps`. Throws InputError for an extension
    /// without a codec, IoError naming the file when the encoder cannot be opened.
    VideoFile(const std::filesystem::path& path, cv::Size size, double fps);
    ~VideoFile();
    VideoFile(const VideoFile&) = delete;
    VideoFile& operator=(const VideoFile&) = delete;

    /// Appends a frame: 8-bit sRGB RGBA (alpha dropped) or linear float RGBA (sRGB-encoded
    /// first), of the size given. Throws ValueError for another size or type.
    void write(const cv::Mat& rgba);
    /// Closes the file and renames it into place. Throws IoError naming it on failure.
    void finish();

private:
    struct State;
    std::unique_ptr<State> mState;
};

}  // namespace vitreo
