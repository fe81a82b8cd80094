#include "tools/imaging/codecs/ExrCodec.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <cstring>

#include "core/Error.h"
#include "tools/imaging/ImageProbe.h"

namespace vitreo::codecs {

namespace {

class MemoryOut final : public Imf::OStream {
public:
    MemoryOut() : Imf::OStream("memory") {}
    void write(const char c[], int n) override {
        if (mPos + std::uint64_t(n) > mBytes.size()) mBytes.resize(mPos + std::uint64_t(n));
        std::memcpy(mBytes.data() + mPos, c, std::size_t(n));
        mPos += std::uint64_t(n);
    }
    std::uint64_t tellp() override { return mPos; }
    void seekp(std::uint64_t pos) override { mPos = pos; }
    std::vector<unsigned char> take() { return std::move(mBytes); }

private:
    std::vector<unsigned char> mBytes;
    std::uint64_t mPos = 0;
};

class MemoryIn final : public Imf::IStream {
public:
    explicit MemoryIn(std::span<const unsigned char> bytes)
        : Imf::IStream("memory"), mBytes(bytes) {}
    bool read(char c[], int n) override {
        if (n < 0 || mPos + std::uint64_t(n) > mBytes.size())
            throw std::runtime_error("the file ends early");
        std::memcpy(c, mBytes.data() + mPos, std::size_t(n));
        mPos += std::uint64_t(n);
        return mPos < mBytes.size();
    }
    std::uint64_t tellg() override { return mPos; }
    void seekg(std::uint64_t pos) override { mPos = pos; }

private:
    std::span<const unsigned char> mBytes;
    std::uint64_t mPos = 0;
};

}  // namespace

std::vector<unsigned char> encodeExr(const cv::Mat& image,
                                     const std::vector<std::string>& channels) {
    if (image.empty() || image.dims != 2 || image.depth() != CV_32F ||
        image.channels() != int(channels.size()))
        throw ValueError("EXR: expected a float image with one sample per named channel");
    try {
        Imf::Header header(image.cols, image.rows);
        header.compression() = Imf::ZIP_COMPRESSION;
        Imf::FrameBuffer frame;
        const std::size_t pixelStride = sizeof(float) * channels.size();
        for (std::size_t c = 0; c < channels.size(); ++c) {
            header.channels().insert(channels[c], Imf::Channel(Imf::FLOAT));
            frame.insert(channels[c], Imf::Slice(Imf::FLOAT,
                                                 const_cast<char*>(reinterpret_cast<const char*>(
                                                     image.ptr<float>(0) + c)),
                                                 pixelStride, image.step[0]));
        }
        MemoryOut out;
        {
            Imf::OutputFile file(out, header);
            file.setFrameBuffer(frame);
            file.writePixels(image.rows);
        }
        return out.take();
    } catch (const std::exception& e) {
        throw IoError(std::string("EXR: cannot encode the image: ") + e.what());
    }
}

cv::Mat decodeExr(std::span<const unsigned char> bytes, const std::string& name) {
    try {
        MemoryIn in(bytes);
        Imf::InputFile file(in);
        const Imath::Box2i window = file.header().dataWindow();
        const long long width = (long long)window.max.x - window.min.x + 1;
        const long long height = (long long)window.max.y - window.min.y + 1;
        if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide ||
            width * height > kMaxImagePixels)
            throw IoError(name + ": an EXR data window of " + std::to_string(width) + " x " +
                          std::to_string(height) + " pixels; at most " +
                          std::to_string(kMaxImageSide) + " per side expected");
        cv::Mat rgba(int(height), int(width), CV_32FC4);
        const Imf::ChannelList& list = file.header().channels();
        const bool gray =
            !list.findChannel("R") && !list.findChannel("G") && !list.findChannel("B");
        const char* grayName = list.findChannel("Y") ? "Y" : "Z";
        Imf::FrameBuffer frame;
        const char* names[4] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c) {
            const char* channel = gray && c < 3 ? grayName : names[c];
            // With a gray file, R, G and B all read one channel: a second insert of its name
            // would replace the first, so G and B are copied from R afterwards.
            if (gray && c > 0 && c < 3) continue;
            frame.insert(channel, Imf::Slice::Make(Imf::FLOAT, rgba.ptr<float>(0) + c, window.min,
                                                   width, height, sizeof(float) * 4, rgba.step[0],
                                                   1, 1, c == 3 ? 1.0 : 0.0));
        }
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        if (gray)
            for (int y = 0; y < rgba.rows; ++y)
                for (cv::Vec4f& p : std::span(rgba.ptr<cv::Vec4f>(y), std::size_t(rgba.cols)))
                    p[1] = p[2] = p[0];
        return rgba;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(name + ": not a decodable OpenEXR image (" + e.what() + ")");
    }
}

}  // namespace vitreo::codecs
