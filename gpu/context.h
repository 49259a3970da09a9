#pragma once
// A headless OpenGL 4.5 core context from EGL (device platform first, then
// Mesa's surfaceless platform) or OSMesa, chosen at run time. libEGL and
// libOSMesa are opened with dlopen, so the binary starts where either is
// missing; GL entry points are loaded through glad from the chosen back end.
// Only one context exists at a time (glad's function pointers are global).
#include "pipeline/config.h"
#include "pipeline/render_limits.h"

#include <memory>
#include <string>
#include <vector>

namespace vpl::gpu {

struct ContextInfo {
    Backend backend = Backend::Auto;  // the one actually used (Egl or OSMesa)
    std::string platform;             // "EGL device 0 (NVIDIA)", "EGL surfaceless", "OSMesa"
    std::string glRenderer, glVendor, glVersion;
    DeviceLimits limits;              // what a render must fit (checkRenderFits)
};

class GlContext {
public:
    // Opens the requested back end (Auto: EGL, then OSMesa). Throws
    // RuntimeFailure listing why each tried back end failed.
    static std::unique_ptr<GlContext> create(Backend requested);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    const ContextInfo& info() const { return info_; }

    struct Impl;

private:
    explicit GlContext(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
    ContextInfo info_;
};

// For --version: each back end and either its GL_RENDERER or why it failed.
std::vector<std::string> probeBackends();

}  // namespace vpl::gpu
