#include "gpu/context.h"

#include <glad/gl.h>

#define EGL_NO_PLATFORM_SPECIFIC_TYPES 1
#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <dlfcn.h>

#include <cstdio>
#include <cstring>

namespace vpl::gpu {

namespace {

// The few OSMesa definitions we need; <GL/osmesa.h> would pull in <GL/gl.h>,
// which clashes with glad.
using OSMesaContextHandle = void*;
constexpr int kOsmesaFormat = 0x22, kOsmesaDepthBits = 0x30, kOsmesaStencilBits = 0x31,
              kOsmesaAccumBits = 0x32, kOsmesaProfile = 0x33, kOsmesaCoreProfile = 0x34,
              kOsmesaMajor = 0x36, kOsmesaMinor = 0x37, kGlRgba = 0x1908, kGlUnsignedByte = 0x1401;
using PfnOSMesaCreateContextAttribs = OSMesaContextHandle (*)(const int*, OSMesaContextHandle);
using PfnOSMesaDestroyContext = void (*)(OSMesaContextHandle);
using PfnOSMesaMakeCurrent = unsigned char (*)(OSMesaContextHandle, void*, unsigned, int, int);
using PfnOSMesaGetProcAddress = void* (*)(const char*);

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

}  // namespace

struct GlContext::Impl {
    virtual ~Impl() = default;
    virtual GLADloadfunc loader() = 0;
    std::string platform;
};

namespace {

struct EglImpl final : GlContext::Impl {
    void* lib = nullptr;
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    PFNEGLTERMINATEPROC terminate = nullptr;
    PFNEGLDESTROYCONTEXTPROC destroyContext = nullptr;
    PFNEGLMAKECURRENTPROC makeCurrent = nullptr;
    static inline PFNEGLGETPROCADDRESSPROC getProcAddress = nullptr;

    ~EglImpl() override {
        if (display != EGL_NO_DISPLAY) {
            if (makeCurrent) makeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            if (context != EGL_NO_CONTEXT) destroyContext(display, context);
            terminate(display);
        }
        // libEGL stays loaded: unloading vendor libraries at exit is a known crash source.
    }
    GLADloadfunc loader() override {
        return [](const char* name) -> GLADapiproc { return reinterpret_cast<GLADapiproc>(getProcAddress(name)); };
    }
};

struct OsmesaImpl final : GlContext::Impl {
    void* lib = nullptr;
    OSMesaContextHandle context = nullptr;
    PfnOSMesaDestroyContext destroy = nullptr;
    unsigned char pixel[4] = {};  // OSMesaMakeCurrent needs a buffer; we render to FBOs
    static inline PfnOSMesaGetProcAddress getProcAddress = nullptr;

    ~OsmesaImpl() override {
        if (context) destroy(context);
    }
    GLADloadfunc loader() override {
        return [](const char* name) -> GLADapiproc { return reinterpret_cast<GLADapiproc>(getProcAddress(name)); };
    }
};

template <class F>
F sym(void* lib, const char* name) {
    return reinterpret_cast<F>(dlsym(lib, name));
}

// Tries the EGL device platform (hardware devices before Mesa's software one),
// then the surfaceless platform. Returns nullptr and appends to `why` on failure.
std::unique_ptr<GlContext::Impl> openEgl(std::string& why) {
    void* lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        why += "EGL: cannot open libEGL.so.1 (" + std::string(dlerror()) + "); ";
        return nullptr;
    }
    auto getProc = sym<PFNEGLGETPROCADDRESSPROC>(lib, "eglGetProcAddress");
    auto queryString = sym<PFNEGLQUERYSTRINGPROC>(lib, "eglQueryString");
    auto initialize = sym<PFNEGLINITIALIZEPROC>(lib, "eglInitialize");
    auto bindApi = sym<PFNEGLBINDAPIPROC>(lib, "eglBindAPI");
    auto createContext = sym<PFNEGLCREATECONTEXTPROC>(lib, "eglCreateContext");
    auto makeCurrent = sym<PFNEGLMAKECURRENTPROC>(lib, "eglMakeCurrent");
    auto terminate = sym<PFNEGLTERMINATEPROC>(lib, "eglTerminate");
    auto destroyContext = sym<PFNEGLDESTROYCONTEXTPROC>(lib, "eglDestroyContext");
    if (!getProc || !queryString || !initialize || !bindApi || !createContext || !makeCurrent || !terminate ||
        !destroyContext) {
        why += "EGL: libEGL.so.1 lacks core entry points; ";
        return nullptr;
    }
    const char* clientExts = queryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(getProc("eglGetPlatformDisplayEXT"));
    auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(getProc("eglQueryDevicesEXT"));
    auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(getProc("eglQueryDeviceStringEXT"));
    if (!getPlatformDisplay) {
        why += "EGL: no eglGetPlatformDisplayEXT; ";
        return nullptr;
    }

    struct Candidate {
        EGLenum platform;
        void* nativeDisplay;
        std::string label;
    };
    std::vector<Candidate> candidates;
    if (hasExtension(clientExts, "EGL_EXT_platform_device") && queryDevices) {
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (queryDevices(16, devices, &count) && count > 0) {
            std::vector<Candidate> software;
            for (EGLint i = 0; i < count; ++i) {
                const char* exts = queryDeviceString ? queryDeviceString(devices[i], EGL_EXTENSIONS) : nullptr;
                const bool isSoftware = hasExtension(exts, "EGL_MESA_device_software");
                Candidate c{EGL_PLATFORM_DEVICE_EXT, devices[i],
                            "EGL device " + std::to_string(i) + (isSoftware ? " (software)" : "")};
                (isSoftware ? software : candidates).push_back(c);
            }
            // A GPU must win over Mesa's software device.
            candidates.insert(candidates.end(), software.begin(), software.end());
        }
    }
    if (hasExtension(clientExts, "EGL_MESA_platform_surfaceless"))
        candidates.push_back({EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "EGL surfaceless"});
    if (candidates.empty()) {
        why += "EGL: neither the device nor the surfaceless platform is available; ";
        return nullptr;
    }

    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    for (const auto& c : candidates) {
        EGLDisplay display = getPlatformDisplay(c.platform, c.nativeDisplay, nullptr);
        EGLint major = 0, minor = 0;
        if (display == EGL_NO_DISPLAY || !initialize(display, &major, &minor)) {
            why += c.label + ": eglInitialize failed; ";
            continue;
        }
        const char* displayExts = queryString(display, EGL_EXTENSIONS);
        if (!bindApi(EGL_OPENGL_API) || !hasExtension(displayExts, "EGL_KHR_no_config_context") ||
            !hasExtension(displayExts, "EGL_KHR_surfaceless_context")) {
            why += c.label + ": no desktop GL without a config or surface; ";
            terminate(display);
            continue;
        }
        EGLContext context = createContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, contextAttribs);
        if (context == EGL_NO_CONTEXT) {
            why += c.label + ": no OpenGL 4.5 core context; ";
            terminate(display);
            continue;
        }
        if (!makeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
            why += c.label + ": eglMakeCurrent failed; ";
            destroyContext(display, context);
            terminate(display);
            continue;
        }
        auto impl = std::make_unique<EglImpl>();
        impl->lib = lib;
        impl->display = display;
        impl->context = context;
        impl->terminate = terminate;
        impl->destroyContext = destroyContext;
        impl->makeCurrent = makeCurrent;
        EglImpl::getProcAddress = getProc;
        impl->platform = c.label;
        return impl;
    }
    return nullptr;
}

std::unique_ptr<GlContext::Impl> openOsmesa(std::string& why) {
    void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
    if (!lib) lib = dlopen("libOSMesa.so.6", RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        why += "OSMesa: cannot open libOSMesa.so.8 (" + std::string(dlerror()) + "); ";
        return nullptr;
    }
    auto create = sym<PfnOSMesaCreateContextAttribs>(lib, "OSMesaCreateContextAttribs");
    auto destroy = sym<PfnOSMesaDestroyContext>(lib, "OSMesaDestroyContext");
    auto makeCurrent = sym<PfnOSMesaMakeCurrent>(lib, "OSMesaMakeCurrent");
    auto getProc = sym<PfnOSMesaGetProcAddress>(lib, "OSMesaGetProcAddress");
    if (!create || !destroy || !makeCurrent || !getProc) {
        why += "OSMesa: library lacks OSMesaCreateContextAttribs; ";
        return nullptr;
    }
    const int attribs[] = {kOsmesaFormat, kGlRgba, kOsmesaDepthBits, 24, kOsmesaStencilBits, 0, kOsmesaAccumBits, 0,
                           kOsmesaProfile, kOsmesaCoreProfile, kOsmesaMajor, 4, kOsmesaMinor, 5, 0};
    OSMesaContextHandle ctx = create(attribs, nullptr);
    if (!ctx) {
        why += "OSMesa: no OpenGL 4.5 core context; ";
        return nullptr;
    }
    auto impl = std::make_unique<OsmesaImpl>();
    impl->lib = lib;
    impl->context = ctx;
    impl->destroy = destroy;
    if (!makeCurrent(ctx, impl->pixel, kGlUnsignedByte, 1, 1)) {
        why += "OSMesa: OSMesaMakeCurrent failed; ";
        return nullptr;
    }
    OsmesaImpl::getProcAddress = getProc;
    impl->platform = "OSMesa";
    return impl;
}

#ifndef NDEBUG
// Debug builds (Debug, Sanitize): each GL error is reported as it happens,
// naming the call (KHR_debug, synchronous), not only at the next checkGlError.
// It goes to stderr: a diagnostic for whoever debugs, with no other way out.
// Compiler messages are left out: the failed build's RuntimeFailure carries
// them with file names (gl_util.cpp).
void GLAPIENTRY reportGlDebugMessage(GLenum source, GLenum type, GLuint, GLenum severity, GLsizei length,
                                     const GLchar* message, const void*) {
    if (source == GL_DEBUG_SOURCE_SHADER_COMPILER) return;
    if (type != GL_DEBUG_TYPE_ERROR && severity != GL_DEBUG_SEVERITY_HIGH) return;
    std::fprintf(stderr, "vplpool: GL debug: %.*s\n", length >= 0 ? int(length) : int(std::strlen(message)),
                 message);
}

void enableGlDebugOutput() {
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(reportGlDebugMessage, nullptr);
}
#endif

std::string glString(GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace

GlContext::GlContext(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GlContext::~GlContext() = default;

std::unique_ptr<GlContext> GlContext::create(Backend requested) {
    std::string why;
    std::unique_ptr<Impl> impl;
    Backend used = Backend::Auto;
    if (requested == Backend::Auto || requested == Backend::Egl) {
        impl = openEgl(why);
        used = Backend::Egl;
    }
    if (!impl && (requested == Backend::Auto || requested == Backend::OSMesa)) {
        impl = openOsmesa(why);
        used = Backend::OSMesa;
    }
    if (!impl) throw RuntimeFailure("no OpenGL 4.5 back end could be opened: " + why);

    // glad must be (re)loaded from the back end that is current now.
    if (!gladLoadGL(impl->loader()) || !glGetString) {
        throw RuntimeFailure(std::string("cannot load OpenGL 4.5 entry points through ") + toString(used));
    }
    std::unique_ptr<GlContext> ctx(new GlContext(std::move(impl)));
#ifndef NDEBUG
    enableGlDebugOutput();
#endif
    ctx->info_.backend = used;
    ctx->info_.platform = ctx->impl_->platform;
    ctx->info_.glRenderer = glString(GL_RENDERER);
    ctx->info_.glVendor = glString(GL_VENDOR);
    ctx->info_.glVersion = glString(GL_VERSION);
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45)
        throw RuntimeFailure("OpenGL " + ctx->info_.glVersion + " is older than the 4.5 core profile required");
    DeviceLimits& lim = ctx->info_.limits;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &lim.maxTextureSize);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &lim.maxRenderbufferSize);
    GLint viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
    lim.maxViewportWidth = viewport[0];
    lim.maxViewportHeight = viewport[1];
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &lim.maxArrayTextureLayers);
    return ctx;
}

std::vector<std::string> probeBackends() {
    std::vector<std::string> lines;
    for (Backend b : {Backend::Egl, Backend::OSMesa}) {
        try {
            auto ctx = GlContext::create(b);
            lines.push_back(std::string(toString(b)) + ": " + ctx->info().platform + ", " + ctx->info().glRenderer +
                            ", OpenGL " + ctx->info().glVersion);
        } catch (const RuntimeFailure& e) {
            lines.push_back(std::string(toString(b)) + ": unavailable (" + e.what() + ")");
        }
    }
    return lines;
}

}  // namespace vpl::gpu
