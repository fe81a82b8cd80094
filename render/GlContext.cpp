// OSMesa and EGL (surfaceless, or an EGL device such as a GPU) contexts behind GlContext.
#include "render/GlContext.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <cstring>
#include <string>
#include <vector>

#include "render/Error.h"
#include "render/impl/GlFunctions.h"

namespace vitreo::render {

GlBackend parseGlBackend(const std::string& name) {
    if (name == "osmesa") return GlBackend::OSMesa;
    if (name == "egl") return GlBackend::EGL;
    throw ValueError("unknown GL backend '" + name + "' (expected osmesa or egl)");
}

const char* toString(GlBackend backend) {
    return backend == GlBackend::OSMesa ? "osmesa" : "egl";
}

GlContext::GlContext() : mGl(std::make_unique<impl::GlFunctions>()) {}
GlContext::~GlContext() = default;

void GlContext::loadFunctions(void* (*getProcAddress)(const char*)) {
    std::string missing;
#define VITREO_GL_LOAD(type, name)                                                 \
    mGl->name = reinterpret_cast<decltype(mGl->name)>(getProcAddress("gl" #name)); \
    if (!mGl->name) missing += " gl" #name;
    VITREO_GL_FUNCTIONS(VITREO_GL_LOAD)
#undef VITREO_GL_LOAD
    if (!missing.empty()) throw GlError("GL entry points missing:" + missing);
}

std::string GlContext::description() const {
    auto str = [&](GLenum e) {
        const GLubyte* s = mGl->GetString(e);
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    return str(GL_RENDERER) + ", " + str(GL_VERSION);
}

namespace {

class OsMesaContext final : public GlContext {
public:
    OsMesaContext(int width, int height)
        : mWidth(std::max(width, 1)), mHeight(std::max(height, 1)) {
        const int attribs[] = {OSMESA_FORMAT,
                               OSMESA_RGBA,
                               OSMESA_DEPTH_BITS,
                               24,
                               OSMESA_PROFILE,
                               OSMESA_CORE_PROFILE,
                               OSMESA_CONTEXT_MAJOR_VERSION,
                               4,
                               OSMESA_CONTEXT_MINOR_VERSION,
                               5,
                               0};
        mContext = OSMesaCreateContextAttribs(attribs, nullptr);
        if (!mContext) throw GlError("OSMesa: cannot create an OpenGL 4.5 core context");
        mBuffer.resize(std::size_t(mWidth) * mHeight * 4);
        makeCurrent();
        loadFunctions(
            [](const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); });
    }
    ~OsMesaContext() override {
        if (OSMesaGetCurrentContext() == mContext) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
        OSMesaDestroyContext(mContext);
    }
    GlBackend backend() const override { return GlBackend::OSMesa; }
    void makeCurrent() override {
        if (!OSMesaMakeCurrent(mContext, mBuffer.data(), GL_UNSIGNED_BYTE, mWidth, mHeight))
            throw GlError("OSMesa: cannot make the context current");
    }

private:
    int mWidth, mHeight;
    OSMesaContext mContext = nullptr;
    std::vector<unsigned char> mBuffer;
};

std::string eglErrorString() {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(eglGetError()));
    return buf;
}

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = std::strstr(list, name); p; p = std::strstr(p + 1, name))
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

class EglContext final : public GlContext {
public:
    EglContext() {
        const char* clientExts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
        auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
            eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (!getPlatformDisplay) throw GlError("EGL: eglGetPlatformDisplayEXT is not available");
        // A hardware EGL device first (the way to a GPU), then Mesa's surfaceless platform.
        if (hasExtension(clientExts, "EGL_EXT_platform_device")) tryDevice(getPlatformDisplay);
        if (mDisplay == EGL_NO_DISPLAY && hasExtension(clientExts, "EGL_MESA_platform_surfaceless"))
            tryDisplay(
                getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr));
        if (mDisplay == EGL_NO_DISPLAY)
            throw GlError(
                "EGL: neither an EGL device nor the surfaceless platform gives an "
                "OpenGL 4.5 core context (" +
                mWhyNot + ")");
        makeCurrent();
        loadFunctions(
            [](const char* name) { return reinterpret_cast<void*>(eglGetProcAddress(name)); });
    }
    ~EglContext() override {
        eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(mDisplay, mContext);
        // No eglTerminate: the display is shared process-wide (another context may use it),
        // and unloading the driver would hide its allocations from leak checkers' suppressions.
    }
    GlBackend backend() const override { return GlBackend::EGL; }
    void makeCurrent() override {
        if (!eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, mContext))
            throw GlError("EGL: eglMakeCurrent failed (" + eglErrorString() + ")");
    }

private:
    void tryDevice(PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay) {
        auto queryDevices =
            reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
            eglGetProcAddress("eglQueryDeviceStringEXT"));
        if (!queryDevices || !queryDeviceString) return;
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (!queryDevices(16, devices, &count)) return;
        for (EGLint i = 0; i < count && mDisplay == EGL_NO_DISPLAY; ++i) {
            // Software devices are reached as well (and identically) through surfaceless.
            if (hasExtension(queryDeviceString(devices[i], EGL_EXTENSIONS),
                             "EGL_MESA_device_software"))
                continue;
            tryDisplay(getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr));
        }
    }

    void tryDisplay(EGLDisplay display) {
        if (display == EGL_NO_DISPLAY) return;
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) {
            mWhyNot = "eglInitialize " + eglErrorString();
            return;
        }
        if (!eglBindAPI(EGL_OPENGL_API)) {
            mWhyNot = "eglBindAPI(EGL_OPENGL_API) " + eglErrorString();
            eglTerminate(display);
            return;
        }
        const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLConfig config = nullptr;
        EGLint numConfigs = 0;
        const bool noConfig =
            hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_no_config_context");
        if (!noConfig &&
            (!eglChooseConfig(display, configAttribs, &config, 1, &numConfigs) || numConfigs < 1)) {
            mWhyNot = "no OpenGL EGLConfig";
            eglTerminate(display);
            return;
        }
        const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         4,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         5,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
        EGLContext context = eglCreateContext(display, noConfig ? EGL_NO_CONFIG_KHR : config,
                                              EGL_NO_CONTEXT, contextAttribs);
        if (context == EGL_NO_CONTEXT) {
            mWhyNot = "eglCreateContext(4.5 core) " + eglErrorString();
            eglTerminate(display);
            return;
        }
        mDisplay = display;
        mContext = context;
    }

    EGLDisplay mDisplay = EGL_NO_DISPLAY;
    EGLContext mContext = EGL_NO_CONTEXT;
    std::string mWhyNot = "no EGL platform extension";
};

}  // namespace

std::unique_ptr<GlContext> createGlContext(GlBackend backend, int width, int height) {
    if (backend == GlBackend::OSMesa) return std::make_unique<OsMesaContext>(width, height);
    return std::make_unique<EglContext>();
}

bool isGlBackendAvailable(GlBackend backend, std::string* whyNot) {
    try {
        createGlContext(backend, 1, 1);
        return true;
    } catch (const std::exception& e) {
        if (whyNot) *whyNot = e.what();
        return false;
    }
}

}  // namespace vitreo::render
