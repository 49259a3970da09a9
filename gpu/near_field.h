#pragma once
// The near-field pass's GL objects: the scene's triangles in a BVH
// (pipeline/bvh.h) as two texture buffers, and the program that traces the
// light the VPL gathers' clamp removes (near_field.frag.glsl says how).
// Created only when render.near_field_rays > 0. Requires a current context.
#include "gpu/gl_util.h"
#include "pipeline/scene.h"

#include <glm/glm.hpp>

#include <cstddef>

namespace vpl::gpu {

struct NearField {
    // The BVH over every primitive's triangles, positions minus `origin` (render
    // space, as SceneGpu uploads them). Throws RuntimeFailure when the device's
    // texture buffers cannot hold it.
    NearField(const Scene& scene, const glm::dvec3& origin);

    Program program;
    Buffer nodeData, triangleData;
    Texture nodes, triangles;  // GL_TEXTURE_BUFFER, RGBA32F
    std::size_t triangleCount = 0;
};

}  // namespace vpl::gpu
