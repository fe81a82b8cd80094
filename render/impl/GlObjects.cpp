// GL object creation shared by the renderer's frame targets and uploads.
#include "render/impl/GlObjects.h"

#include <sstream>
#include <vector>

#include "render/Error.h"

namespace vitreo::render::impl {

GLuint makeTexture2D(const GlFunctions& gl, GLenum internal, int width, int height, GLenum format,
                     GLenum type, GLenum filter) {
    GLuint t = 0;
    gl.GenTextures(1, &t);
    gl.BindTexture(GL_TEXTURE_2D, t);
    gl.TexImage2D(GL_TEXTURE_2D, 0, internal, width, height, 0, format, type, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

GLuint makeTexture3D(const GlFunctions& gl, GLenum internal, const Eigen::Vector3i& dims,
                     GLenum format, GLenum type, const void* data, GLenum filter) {
    GLuint t = 0;
    gl.GenTextures(1, &t);
    gl.BindTexture(GL_TEXTURE_3D, t);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage3D(GL_TEXTURE_3D, 0, internal, dims.x(), dims.y(), dims.z(), 0, format, type, data);
    gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, filter);
    gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, filter);
    gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    return t;
}

GLuint makeFbo(const GlFunctions& gl,
               std::initializer_list<std::pair<GLenum, GLuint>> attachments) {
    GLuint f = 0;
    gl.GenFramebuffers(1, &f);
    gl.BindFramebuffer(GL_FRAMEBUFFER, f);
    std::vector<GLenum> draw;
    for (auto [point, tex] : attachments) {
        gl.FramebufferTexture2D(GL_FRAMEBUFFER, point, GL_TEXTURE_2D, tex, 0);
        if (point != GL_DEPTH_ATTACHMENT) draw.push_back(point);
    }
    if (draw.empty())
        gl.DrawBuffers(0, nullptr);
    else
        gl.DrawBuffers(static_cast<GLsizei>(draw.size()), draw.data());
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        std::ostringstream msg;
        msg << "framebuffer incomplete (status 0x" << std::hex << status << ")";
        throw GlError(msg.str());
    }
    return f;
}

void bindTexture(const GlFunctions& gl, int unit, GLenum target, GLuint texture) {
    gl.ActiveTexture(GL_TEXTURE0 + unit);
    gl.BindTexture(target, texture);
}

void checkGl(const GlFunctions& gl, const char* where) {
    const GLenum e = gl.GetError();
    if (e != GL_NO_ERROR) {
        std::ostringstream msg;
        msg << "GL error 0x" << std::hex << e << " in " << where;
        throw GlError(msg.str());
    }
}

}  // namespace vitreo::render::impl
