// Uploading material textures as sRGB textures.
#include "render/impl/MaterialTextures.h"

#include <opencv2/imgproc.hpp>

#include "render/Error.h"
#include "render/impl/GlObjects.h"

namespace vitreo::render::impl {

namespace {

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
    }
    // Textures no instance uses any more are freed (a scene whose fundus changes between
    // frames would otherwise keep every one of them).
    for (auto it = mImages.begin(); it != mImages.end();) {
        bool used = false;
        for (const MeshInstance& inst : instances)
            used = used || inst.material.textureImage.get() == it->first;
        if (used) {
            ++it;
        } else {
            gl.DeleteTextures(1, &it->second.second);
            it = mImages.erase(it);
        }
    }
}

GLuint MaterialTextures::of(const SurfaceMaterial& m) const {
    if (m.textureImage) return mImages.at(m.textureImage.get()).second;
    return 0;
}

void MaterialTextures::release(const GlFunctions& gl) {
    for (auto& [key, image] : mImages) gl.DeleteTextures(1, &image.second);
    mImages.clear();
}

}  // namespace vitreo::render::impl
