#pragma once
// A bounding volume hierarchy over a triangle soup, laid out for a GPU
// storage buffer: the near-field pass (gpu/near_field.cpp) traces rays no
// longer than the indirect clamp's distance through it. Built on the CPU by
// binned SAH; `closestHit` walks it the way the shader does, so the tests can
// hold the layout against brute force. Pure geometry: no GL.
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace vpl {

// std430-compatible (32 bytes): an interior node's children are nodes
// `first` and `first + 1`; a leaf (count > 0) holds triangles first..first+count-1.
struct BvhNode {
    glm::vec3 lo{0.f};
    std::int32_t first = 0;
    glm::vec3 hi{0.f};
    std::int32_t count = 0;
};
static_assert(sizeof(BvhNode) == 32, "BvhNode is read by GLSL as two vec4s");

// std430-compatible (48 bytes): a vertex and the two edges from it, as
// Moller and Trumbore's test wants them; w unused.
struct BvhTriangle {
    glm::vec4 v0{0.f}, e1{0.f}, e2{0.f};
};
static_assert(sizeof(BvhTriangle) == 48, "BvhTriangle is read by GLSL as three vec4s");

struct Bvh {
    std::vector<BvhNode> nodes;          // nodes[0] is the root; empty when there are no triangles
    std::vector<BvhTriangle> triangles;  // in leaf order
    int depth = 0;                       // the longest root-to-leaf path, in nodes
};

// The hierarchy over `triangles` (each three consecutive points a triangle).
// Degenerate and non-finite triangles are left out: no ray can hit them.
Bvh buildBvh(const std::vector<glm::vec3>& corners, int maxLeafTriangles = 4);

// The nearest hit of the ray origin + t dir with tMin < t < tMax (both faces
// count), or false. `t` receives its distance in units of |dir|, `triangle`
// its index into bvh.triangles.
bool closestHit(const Bvh& bvh, const glm::vec3& origin, const glm::vec3& dir, float tMin, float tMax, float& t,
                int& triangle);

// The deepest stack closestHit's walk can need (the GLSL keeps one of this many entries).
inline constexpr int kBvhMaxDepth = 48;

}  // namespace vpl
