// Drawing and reading back the label pass.
#include "render/impl/LabelPass.h"

#include <limits>
#include <opencv2/core.hpp>

#include "render/impl/GlObjects.h"

namespace vitreo::render::impl {

PixelLabels renderLabels(const Frame& f) {
    const GlFunctions& gl = f.gl;
    const RenderSettings& rs = f.settings;
    const FrameTargets& t = f.targets;
    gl.BindFramebuffer(GL_FRAMEBUFFER, t.labelFbo);
    gl.Viewport(0, 0, rs.width, rs.height);
    // Alpha tells drawn pixels from the background: a label of 0 is a surface too.
    gl.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    gl.ClearDepth(1.0);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_TRUE);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    ShaderProgram& p = *f.programs.labels;
    p.use();
    p.set("uClipFromWorld", f.clipFromWorld);
    p.set("uCameraFromWorld", Eigen::Matrix4f(f.camera.worldFromCamera().inverse().matrix()));
    for (const MeshDraw& d : f.meshes) {
        p.set("uWorldFromObject", Eigen::Matrix4f(d.worldFromObject.matrix()));
        p.set("uNormalWorldFromObject",
              Eigen::Matrix3f(d.worldFromObject.linear().inverse().transpose()));
        p.set("uLabel", float(d.labelId));
        gl.BindVertexArray(d.mesh->vao);
        gl.DrawElements(GL_TRIANGLES, d.mesh->indexCount, GL_UNSIGNED_INT, nullptr);
    }
    cv::Mat raw(rs.height, rs.width, CV_32FC4);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, t.labelFbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, rs.width, rs.height, GL_RGBA, GL_FLOAT, raw.data);
    // The visibility the mesh pass shaded the same first surfaces with.
    cv::Mat visibility(rs.height, rs.width, CV_32FC1);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, t.opaqueFbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
    gl.ReadPixels(0, 0, rs.width, rs.height, GL_RED, GL_FLOAT, visibility.data);
    cv::Mat gelT(rs.height, rs.width, CV_32FC1, cv::Scalar(1.0f));
    if (f.volume.present) {
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, t.volumeFbo);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
        gl.ReadPixels(0, 0, rs.width, rs.height, GL_GREEN, GL_FLOAT, gelT.data);
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    checkGl(gl, "labels");

    PixelLabels out;
    out.id.create(rs.height, rs.width, CV_16UC1);
    out.visibility.create(rs.height, rs.width, CV_32FC1);
    out.depthMm.create(rs.height, rs.width, CV_32FC1);
    out.gelOpacity.create(rs.height, rs.width, CV_32FC1);
    for (int y = 0; y < rs.height; ++y) {
        const int glRow = rs.height - 1 - y;  // GL's first row is the bottom
        const cv::Vec4f* in = raw.ptr<cv::Vec4f>(glRow);
        const float* g = gelT.ptr<float>(glRow);
        const float* v = visibility.ptr<float>(glRow);
        auto* id = out.id.ptr<std::uint16_t>(y);
        float* vis = out.visibility.ptr<float>(y);
        float* depth = out.depthMm.ptr<float>(y);
        float* gel = out.gelOpacity.ptr<float>(y);
        for (int x = 0; x < rs.width; ++x) {
            const bool drawn = in[x][3] > 0.5f;
            id[x] = drawn ? std::uint16_t(in[x][0] + 0.5f) : 0;
            vis[x] = drawn ? v[x] : 0.0f;
            depth[x] = drawn ? in[x][2] : std::numeric_limits<float>::infinity();
            gel[x] = 1.0f - g[x];
        }
    }
    return out;
}

}  // namespace vitreo::render::impl
