#pragma once
// Internals of gpu::Renderer, shared by its translation units (not installed,
// not included outside gpu/):
//   renderer.cpp          frame orchestration: pass order, timing, read-back
//   render_resources.cpp  render targets, scene upload, drawing with materials
//   direct_passes.cpp     light views, light shadow maps, G-buffer, direct light
//   indirect_passes.cpp   RSM, VPL sampling and the pool, VPL shadow maps, gathering
//   volume_pass.cpp       the volume's 3D texture, in-scattering, attenuation uniforms
#include "gpu/gl_util.h"
#include "gpu/pass_state.h"
#include "gpu/renderer.h"
#include "gpu/shaders/host_device_shared.h"
#include "pipeline/effect_plan.h"
#include "pipeline/error.h"
#include "pipeline/vpl.h"

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace vpl::gpu {

inline constexpr int kVertexFloats = 14;  // position 3, normal 3, tangent 4, uv0 2, uv1 2

// Pass order for timings; the stats columns follow it. Validation runs on the
// CPU (wall time); every other pass is timed on the GPU.
enum Pass { kPassShadow, kPassRsm, kPassValidation, kPassVplShadow, kPassGBuffer, kPassDirect, kPassIndirect,
            kPassResolve, kPassCount };
inline constexpr const char* kPassNames[kPassCount] = {"shadow", "rsm", "validation", "vpl_shadow", "gbuffer",
                                                       "direct", "indirect", "resolve"};

// The views a light is rendered from: one perspective or orthographic view,
// or six cube faces for point lights and spots too wide for one frustum.
struct LightViews {
    std::vector<glm::mat4> clipFromWorld;
    std::vector<glm::vec3> axis;   // forward axis per view
    bool cube = false;
    bool ortho = false;
    float texelAtUnitDist = 0.f;   // per texel of `size`; ortho: absolute
    float planeTexelArea = 0.f;    // area of one texel on the plane at distance 1 (ortho: world area)
};

// Cube faces as glm::lookAt targets and ups (+X, -X, +Y, -Y, +Z, -Z), the GL
// cube-map face order; VPL shadow atlases use the first five in a VPL's frame.
inline constexpr glm::vec3 kCubeTargets[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
inline constexpr glm::vec3 kCubeUps[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};

// A shadow pass's two programs: the plain one for opaque casters and the one
// that tests alpha masks (shader files *_masked.*.glsl), drawn only for masked
// primitives: a fragment shader that may discard costs llvmpipe its early
// depth test (light shadow maps 2.5 -> 16.5 ms a frame on the default render
// when every caster went through it). Uniforms both programs share go to both.
struct CasterPrograms {
    Program opaque, masked;
    template <class T>
    void set(const char* name, const T& value) const {
        opaque.set(name, value);
        masked.set(name, value);
    }
};

struct GpuPrimitive {
    VertexArray vao;
    Buffer vertices, indices;
    GLsizei indexCount = 0;
    int material = -1;
};

// A light's shadow map; kept across frames and re-rendered only when the light moves.
struct ShadowMap {
    int kind = SHADOW_NONE;  // SHADOW_2D or SHADOW_CUBE once allocated (host_device_shared.h)
    Texture depth;        // 2D depth, or cube depth used while rendering the cube
    Texture distance;     // cube only: R32F distance to the light
    Framebuffer fbo;
    glm::mat4 clipFromWorld{1.f};
    float texelAtUnitDist = 0.f;
    bool ortho = false;
    bool valid = false;
    FrameLight renderedFor;
};

// What the VPL stages did this frame, for the statistics.
struct IndirectStats {
    int poolSize = 0, added = 0, removedOccluded = 0, removedAged = 0, shadowMaps = 0, unpooled = 0;
    int shadowMapsDrawn = 0;  // VPL shadow maps drawn: shadowMaps, and in pooled mode those advance() left
    double meanAge = 0, maxAge = 0, totalFlux = 0;
    double validationMs = 0;
    bool rsmKept = false;   // the RSM of the frame before (pipeline/effect_plan.h)
    bool vplsKept = false;  // rsm, allsm: the VPLs (allsm: and their shadow maps) of the frame before
    bool vplsUnchanged = false;  // the VPLs uploaded are the frame before's, byte for byte, no shadow map rendered
    bool stepped = false;        // pooled: the pool stepped (a light is on)
};

inline glm::vec3 anyPerpendicular(const glm::vec3& d) {
    return std::abs(d.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
}

// Orthonormal frame (tangent, bitangent) around a VPL normal; the shadow-map
// faces are rendered in it and vpl_common.glsl samples in it.
inline void vplFrame(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    const glm::vec3 a = std::abs(n.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    t = glm::normalize(glm::cross(a, n));
    b = glm::cross(n, t);
}

// Throw RuntimeFailure naming `what` / `where`.
void checkFramebuffer(GLuint fbo, const char* what);
void checkGlError(const char* where);
Framebuffer makeFbo();

struct Renderer::Impl {
    const Scene& scene;
    RenderSettings settings;
    int width, height;

    // Render space: world minus `origin`, the multiple of a power of two of
    // at least 4x the scene's radius nearest to the bounds' centre (0 for a
    // scene around the world origin, exact to subtract). Vertices, lights,
    // cameras, the G-buffer, the RSM and the VPLs are all in it, so floats
    // keep their precision for a scene far from the world origin.
    glm::dvec3 origin{0.0};
    Bounds bounds;       // the scene's bounds in render space
    float radius = 1.f;  // their radius (1 for an empty scene): what planes, biases and the clamp scale with
    void chooseRenderSpace();
    FrameSetup toRenderSpace(const FrameSetup& worldFrame) const;

    // --- render_resources.cpp: targets, scene upload, drawing -------------
    std::vector<GpuPrimitive> primitives;
    std::vector<Texture> textures;        // index as Scene::textures; colour textures in sRGB
    std::vector<Texture> linearTextures;  // same images uploaded as linear (normal maps)
    VertexArray emptyVao;
    Framebuffer gbufferFbo;
    Texture gPosition, gNormal, gAlbedo, gEmission, gDepth;
    Framebuffer reflectedFbo;
    Texture reflected;
    Framebuffer resolveFbo;
    Texture linearOut, displayOut;

    Texture makeTarget(GLenum format);
    static Texture makeArray(GLenum format, int w, int h, int layers, GLenum filter);
    void createTargets();
    void uploadTextures();
    void uploadGeometry();
    // Every primitive, with the G-buffer program's materials bound.
    void drawSceneWithMaterials();
    // Every primitive for a shadow pass whose opaque program is in use: the
    // opaque ones with it, then the alpha-masked ones with the masked program
    // and their base colour bound, so the mask's holes cast no shadow (light
    // shadow maps, VPL shadow maps). Leaves the opaque program in use.
    void drawShadowCasters(const CasterPrograms& p);
    // The material of primitive material index `index` (-1 or out of range: glTF's default).
    const Material& materialAt(int index) const;
    // The uniforms and texture unit 0 of materialBaseColor() (material.glsl) on `p`.
    void bindBaseColor(const Program& p, const Material& m);
    // Material uniforms and texture units of the G-buffer program.
    void bindMaterial(int index);
    void bindTextureSlot(const char* prefix, int unit, const TextureRef& ref, bool linear);
    // Near and far planes that enclose the scene as seen from `eye`.
    std::pair<float, float> depthRange(const glm::vec3& eye) const;

    // --- direct_passes.cpp: shadow maps, G-buffer, direct light -----------
    Program gbufferProgram, directProgram;
    CasterPrograms shadowProgram;
    std::vector<ShadowMap> shadowMaps;  // one per frame light

    LightViews lightViews(const FrameLight& light, int size) const;
    void setLightUniforms(const Program& p, const FrameLight& l) const;
    // The light's uniforms, its shadow map's (uShadow*), and the map on texture unit 3 (2D) or 4 (cube).
    void setLightAndShadow(const Program& p, const FrameLight& l, const ShadowMap& sm) const;
    void allocateShadow(ShadowMap& sm, int kind);
    // Renders the light's shadow map, or keeps the one last drawn when the light's
    // pose is the same (keepsShadowMap) and reuse is on.
    void updateShadow(ShadowMap& sm, const FrameLight& light);
    int shadowMapsDrawn = 0, shadowMapsKept = 0;  // this frame's, for the statistics
    void renderShadowMaps(const FrameSetup& frame);
    void renderGBuffer(const FrameSetup& frame);
    // Clears the reflected-light buffer and adds every light's direct light.
    void renderDirect(const FrameSetup& frame);

    // --- indirect_passes.cpp: RSM, VPLs, pool, gathering -------------------
    Program rsmProgram, gatherProgram, tiledProgram;
    CasterPrograms vplShadowProgram;
    // Interleave > 1 only. The subsets' k^2 * E (a = 1 where gathered) go to
    // linearOut, which the resolve pass overwrites afterwards: no memory added.
    Program interleaveFilterProgram;
    Framebuffer interleavedFbo;
    Program gatherFloorProgram;  // useGatherFloorForBench only
    Framebuffer rsmFbo;
    Texture rsmPosition, rsmNormal, rsmFlux, rsmDepth;  // 2D arrays, one layer per light view
    Framebuffer vplShadowFbo;
    Texture vplShadow;  // 2D array of 3x2-face atlases, one layer per shadowed VPL
    int vplShadowLayers = 0;
    Buffer vplBuffer;
    std::size_t vplBufferCapacity = 0;
    std::unique_ptr<VplPool> pool;
    FrameLight lastPrimary;
    bool hasLastPrimary = false;
    int vplCountThisFrame = 0;
    // Reuse: the primary light's RSM as read back (pooled mode steps its pool
    // on it again while the light holds still), the VPLs last uploaded, and
    // what the VPL stages reported for them.
    RsmData keptRsm;
    std::vector<GpuVpl> lastGpuVpls;
    IndirectStats lastIndirect;

    void createIndirectResources();
    // Renders the primary light's RSM and reads it back.
    RsmData renderRsm(const FrameLight& light);
    void beginVplShadows();
    // Renders the five hemisphere faces of a VPL's shadow atlas into `layer`.
    void renderVplShadow(const Vpl& v, int layer);
    void uploadVpls(const std::vector<GpuVpl>& vpls);
    static GpuVpl toGpu(const Vpl& v, int layer);
    void setGatherUniforms(const Program& p, int count) const;
    // RSM, VPL selection (per mode) and VPL shadow maps; uploads this frame's VPLs.
    // Keeps the RSM and (rsm, allsm) the VPLs where `reuse` says so. Without
    // `draw` (advance(), pooled mode) it steps the pool only: the added VPLs'
    // shadow maps wait in vplShadowsPending, and nothing is uploaded.
    IndirectStats renderIndirectSources(const FrameSetup& frame, const FrameReuse& reuse, bool draw);
    // Pool slots whose VPL's shadow map advance() left undrawn; the next render draws them.
    std::vector<int> vplShadowsPending;
    // Adds albedo/pi * VPL irradiance to the reflected-light buffer; `eye`
    // (render space) is what the interleaved filter measures depth from.
    void gatherIndirect(int count, const glm::vec3& eye);
    void filterInterleaved(const glm::vec3& eye);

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

    Impl(const Scene& s, const RenderSettings& rs, int w, int h) : scene(s), settings(rs), width(w), height(h) {}
    void begin(Pass p);
    void end();
    void resolve(const FrameSetup& frame);
    // Reads the resolve targets back into `out` (linear RGB, display RGBA8), top row first.
    void readBack(RenderedFrame& out);
    RenderedFrame render(const FrameSetup& worldFrame);
    RenderedFrame advance(const FrameSetup& worldFrame);
    // Timings, passes run and kept, and the VPL statistics into `out`; counts the frame.
    void finishFrame(RenderedFrame& out, const IndirectStats& indirect);
};

}  // namespace vpl::gpu
