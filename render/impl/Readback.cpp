// Reading the frame back through the encode pass (8-bit) or directly (linear float).
#include "render/impl/Readback.h"

#include <opencv2/core.hpp>

#include "render/impl/GlObjects.h"

namespace vitreo::render::impl {

Image readBack(const Frame& f, bool linear, FrameStats& stats) {
    const GlFunctions& gl = f.gl;
    const RenderSettings& rs = f.settings;
    const FrameTargets& t = f.targets;
    Image out;
    if (linear) {
        out.create(rs.height, rs.width, CV_32FC4);
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, t.volumeFbo);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
        gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
        gl.ReadPixels(0, 0, rs.width, rs.height, GL_RGBA, GL_FLOAT, out.data);
    } else {
        gl.BindFramebuffer(GL_FRAMEBUFFER, t.encodeFbo);
        bindTexture(gl, kUnitLinear, GL_TEXTURE_2D, t.volumeColor);
        f.programs.encode->use();
        gl.BindVertexArray(t.emptyVao);
        gl.DrawArrays(GL_TRIANGLES, 0, 3);
        out.create(rs.height, rs.width, CV_8UC4);
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, t.encodeFbo);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
        gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
        gl.ReadPixels(0, 0, rs.width, rs.height, GL_RGBA, GL_UNSIGNED_BYTE, out.data);
    }
    if (rs.countSamples && f.volume.present) {
        cv::Mat samples(rs.height, rs.width, CV_32FC1);
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, t.volumeFbo);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
        gl.ReadPixels(0, 0, rs.width, rs.height, GL_RED, GL_FLOAT, samples.data);
        stats.volumeSamples = cv::sum(samples)[0];
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    cv::flip(out, out, 0);  // GL's first row is the bottom
    checkGl(gl, "render");
    return out;
}

}  // namespace vitreo::render::impl
