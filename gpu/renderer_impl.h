#pragma once
// Internals of gpu::Renderer, shared by its translation units (not installed,
// not included outside gpu/). One rule gives a pass its form: a pass that
// reads only its own GL objects and the scene is a method of the class that
// owns them (GBuffer::render, LightShadows::render); a pass that reads other
// passes' targets is an Impl method in a file of its own (direct light, the
// indirect sources and gather, the near field, the volume, the resolve), so
// that what it reads stays visible in the Impl. Each pass's GL objects live with it:
//   render_space.h   render space (an origin near the scene) and light views; no GL
//   scene_gpu.h      the scene's buffers and textures, and drawing them
//   light_shadows.h  the lights' shadow maps
//   gbuffer.h        the G-buffer
//   vpl_lighting.h   the indirect bounce's targets, programs, VPL buffer and pool
//   near_field.h     the near field's BVH and program (near_field_rays > 0)
// and the Impl below holds them with the rest:
//   renderer.cpp          frame orchestration: pass order, timing, resolve, read-back
//   render_resources.cpp  the reflected-light and resolve targets
//   direct_passes.cpp     direct light
//   indirect_passes.cpp   RSM, VPL sampling and the pool, VPL shadow maps, gathering
//   near_field_pass.cpp   the near field the gathers' clamp leaves out
//   volume_pass.cpp       the volume's 3D texture, in-scattering, attenuation uniforms
#include "gpu/gbuffer.h"
#include "gpu/gl_util.h"
#include "gpu/light_shadows.h"
#include "gpu/near_field.h"
#include "gpu/pass_state.h"
#include "gpu/render_space.h"
#include "gpu/render_targets.h"
#include "gpu/renderer.h"
#include "gpu/scene_gpu.h"
#include "gpu/shaders/host_device_shared.h"
#include "gpu/vpl_lighting.h"
#include "pipeline/effect_plan.h"
#include "pipeline/error.h"
#include "pipeline/vpl.h"

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vpl::gpu {

// Pass order for timings; the stats columns follow it. Validation runs on the
// CPU (wall time); every other pass is timed on the GPU.
enum Pass { kPassShadow, kPassRsm, kPassValidation, kPassVplShadow, kPassGBuffer, kPassDirect, kPassIndirect,
            kPassResolve, kPassCount };
inline constexpr const char* kPassNames[kPassCount] = {"shadow", "rsm", "validation", "vpl_shadow", "gbuffer",
                                                       "direct", "indirect", "resolve"};

struct Renderer::Impl {
    const Scene& scene;
    RenderSettings settings;
    int width, height;

    // Declared in construction order: the G-buffer refuses a frame too large before anything is uploaded.
    RenderSpace space;
    GBuffer gbuffer;
    SceneGpu sceneGpu;
    LightShadows lightShadows;

    // The blend layer (alphaMode BLEND; gbuffer.h), when the scene has one:
    // its G-buffer and the direct light it reflects, composited by the resolve.
    std::optional<GBuffer> blendLayer;

    // --- render_resources.cpp: the targets passes share ---------------------
    VertexArray emptyVao;
    Framebuffer reflectedFbo;
    // Reflected light: direct, then the indirect bounce added; alpha: on a shadow
    // catcher, its unshadowed direct light's luminance (direct_light.frag.glsl).
    Texture reflected;
    Framebuffer blendReflectedFbo;
    Texture blendReflected;  // the blend layer's reflected light (direct only)
    Framebuffer resolveFbo;
    Texture linearOut, displayOut;
    Texture makeTarget(GLenum format) const { return gpu::makeTarget(format, width, height); }
    void createTargets();

    // --- direct_passes.cpp: direct light --------------------------------------
    Program directProgram;
    // Clears the reflected-light buffer and adds every light's direct light;
    // the same for the blend layer, when there is one.
    void renderDirect(const FrameSetup& frame);
    void lightSurfaces(const FrameSetup& frame, const GBuffer& surfaces, const Framebuffer& target);

    // --- indirect_passes.cpp: RSM, VPLs, pool, gathering -------------------
    std::optional<VplLighting> bounce;  // modes rsm, pooled, allsm
    bool cullCasters = true;            // Renderer::setCasterCulling
    int vplCountThisFrame() const { return bounce ? bounce->countThisFrame : 0; }
    // Renders a light's RSM (frame.lights[lightIndex], over the meshes in `pose`) into the RSM targets.
    void drawRsm(const FrameLight& light, int lightIndex, const GeometryPose& pose);
    // Whether the RSM targets hold that light's RSM, drawn for it as it is now over `pose`.
    bool rsmHeldIs(const FrameLight& light, int lightIndex, const GeometryPose& pose) const;
    // drawRsm, and the RSM read back.
    RsmData renderRsm(const FrameLight& light, int lightIndex, const GeometryPose& pose);
    void beginVplShadows();
    // Renders the five hemisphere faces of a VPL's shadow atlas into `layer`.
    void renderVplShadow(const Vpl& v, int layer);
    void uploadVpls(const std::vector<GpuVpl>& vpls);
    static GpuVpl toGpu(const Vpl& v, int layer);
    // The gathers' uniforms but the chunk's own (uVplCount, uVplBase: gatherIndirect sets those per chunk).
    void setGatherUniforms(const Program& p) const;
    // The RSMs of the lights that are on, VPL selection (per mode, the VPLs
    // shared among the lights) and VPL shadow maps; uploads this frame's VPLs.
    // Keeps each light's RSM and (rsm, allsm) the VPLs where `reuse` says so. Without
    // `draw` (advance(), pooled mode) it steps the pool only: the added VPLs'
    // shadow maps wait in bounce->shadowsPending, and nothing is uploaded.
    IndirectStats renderIndirectSources(const FrameSetup& frame, const FrameReuse& reuse, bool draw);
    // Adds albedo/pi * VPL irradiance to the reflected-light buffer, and the
    // near field (if on) of every light that is on; the interleaved
    // filter measures depth from the frame's camera (render space).
    void gatherIndirect(int count, const FrameSetup& frame);
    void filterInterleaved(const glm::vec3& eye);
    // render.near_field_rays > 0: the light the clamp removes, traced over at
    // most the clamp distance (near_field.frag.glsl), added where the gather's went.
    std::optional<NearField> nearField;
    // The near field of frame.lights[lightIndex], whose RSM the RSM targets hold.
    void addNearField(const FrameLight& light, std::size_t lightIndex);

    // --- environment_background.cpp: the environment behind the scene ------
    // (render.background: environment; none: nothing is created)
    Texture environmentTexture;  // GL_RGB32F equirectangular, nearest: the reference's texels
    bool environmentOn = false;
    void createEnvironmentResources();
    void setResolveEnvironmentUniforms(const FrameSetup& frame) const;

    // --- volume_pass.cpp: the scene's volume (none: nothing is created) ----
    Program volumeProgram;
    Texture volumeDensity;  // GL_R32F 3D texture of the dense grid
    Framebuffer volumeFbo;
    Texture volumeScatter;  // in-scattered radiance, summed over lights
    bool volumeOn = false;
    void createVolumeResources();
    // uVolumeOn, and with it the grid's uniforms and texture unit.
    void setVolumeUniforms(const Program& p) const;
    void renderVolumeScatter(const FrameSetup& frame);
    void setResolveVolumeUniforms(const FrameSetup& frame) const;

    // --- renderer.cpp: orchestration ---------------------------------------
    Program resolveProgram;
    // Two GL_TIMESTAMP queries per pass (start, end): llvmpipe reports a bogus
    // GL_TIME_ELAPSED for the first pass of a context.
    std::array<Query, 2 * kPassCount> queries;
    std::array<bool, kPassCount> passUsed{};
    std::array<bool, kPassCount> passRan{}, passReused{};  // for the statistics (passes_run, passes_reused)
    Pass openPass = kPassCount;
    int framesRendered = 0;
    // The frame rendered last (world space, as given), whose results a frame may keep.
    FrameSetup lastFrame;
    bool hasLastFrame = false;
    // The G-buffer, direct-light and resolve targets hold lastFrame's image (false after advance()).
    bool targetsCurrent = false;

    Impl(const Scene& s, const RenderSettings& rs, int w, int h)
        : scene(s), settings(rs), width(w), height(h), space(s.bounds), gbuffer(w, h), sceneGpu(s, space.origin) {}
    void begin(Pass p);
    void end();
    // One timed pass that does its work whenever it is called: begin, work, end, counted as run.
    template <class Work>
    void runPass(Pass p, Work&& work) {
        begin(p);
        work();
        end();
        passRan[p] = true;
    }
    void resolve(const FrameSetup& frame);
    // Reads the resolve targets back into `out` (linear RGB, display RGBA8), top row first.
    void readBack(RenderedFrame& out);
    // Clears the pass flags and returns what the frame may keep from the last (none of the
    // image after advance()); the last frame's results count as gone until this one completes.
    FrameReuse beginFrame(const FrameSetup& worldFrame);
    RenderedFrame render(const FrameSetup& worldFrame);
    RenderedFrame advance(const FrameSetup& worldFrame);
    RenderedFrame reexpose(const FrameSetup& worldFrame, float exposureEv);
    // Timings, passes run and kept, and the VPL statistics into `out`; counts the frame.
    void finishFrame(RenderedFrame& out, const IndirectStats& indirect);
};

}  // namespace vpl::gpu
