// libvitreo_video.so: OpenCV's FFmpeg writer behind the VideoEncoder seam (VideoEncoder.h).
#include <memory>
#include <opencv2/videoio.hpp>

#include "tools/imaging/impl/VideoEncoder.h"

namespace {

class FfmpegEncoder final : public vitreo::impl::VideoEncoder {
public:
    cv::VideoWriter writer;
    void write(const cv::Mat& bgr) override { writer.write(bgr); }
    void release() override { writer.release(); }
};

}  // namespace

extern "C" __attribute__((visibility("default"))) vitreo::impl::VideoEncoder*
vitreo_open_video_encoder(const char* path, int fourcc, double fps, int width, int height) {
    auto encoder = std::make_unique<FfmpegEncoder>();
    if (!encoder->writer.open(path, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height),
                              {cv::VIDEOWRITER_PROP_IS_COLOR, 1}) ||
        !encoder->writer.isOpened())
        return nullptr;
    return encoder.release();
}
