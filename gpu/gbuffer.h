#pragma once
// The G-buffer: per pixel the surface's render-space position (w: 1 where
// geometry), shading normal, albedo and emission, drawn with each material.
// Requires a current context.
#include "gpu/gl_util.h"
#include "gpu/scene_gpu.h"
#include "pipeline/frame.h"

namespace vpl::gpu {

struct GBuffer {
    // Throws RuntimeFailure for a size outside GL_MAX_TEXTURE_SIZE.
    GBuffer(int width, int height);
    void render(const FrameSetup& frame, const SceneGpu& scene) const;

    int width, height;
    Program program;
    Framebuffer fbo;
    // Half floats only where values are bounded: unit normals, albedo in [0, 1].
    // Emission (KHR_materials_emissive_strength) can exceed half-float range (65504).
    Texture position, normal, albedo, emission, depth;
};

}  // namespace vpl::gpu
