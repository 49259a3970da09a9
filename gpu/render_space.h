#pragma once
// Render space: world minus an origin near the scene, so floats keep their
// precision for a scene far from the world origin; and the views each light is
// rendered from in it (shadow maps, the RSM). No GL.
#include "pipeline/frame.h"
#include "pipeline/scene.h"

#include <glm/glm.hpp>

#include <cmath>

#include <utility>
#include <vector>

namespace vpl::gpu {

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

inline glm::vec3 anyPerpendicular(const glm::vec3& d) {
    return std::abs(d.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
}

struct RenderSpace {
    // The multiple of a power of two of at least 4x the scene's radius nearest
    // to the bounds' centre (0 for a scene around the world origin, exact to
    // subtract). Vertices, lights, cameras, the G-buffer, the RSM and the VPLs
    // are all in render space.
    glm::dvec3 origin{0.0};
    Bounds bounds;       // the scene's bounds in render space
    float radius = 1.f;  // their radius (1 for an empty scene): what planes, biases and the clamp scale with

    explicit RenderSpace(const Bounds& sceneBounds);
    FrameSetup toRenderSpace(const FrameSetup& worldFrame) const;
    // Near and far planes that enclose the scene as seen from `eye`.
    std::pair<float, float> depthRange(const glm::vec3& eye) const;
    // The views of a light rendered at `size` texels square.
    LightViews lightViews(const FrameLight& light, int size) const;
};

}  // namespace vpl::gpu
