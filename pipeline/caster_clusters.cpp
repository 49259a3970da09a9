#include "pipeline/caster_clusters.h"

#include "pipeline/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace vpl {

namespace {

// Spreads the low 10 bits of x to every third bit.
std::uint32_t spreadBits(std::uint32_t x) {
    x &= 0x3ffu;
    x = (x | (x << 16)) & 0x030000ffu;
    x = (x | (x << 8)) & 0x0300f00fu;
    x = (x | (x << 4)) & 0x030c30c3u;
    x = (x | (x << 2)) & 0x09249249u;
    return x;
}

std::uint32_t morton(const glm::vec3& unit) {
    auto q = [](float v) { return std::uint32_t(std::clamp(v, 0.f, 1.f) * 1023.f); };
    return spreadBits(q(unit.x)) | (spreadBits(q(unit.y)) << 1) | (spreadBits(q(unit.z)) << 2);
}

}  // namespace

ClusteredTriangles clusterTriangles(const std::vector<glm::vec3>& positions,
                                    const std::vector<std::uint32_t>& indices, int trianglesPerCluster) {
    const std::size_t perCluster = std::size_t(std::max(trianglesPerCluster, 1));
    const std::size_t triangles = indices.size() / 3;
    auto valid = [&](std::size_t t) {
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = indices[t * 3 + k];
            if (i >= positions.size() || !isFinite(positions[i])) return false;
        }
        return true;
    };
    auto centroid = [&](std::size_t t) {
        return (positions[indices[t * 3]] + positions[indices[t * 3 + 1]] + positions[indices[t * 3 + 2]]) / 3.f;
    };

    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    std::vector<std::size_t> rest;  // triangles no bound can hold
    std::vector<std::pair<std::uint32_t, std::uint32_t>> order;  // (Morton code, triangle)
    order.reserve(triangles);
    for (std::size_t t = 0; t < triangles; ++t) {
        if (!valid(t)) {
            rest.push_back(t);
            continue;
        }
        const glm::vec3 c = centroid(t);
        lo = glm::min(lo, c), hi = glm::max(hi, c);
        order.emplace_back(0u, std::uint32_t(t));
    }
    // One scale for all three axes: cubic cells, so a flat mesh is not cut along its thin axis.
    const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-30f});
    for (auto& [code, t] : order) code = morton((centroid(t) - lo) / extent);
    std::sort(order.begin(), order.end());  // ties by triangle index: deterministic

    ClusteredTriangles out;
    out.indices.reserve(triangles * 3);
    auto emit = [&](std::size_t begin, std::size_t end) {
        CasterCluster c;
        c.firstIndex = std::uint32_t(out.indices.size());
        glm::vec3 bl(std::numeric_limits<float>::max()), bh(-std::numeric_limits<float>::max());
        for (std::size_t k = begin; k < end; ++k)
            for (int v = 0; v < 3; ++v) {
                const std::uint32_t i = indices[std::size_t(order[k].second) * 3 + v];
                out.indices.push_back(i);
                bl = glm::min(bl, positions[i]), bh = glm::max(bh, positions[i]);
            }
        c.indexCount = std::uint32_t(out.indices.size()) - c.firstIndex;
        c.center = (bl + bh) * 0.5f;
        float r = 0.f;
        for (std::uint32_t k = c.firstIndex; k < c.firstIndex + c.indexCount; ++k)
            r = std::max(r, glm::length(positions[out.indices[k]] - c.center));
        // float rounding of the vertices and of this bound, many times over
        c.radius = r * 1.0001f + 1e-5f * (glm::length(c.center) + r);
        out.clusters.push_back(c);
    };
    // Cut the curve where the codes' highest differing bit changes (an octree
    // cell's boundary), not every N triangles: a run of N codes can straddle
    // two cells far apart.
    std::vector<std::pair<std::size_t, std::size_t>> stack;
    if (!order.empty()) stack.emplace_back(0, order.size());
    while (!stack.empty()) {
        const auto [begin, end] = stack.back();
        stack.pop_back();
        if (end - begin <= perCluster) {
            emit(begin, end);
            continue;
        }
        const std::uint32_t diff = order[begin].first ^ order[end - 1].first;
        std::size_t mid = begin + (end - begin) / 2;  // all codes equal: halve the run
        if (diff != 0) {
            std::uint32_t bit = 1u << 31;
            while (!(diff & bit)) bit >>= 1;
            const auto first = order.begin() + std::ptrdiff_t(begin), last = order.begin() + std::ptrdiff_t(end);
            mid = std::size_t(std::partition_point(first, last, [&](const auto& e) { return !(e.first & bit); }) -
                              order.begin());
        }
        stack.emplace_back(mid, end);  // popped second: clusters stay in curve order
        stack.emplace_back(begin, mid);
    }
    if (!rest.empty()) {
        CasterCluster c;
        c.firstIndex = std::uint32_t(out.indices.size());
        for (std::size_t t : rest)
            for (int v = 0; v < 3; ++v) out.indices.push_back(indices[t * 3 + v]);
        c.indexCount = std::uint32_t(out.indices.size()) - c.firstIndex;
        c.radius = std::numeric_limits<float>::infinity();
        out.clusters.push_back(c);
    }
    return out;
}

Frustum frustumFromClip(const glm::mat4& m) {
    auto row = [&](int r) { return glm::vec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
    const glm::vec4 w = row(3);
    Frustum f;
    f.planes = {w + row(0), w - row(0), w + row(1), w - row(1), w + row(2), w - row(2)};
    float far = 0.f;
    for (glm::vec4& p : f.planes) {
        const float len = glm::length(glm::vec3(p));
        p = len > 0.f && std::isfinite(len) ? p / len : glm::vec4(0, 0, 0, 1);  // a degenerate plane culls nothing
        far = std::max(far, std::abs(p.w));
    }
    f.slack = 1e-4f * (1.f + far);
    return f;
}

bool mayBeVisible(const Frustum& f, const glm::vec3& center, float radius) {
    for (const glm::vec4& p : f.planes)
        if (glm::dot(glm::vec3(p), center) + p.w < -(radius + f.slack)) return false;
    return true;
}

bool mayBeVisible(const CasterView& v, const glm::vec3& center, float radius) {
    if (!mayBeVisible(v.frustum, center, radius)) return false;
    if (!v.horizon || !std::isfinite(radius)) return true;
    const glm::vec3 to = center - v.apex;
    const float dist = glm::length(to);
    const float r = radius + v.frustum.slack;
    if (!(dist > r * 1.001f)) return true;  // holds the apex, or is non-finite
    // The sphere's highest point seen from the apex: its centre's elevation plus its angular radius.
    const float elevation = std::asin(std::clamp(glm::dot(v.up, to) / dist, -1.f, 1.f));
    const float top = elevation + std::asin(std::min(1.f, r / dist));
    return !(top < -v.horizonCut - 1e-4f);  // a non-finite `up` or cut culls nothing
}

void visibleRanges(const std::vector<CasterCluster>& clusters, const CasterView& v, DrawRanges& out) {
    out.count.clear();
    out.first.clear();
    std::uint32_t runFirst = 0, runCount = 0;
    for (const CasterCluster& c : clusters) {
        if (!mayBeVisible(v, c.center, c.radius)) continue;
        if (runCount > 0 && runFirst + runCount == c.firstIndex) {
            runCount += c.indexCount;
            continue;
        }
        if (runCount > 0) out.count.push_back(runCount), out.first.push_back(std::uintptr_t(runFirst) * 4);
        runFirst = c.firstIndex, runCount = c.indexCount;
    }
    if (runCount > 0) out.count.push_back(runCount), out.first.push_back(std::uintptr_t(runFirst) * 4);
}

}  // namespace vpl
