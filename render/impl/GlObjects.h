// Small helpers that create GL textures and framebuffers and check for GL errors.
#pragma once

#include <Eigen/Core>
#include <initializer_list>
#include <utility>

#include "render/impl/GlFunctions.h"

namespace vitreo::render::impl {

/// A 2D texture without data, clamped at the edges; left bound to GL_TEXTURE_2D.
GLuint makeTexture2D(const GlFunctions& gl, GLenum internal, int width, int height, GLenum format,
                     GLenum type, GLenum filter);

/// A 3D texture from `data` (or without data when null), clamped at the edges; left bound to
/// GL_TEXTURE_3D.
GLuint makeTexture3D(const GlFunctions& gl, GLenum internal, const Eigen::Vector3i& dims,
                     GLenum format, GLenum type, const void* data, GLenum filter);

/// A framebuffer of the given (attachment point, 2D texture) pairs, left bound; draws into
/// every colour attachment. Throws GlError when incomplete.
GLuint makeFbo(const GlFunctions& gl, std::initializer_list<std::pair<GLenum, GLuint>> attachments);

/// Binds `texture` to `target` on texture unit `unit` (which stays the active one).
void bindTexture(const GlFunctions& gl, int unit, GLenum target, GLuint texture);

/// Throws GlError naming `where` if GL has recorded an error.
void checkGl(const GlFunctions& gl, const char* where);

}  // namespace vitreo::render::impl
