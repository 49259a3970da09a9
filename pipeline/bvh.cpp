#include "pipeline/bvh.h"

#include "pipeline/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace vpl {

namespace {

struct Box {
    glm::vec3 lo{std::numeric_limits<float>::max()};
    glm::vec3 hi{-std::numeric_limits<float>::max()};
    void grow(const glm::vec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void grow(const Box& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    bool empty() const { return lo.x > hi.x; }
    float area() const {
        if (empty()) return 0.f;
        const glm::vec3 d = hi - lo;
        return 2.f * (d.x * d.y + d.y * d.z + d.z * d.x);
    }
};

struct Item {
    Box box;
    glm::vec3 centroid{0.f};
    int triangle = 0;  // into the input's triangles
};

constexpr int kBins = 12;

struct Builder {
    std::vector<Item>& items;
    std::vector<BvhNode>& nodes;
    int maxLeaf;
    int depth = 0;

    // Fills nodes[node] from items[begin, end).
    void build(int node, int begin, int end, int level) {
        depth = std::max(depth, level);
        Box bounds, centroids;
        for (int i = begin; i < end; ++i) {
            bounds.grow(items[i].box);
            centroids.grow(items[i].centroid);
        }
        nodes[node].lo = bounds.lo;
        nodes[node].hi = bounds.hi;
        const int n = end - begin;
        auto leaf = [&] {
            nodes[node].first = begin;
            nodes[node].count = n;
        };
        // The walk's stack holds one entry per level: past the limit, a leaf of what is left.
        if (n <= maxLeaf || level >= kBvhMaxDepth) return leaf();
        // Binned SAH over all three axes (Wald 2007): cost = area * count on each side.
        float bestCost = std::numeric_limits<float>::max();
        int bestAxis = -1, bestSplit = 0;
        for (int axis = 0; axis < 3; ++axis) {
            const float lo = centroids.lo[axis], extent = centroids.hi[axis] - lo;
            if (!(extent > 0.f)) continue;
            std::array<Box, kBins> binBox;
            std::array<int, kBins> binCount{};
            for (int i = begin; i < end; ++i) {
                const int b = std::min(kBins - 1, int((items[i].centroid[axis] - lo) / extent * kBins));
                binBox[b].grow(items[i].box);
                ++binCount[b];
            }
            std::array<float, kBins> rightArea{};
            std::array<int, kBins> rightCount{};
            Box acc;
            int count = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.grow(binBox[b]);
                count += binCount[b];
                rightArea[b] = acc.area();
                rightCount[b] = count;
            }
            acc = Box();
            count = 0;
            for (int b = 0; b + 1 < kBins; ++b) {
                acc.grow(binBox[b]);
                count += binCount[b];
                if (count == 0 || rightCount[b + 1] == 0) continue;
                const float cost = acc.area() * float(count) + rightArea[b + 1] * float(rightCount[b + 1]);
                if (cost < bestCost) bestCost = cost, bestAxis = axis, bestSplit = b + 1;
            }
        }
        int mid = begin + n / 2;
        if (bestAxis < 0) {
            // Every centroid in one point: split in the middle of the list.
        } else {
            // A split that costs more than testing every triangle (traversal cost 1 a node) stays a leaf.
            if (n <= 2 * maxLeaf && bestCost >= bounds.area() * float(n)) return leaf();
            const float lo = centroids.lo[bestAxis], extent = centroids.hi[bestAxis] - lo;
            Item* m = std::partition(items.data() + begin, items.data() + end, [&](const Item& it) {
                return std::min(kBins - 1, int((it.centroid[bestAxis] - lo) / extent * kBins)) < bestSplit;
            });
            mid = int(m - items.data());
        }
        const int children = int(nodes.size());
        nodes.emplace_back();
        nodes.emplace_back();
        nodes[node].first = children;
        nodes[node].count = 0;
        build(children, begin, mid, level + 1);
        build(children + 1, mid, end, level + 1);
    }
};

bool hitBox(const BvhNode& n, const glm::vec3& origin, const glm::vec3& inv, float tMin, float tMax) {
    const glm::vec3 a = (n.lo - origin) * inv, b = (n.hi - origin) * inv;
    const glm::vec3 near = glm::min(a, b), far = glm::max(a, b);
    const float t0 = std::max(std::max(near.x, near.y), std::max(near.z, tMin));
    const float t1 = std::min(std::min(far.x, far.y), std::min(far.z, tMax));
    return t0 <= t1;
}

}  // namespace

Bvh buildBvh(const std::vector<glm::vec3>& corners, int maxLeafTriangles) {
    Bvh bvh;
    std::vector<Item> items;
    const std::size_t triangles = corners.size() / 3;
    items.reserve(triangles);
    for (std::size_t t = 0; t < triangles; ++t) {
        const glm::vec3 &a = corners[t * 3], &b = corners[t * 3 + 1], &c = corners[t * 3 + 2];
        if (!isFinite(a) || !isFinite(b) || !isFinite(c)) continue;
        const glm::vec3 n = glm::cross(b - a, c - a);
        if (!(glm::dot(n, n) > 0.f)) continue;  // no area: no hit
        Item it;
        it.box.grow(a);
        it.box.grow(b);
        it.box.grow(c);
        it.centroid = (a + b + c) / 3.f;
        it.triangle = int(t);
        items.push_back(it);
    }
    if (items.empty()) return bvh;
    bvh.nodes.reserve(2 * items.size());
    bvh.nodes.emplace_back();
    Builder builder{items, bvh.nodes, std::max(maxLeafTriangles, 1)};
    builder.build(0, 0, int(items.size()), 1);
    bvh.depth = builder.depth;
    bvh.triangles.reserve(items.size());
    for (const Item& it : items) {
        const glm::vec3 &a = corners[std::size_t(it.triangle) * 3], &b = corners[std::size_t(it.triangle) * 3 + 1],
                        &c = corners[std::size_t(it.triangle) * 3 + 2];
        bvh.triangles.push_back({glm::vec4(a, 0.f), glm::vec4(b - a, 0.f), glm::vec4(c - a, 0.f)});
    }
    return bvh;
}

bool closestHit(const Bvh& bvh, const glm::vec3& origin, const glm::vec3& dir, float tMin, float tMax, float& t,
                int& triangle) {
    if (bvh.nodes.empty()) return false;
    // 1/0 gives an infinity, which the slab test handles (IEEE: no trap).
    const glm::vec3 inv(1.f / dir.x, 1.f / dir.y, 1.f / dir.z);
    int stack[kBvhMaxDepth + 1];
    int top = 0;
    stack[top++] = 0;
    bool hit = false;
    float best = tMax;
    while (top > 0) {
        const BvhNode& n = bvh.nodes[std::size_t(stack[--top])];
        if (!hitBox(n, origin, inv, tMin, best)) continue;
        if (n.count == 0) {
            stack[top++] = n.first + 1;
            stack[top++] = n.first;
            continue;
        }
        for (int i = n.first; i < n.first + n.count; ++i) {
            const BvhTriangle& tri = bvh.triangles[std::size_t(i)];
            const glm::vec3 e1(tri.e1), e2(tri.e2);
            const glm::vec3 p = glm::cross(dir, e2);
            const float det = glm::dot(e1, p);
            if (det == 0.f) continue;
            const float invDet = 1.f / det;
            const glm::vec3 s = origin - glm::vec3(tri.v0);
            const float u = glm::dot(s, p) * invDet;
            if (u < 0.f || u > 1.f) continue;
            const glm::vec3 q = glm::cross(s, e1);
            const float v = glm::dot(dir, q) * invDet;
            if (v < 0.f || u + v > 1.f) continue;
            const float d = glm::dot(e2, q) * invDet;
            if (d > tMin && d < best) {
                best = d;
                triangle = i;
                hit = true;
            }
        }
    }
    if (hit) t = best;
    return hit;
}

}  // namespace vpl
