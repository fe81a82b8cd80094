#include "tools/imaging/codecs/JpegCodec.h"

#include <csetjmp>
#include <cstdio>
// jpeglib.h needs FILE and size_t declared first.
#include <jpeglib.h>

#include "core/Error.h"

namespace vitreo::codecs {

namespace {

// libjpeg calls error_exit and expects it not to return: it longjmps back to decodeRows,
// whose locals are all trivially destructible (the image lives in decodeJpeg).
struct JpegErrors {
    jpeg_error_mgr manager;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX] = {};
};

void onError(j_common_ptr info) {
    JpegErrors* errors = reinterpret_cast<JpegErrors*>(info->err);
    info->err->format_message(info, errors->message);
    std::longjmp(errors->jump, 1);
}

void onMessage(j_common_ptr, int) {}  // warnings and traces: the decode goes on

struct JpegShape {
    int width = 0, height = 0, channels = 0;
};

bool readHeader(jpeg_decompress_struct* info, JpegErrors* errors, const unsigned char* bytes,
                unsigned long size, JpegShape* shape) {
    if (setjmp(errors->jump)) return false;
    jpeg_create_decompress(info);
    jpeg_mem_src(info, bytes, size);
    jpeg_read_header(info, TRUE);
    if (info->jpeg_color_space == JCS_CMYK || info->jpeg_color_space == JCS_YCCK) {
        std::snprintf(errors->message, sizeof errors->message, "CMYK is not supported");
        return false;
    }
    info->out_color_space = info->num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_start_decompress(info);
    shape->width = int(info->output_width);
    shape->height = int(info->output_height);
    shape->channels = info->output_components;
    return true;
}

bool readRows(jpeg_decompress_struct* info, JpegErrors* errors, unsigned char* data,
              std::size_t stride) {
    if (setjmp(errors->jump)) return false;
    while (info->output_scanline < info->output_height) {
        JSAMPROW row = data + stride * info->output_scanline;
        jpeg_read_scanlines(info, &row, 1);
    }
    jpeg_finish_decompress(info);
    return true;
}

}  // namespace

cv::Mat decodeJpeg(std::span<const unsigned char> bytes, const std::string& name) {
    jpeg_decompress_struct info{};
    JpegErrors errors;
    info.err = jpeg_std_error(&errors.manager);
    errors.manager.error_exit = onError;
    errors.manager.emit_message = onMessage;
    JpegShape shape;
    cv::Mat image;
    bool ok =
        readHeader(&info, &errors, bytes.data(), static_cast<unsigned long>(bytes.size()), &shape);
    if (ok) {
        image.create(shape.height, shape.width, CV_MAKETYPE(CV_8U, shape.channels));
        ok = readRows(&info, &errors, image.data, image.step[0]);
    }
    jpeg_destroy_decompress(&info);
    if (!ok) throw IoError(name + ": not a decodable JPEG (" + errors.message + ")");
    return image;
}

}  // namespace vitreo::codecs
