// An off-screen OpenGL 4.5 core context: OSMesa (llvmpipe) or EGL (surfaceless or a device).
// The renderer draws into its own framebuffer objects, so a context needs no window or surface.
#pragma once

#include <memory>
#include <string>

namespace vitreo::render {

namespace impl {
struct GlFunctions;
}

enum class GlBackend { OSMesa, EGL };

/// "osmesa" or "egl" -> GlBackend; throws ValueError for anything else.
GlBackend parseGlBackend(const std::string& name);
const char* toString(GlBackend backend);

/// One GL context, current on the creating thread. Not copyable; destroy it on that thread.
class GlContext {
public:
    virtual ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    virtual GlBackend backend() const = 0;
    /// Makes this context current on the calling thread (the renderer does so before each pass).
    virtual void makeCurrent() = 0;

    /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile)...".
    std::string description() const;

    /// The GL entry points of this context (internal: used by the renderer).
    const impl::GlFunctions& gl() const { return *mGl; }

protected:
    GlContext();
    void loadFunctions(void* (*getProcAddress)(const char*));

private:
    std::unique_ptr<impl::GlFunctions> mGl;
};

/// Creates an OpenGL 4.5 core context. `width` x `height` is the size of the (unused) default
/// framebuffer where the backend needs one. Throws GlError when the backend is unavailable.
std::unique_ptr<GlContext> createGlContext(GlBackend backend, int width = 16, int height = 16);

/// Whether `backend` can create a context here (tries once, caches nothing).
bool isGlBackendAvailable(GlBackend backend, std::string* whyNot = nullptr);

}  // namespace vitreo::render
