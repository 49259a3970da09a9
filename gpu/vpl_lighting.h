#pragma once
// The indirect bounce's GL objects (RSM targets, VPL shadow atlases, the VPL
// buffer, the programs) and what it carries from frame to frame (the pool, the
// kept RSM, the VPLs last uploaded). The passes that use them are
// Renderer::Impl's (indirect_passes.cpp). Requires a current context.
#include "gpu/gl_util.h"
#include "gpu/scene_gpu.h"
#include "gpu/shaders/host_device_shared.h"
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/stats.h"
#include "pipeline/vpl.h"
#include "pipeline/vpl_lights.h"

#include <cmath>
#include <memory>
#include <optional>
#include <vector>

namespace vpl::gpu {

// What the VPL stages did this frame, for the statistics.
struct IndirectStats {
    PoolCounters pool;
    int shadowMapsDrawn = 0;  // VPL shadow maps drawn: pool.shadowMaps, and in pooled mode those advance() left
    double validationMs = 0;
    bool rsmKept = false;   // the RSM of the frame before (pipeline/effect_plan.h)
    bool vplsKept = false;  // rsm, allsm: the VPLs (allsm: and their shadow maps) of the frame before
    bool vplsUnchanged = false;  // the VPLs uploaded are the frame before's, byte for byte, no shadow map rendered
    bool stepped = false;        // pooled: the pool stepped (a light is on)
};

// Orthonormal frame (tangent, bitangent) around a VPL normal; the shadow-map
// faces are rendered in it and vpl_common.glsl samples in it.
inline void vplFrame(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    const glm::vec3 a = std::abs(n.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    t = glm::normalize(glm::cross(a, n));
    b = glm::cross(n, t);
}

struct VplLighting {
    // Compiles the programs and allocates the targets `settings` ask for;
    // `linearOut` is where the interleaved gather writes (interleave > 1).
    // Throws RuntimeFailure when the VPL shadow maps need more array layers than the device has.
    VplLighting(const RenderSettings& settings, const Texture& linearOut);

    Program rsmProgram, gatherProgram, tiledProgram;
    CasterPrograms vplShadowProgram;
    // Interleave > 1 only. The subsets' k^2 * E (a = 1 where gathered) go to
    // linearOut, which the resolve pass overwrites afterwards: no memory added.
    Program interleaveFilterProgram;
    Framebuffer interleavedFbo;
    Program gatherFloorProgram;  // useGatherFloorForBench only
    Framebuffer rsmFbo;
    Texture rsmPosition, rsmNormal, rsmFlux, rsmDepth;  // 2D arrays, one layer per light view
    std::vector<glm::mat4> rsmClipFromWorld;            // the views of the RSM they hold
    // Whose RSM they hold (the near field reads them): the light's index, its
    // state and the meshes' pose it was drawn for (light -1: none yet).
    struct RsmHeld {
        int light = -1;
        FrameLight state;
        GeometryPose geometry;
    } rsmHeld;
    Framebuffer vplShadowFbo;
    Texture vplShadow;  // 2D array of 3x2-face atlases, one layer per shadowed VPL
    int vplShadowLayers = 0;
    Buffer vplBuffer;
    std::size_t vplBufferCapacity = 0;
    std::unique_ptr<VplPool> pool;
    PoolBudget budget;  // pooled: the pool's capacity shared among the lights (pipeline/vpl_lights.h)
    // Per light: its state when its VPLs were last drawn or stepped (none: it was off).
    std::vector<std::optional<FrameLight>> lastLight;
    GeometryPose lastPose;  // the geometry the VPLs were last drawn over (FrameSetup::pose)
    int countThisFrame = 0;  // VPLs in vplBuffer for the gather
    // Reuse: each light's RSM as read back (kept while the light holds still:
    // pooled mode steps its pool on it again, rsm and allsm draw its VPLs
    // again when another light changed), the VPLs last uploaded, and what the
    // VPL stages reported for them.
    std::vector<RsmData> keptRsm;
    std::vector<GpuVpl> lastGpuVpls;
    IndirectStats lastIndirect;

    // Pool slots whose VPL's shadow map advance() left undrawn; the next render draws them.
    std::vector<int> shadowsPending;
};

}  // namespace vpl::gpu
