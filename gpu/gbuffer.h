#pragma once
// The G-buffer: per pixel the surface's render-space position (w: 1 where
// geometry), shading normal, albedo and emission, drawn with each material.
// A second one holds the blend layer: per pixel the nearest alphaMode BLEND
// surface in front of the first's (its normal's w: the surface's coverage,
// base colour alpha). Requires a current context.
#include "gpu/gl_util.h"
#include "gpu/scene_gpu.h"
#include "pipeline/frame.h"

namespace vpl::gpu {

struct GBuffer {
    // Throws RuntimeFailure for a size outside GL_MAX_TEXTURE_SIZE.
    GBuffer(int width, int height);
    // The scene's surfaces but the BLEND ones.
    void render(const FrameSetup& frame, const SceneGpu& scene) const;
    // The nearest BLEND surface per pixel in front of `opaque`'s (its depth copied first).
    void renderBlendLayer(const FrameSetup& frame, const SceneGpu& scene, const GBuffer& opaque) const;

    int width, height;
    Program program;
    // Binds and clears the colour targets and sets the camera and layer uniforms.
    void begin(const FrameSetup& frame, bool blendLayer) const;
    Framebuffer fbo;
    // Half floats only where values are bounded: unit normals, albedo in [0, 1].
    // Emission (KHR_materials_emissive_strength) can exceed half-float range (65504).
    Texture position, normal, albedo, emission, depth;
};

}  // namespace vpl::gpu
