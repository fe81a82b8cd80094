// Reading material textures through OpenCV and uploading them as sRGB textures.
#include "render/impl/MaterialTextures.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/Error.h"
#include "render/impl/GlObjects.h"

namespace vitreo::render::impl {

namespace {

// RGBA, bottom row first (GL's first row is the bottom, uv v = 0).
cv::Mat readTexture(const std::string& path) {
    if (!std::ifstream(path, std::ios::binary)) throw IoError(path + ": cannot read the texture");
    cv::Mat rgba;
    try {
        const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
        if (img.empty())
            throw InputError(path + ": cannot read the texture (not an image OpenCV decodes)");
        cv::cvtColor(img, rgba, cv::COLOR_BGR2RGBA);
        cv::flip(rgba, rgba, 0);
    } catch (const cv::Exception& e) {
        throw InputError(path + ": cannot read the texture (" + e.what() + ")");
    }
    return rgba;
}

GLuint upload(const GlFunctions& gl, const cv::Mat& rgba) {
    GLuint t = makeTexture2D(gl, GL_SRGB8_ALPHA8, rgba.cols, rgba.rows, GL_RGBA, GL_UNSIGNED_BYTE,
                             GL_LINEAR);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, rgba.cols, rgba.rows, 0, GL_RGBA,
                  GL_UNSIGNED_BYTE, rgba.data);
    return t;
}

}  // namespace

void MaterialTextures::load(const GlFunctions& gl, const std::vector<MeshInstance>& instances) {
    for (const MeshInstance& inst : instances) {
        const auto& image = inst.material.textureImage;
        if (image && !mImages.count(image.get())) {
            if (image->width <= 0 || image->height <= 0 ||
                image->rgba.size() != std::size_t(image->width) * std::size_t(image->height) * 4)
                throw InputError("texture image: its size does not match its pixels");
            cv::Mat rgba;
            cv::flip(cv::Mat(image->height, image->width, CV_8UC4,
                             const_cast<std::uint8_t*>(image->rgba.data())),
                     rgba, 0);
            mImages.emplace(image.get(), std::make_pair(image, upload(gl, rgba)));
        }
        const auto& path = inst.material.texturePath;
        if (!path || mTextures.count(*path)) continue;
        mTextures.emplace(*path, upload(gl, readTexture(*path)));
    }
}

GLuint MaterialTextures::of(const SurfaceMaterial& m) const {
    if (m.textureImage) return mImages.at(m.textureImage.get()).second;
    if (m.texturePath) return mTextures.at(*m.texturePath);
    return 0;
}

void MaterialTextures::release(const GlFunctions& gl) {
    for (auto& [path, t] : mTextures) gl.DeleteTextures(1, &t);
    for (auto& [key, image] : mImages) gl.DeleteTextures(1, &image.second);
    mTextures.clear();
    mImages.clear();
}

}  // namespace vitreo::render::impl
