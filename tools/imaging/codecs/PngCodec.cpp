#include "tools/imaging/codecs/PngCodec.h"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "core/Error.h"
#include "tools/imaging/ImageProbe.h"

namespace vitreo::codecs {

namespace {

// libpng reports errors by longjmp to the setjmp of the call that failed. The functions that
// call into it (readHeader, readRows, writeRows) hold only trivially destructible locals, so
// that jumping out of libpng skips no destructor; C++ objects live in their callers.
struct PngIo {
    const unsigned char* in = nullptr;
    std::size_t inSize = 0, inOffset = 0;
    std::vector<unsigned char>* out = nullptr;
    char message[256] = {};
};

PngIo& ioOf(png_structp png) {
    return *static_cast<PngIo*>(png_get_error_ptr(png));
}

void onError(png_structp png, png_const_charp message) {
    std::snprintf(ioOf(png).message, sizeof(PngIo::message), "%s", message);
    png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}  // benign (an unknown chunk, a gamma hint)

void readBytes(png_structp png, png_bytep data, png_size_t n) {
    PngIo& io = *static_cast<PngIo*>(png_get_io_ptr(png));
    if (n > io.inSize - io.inOffset) png_error(png, "the file ends early");
    std::memcpy(data, io.in + io.inOffset, n);
    io.inOffset += n;
}

void writeBytes(png_structp png, png_bytep data, png_size_t n) {
    PngIo& io = *static_cast<PngIo*>(png_get_io_ptr(png));
    try {
        io.out->insert(io.out->end(), data, data + n);
    } catch (...) {
        png_error(png, "out of memory");
    }
}

void flushBytes(png_structp) {}

struct PngShape {
    png_uint_32 width = 0, height = 0;
    int channels = 0, bitDepth = 0;
};

bool readHeader(png_structp png, png_infop info, PngShape* shape) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_user_limits(png, kMaxImageSide, kMaxImageSide);
    png_read_info(png, info);
    const int colorType = png_get_color_type(png, info);
    if (colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colorType == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8)
        png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (png_get_bit_depth(png, info) == 16) png_set_swap(png);  // PNG is big-endian
    png_read_update_info(png, info);
    shape->width = png_get_image_width(png, info);
    shape->height = png_get_image_height(png, info);
    shape->channels = png_get_channels(png, info);
    shape->bitDepth = png_get_bit_depth(png, info);
    return true;
}

bool readRows(png_structp png, png_bytep* rows) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_read_image(png, rows);
    png_read_end(png, nullptr);
    return true;
}

bool writeRows(png_structp png, png_infop info, const PngShape* shape, png_bytep* rows) {
    if (setjmp(png_jmpbuf(png))) return false;
    static const int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                      PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
    png_set_IHDR(png, info, shape->width, shape->height, shape->bitDepth,
                 kColorTypes[shape->channels - 1], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_RLE);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_write_info(png, info);
    if (shape->bitDepth == 16) png_set_swap(png);
    png_write_image(png, rows);
    png_write_end(png, info);
    return true;
}

std::vector<png_bytep> rowPointers(const cv::Mat& image) {
    std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
    for (int y = 0; y < image.rows; ++y) rows[std::size_t(y)] = const_cast<png_bytep>(image.ptr(y));
    return rows;
}

}  // namespace

std::vector<unsigned char> encodePng(const cv::Mat& image) {
    const int channels = image.channels();
    if (image.empty() || image.dims != 2 || channels < 1 || channels > 4 ||
        (image.depth() != CV_8U && image.depth() != CV_16U))
        throw ValueError("PNG: expected 1 to 4 channels of 8- or 16-bit samples");
    std::vector<unsigned char> bytes;
    PngIo io;
    io.out = &bytes;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &io, onError, onWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        throw IoError("PNG: cannot start the encoder (out of memory)");
    }
    png_set_write_fn(png, &io, writeBytes, flushBytes);
    const PngShape shape{png_uint_32(image.cols), png_uint_32(image.rows), channels,
                         image.depth() == CV_8U ? 8 : 16};
    std::vector<png_bytep> rows = rowPointers(image);
    const bool ok = writeRows(png, info, &shape, rows.data());
    png_destroy_write_struct(&png, &info);
    if (!ok) throw IoError(std::string("PNG: cannot encode the image: ") + io.message);
    return bytes;
}

cv::Mat decodePng(std::span<const unsigned char> bytes, const std::string& name) {
    PngIo io;
    io.in = bytes.data();
    io.inSize = bytes.size();
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &io, onError, onWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        throw IoError(name + ": cannot start the PNG decoder (out of memory)");
    }
    png_set_read_fn(png, &io, readBytes);
    PngShape shape;
    cv::Mat image;
    bool ok = readHeader(png, info, &shape);
    if (ok && (shape.channels < 1 || shape.channels > 4 ||
               (shape.bitDepth != 8 && shape.bitDepth != 16))) {
        std::snprintf(io.message, sizeof io.message, "%d channels of %d bits", shape.channels,
                      shape.bitDepth);
        ok = false;
    }
    if (ok) {
        image.create(int(shape.height), int(shape.width),
                     CV_MAKETYPE(shape.bitDepth == 8 ? CV_8U : CV_16U, shape.channels));
        std::vector<png_bytep> rows = rowPointers(image);
        ok = readRows(png, rows.data());
    }
    png_destroy_read_struct(&png, &info, nullptr);
    if (!ok) throw IoError(name + ": not a decodable PNG (" + io.message + ")");
    return image;
}

}  // namespace vitreo::codecs
