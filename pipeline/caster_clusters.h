#pragma once
// Shadow casters in spatial clusters, so a shadow pass draws only the clusters
// a view can see. A VPL's shadow atlas is five 90-degree faces, and every face
// drew the whole scene: on llvmpipe, vertex work and triangle setup for five
// copies of the mesh (the statue scan: 6.7 ms a VPL). A cluster whose bounding
// sphere lies wholly outside a face's frustum puts no fragment in it, and one
// wholly below the VPL's horizon cut only fills texels no gather reads, so
// skipping them leaves every texel that is read exactly as it was: a depth-only
// pass keeps the least depth per texel whatever order the triangles come in.
// Pure geometry: no GL.
#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace vpl {

struct CasterCluster {
    std::uint32_t firstIndex = 0;  // into ClusteredTriangles::indices
    std::uint32_t indexCount = 0;  // a multiple of 3
    glm::vec3 center{0.f};
    float radius = 0.f;  // holds every vertex of the cluster, with a margin for rounding
};

struct ClusteredTriangles {
    std::vector<std::uint32_t> indices;  // the input's triangles, reordered cluster by cluster
    std::vector<CasterCluster> clusters;
};

// The triangles of `indices` (a triangle list into `positions`) sorted along a
// Morton curve of their centroids and cut at octree cell boundaries into
// clusters of at most `trianglesPerCluster` (at least 1). Triangles with an index out of range or a
// non-finite vertex are kept, in a last cluster that is never culled (radius
// infinite), so nothing the GPU would draw is lost. A trailing partial triangle
// (indices.size() not a multiple of 3) is dropped, as GL drops it.
ClusteredTriangles clusterTriangles(const std::vector<glm::vec3>& positions,
                                    const std::vector<std::uint32_t>& indices, int trianglesPerCluster);

// The six planes of a clip transform's view volume (-w <= x, y, z <= w), each
// normalised with its inside where dot(n, p) + d >= 0 (Gribb and Hartmann).
struct Frustum {
    std::array<glm::vec4, 6> planes{};
    float slack = 0.f;  // rounding allowance of the planes, in world units
};
Frustum frustumFromClip(const glm::mat4& clipFromWorld);

// False only when the sphere lies wholly outside one of the frustum's planes,
// by more than the planes' rounding: then no point of it can be drawn.
bool mayBeVisible(const Frustum& f, const glm::vec3& center, float radius);

// A shadow view: a frustum and, optionally, a horizon. A VPL's atlas is read
// only towards receivers above its tangent plane, and a lookup there lands at
// most a few texels below it (vpl_common.glsl: the receiver's normal offset and
// the 2 x 2 filter), so what lies wholly further below than `horizonCut`
// (radians under the plane through `apex` with normal `up`) is never read, and
// a cluster there may be left out too.
struct CasterView {
    Frustum frustum;
    bool horizon = false;
    glm::vec3 apex{0.f}, up{0.f, 0.f, 1.f};
    float horizonCut = 0.f;
};

// False only when the sphere lies wholly outside the frustum, or wholly below
// the horizon's cut: then no texel the view's readers read can hold it.
bool mayBeVisible(const CasterView& v, const glm::vec3& center, float radius);

// The clusters of `c` that `v` may see, as merged index ranges: runs of
// neighbouring visible clusters become one range. `first` holds byte offsets
// (for glMultiDrawElements with 32-bit indices), `count` index counts.
struct DrawRanges {
    std::vector<std::uint32_t> count;
    std::vector<std::uintptr_t> first;
};
void visibleRanges(const std::vector<CasterCluster>& clusters, const CasterView& v, DrawRanges& out);

}  // namespace vpl
