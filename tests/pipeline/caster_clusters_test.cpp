#include "pipeline/caster_clusters.h"

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

using namespace vpl;

namespace {

// A bumpy grid of quads: n x n cells, 2n^2 triangles.
void grid(int n, std::vector<glm::vec3>& pos, std::vector<std::uint32_t>& idx) {
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) pos.emplace_back(float(x), float(y), 0.3f * std::sin(float(x * y)));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const std::uint32_t a = std::uint32_t(y * (n + 1) + x), b = a + 1, c = a + std::uint32_t(n + 1), d = c + 1;
            idx.insert(idx.end(), {a, b, d, a, d, c});
        }
}

std::vector<std::array<std::uint32_t, 3>> triangles(const std::vector<std::uint32_t>& idx, std::size_t begin,
                                                    std::size_t end) {
    std::vector<std::array<std::uint32_t, 3>> t;
    for (std::size_t i = begin; i + 2 < end; i += 3) t.push_back({idx[i], idx[i + 1], idx[i + 2]});
    std::sort(t.begin(), t.end());
    return t;
}

TEST(CasterClusters, KeepEveryTriangleOnceInBoundedClusters) {
    std::vector<glm::vec3> pos;
    std::vector<std::uint32_t> idx;
    grid(30, pos, idx);  // 1800 triangles
    const ClusteredTriangles c = clusterTriangles(pos, idx, 64);
    EXPECT_EQ(triangles(c.indices, 0, c.indices.size()), triangles(idx, 0, idx.size()));
    EXPECT_GE(c.clusters.size(), (1800u + 63u) / 64u);
    EXPECT_LE(c.clusters.size(), 4 * (1800u + 63u) / 64u) << "cells should be mostly full";
    std::uint32_t next = 0;
    for (const CasterCluster& k : c.clusters) {
        EXPECT_EQ(k.firstIndex, next) << "clusters tile the index list in order";
        EXPECT_LE(k.indexCount, 64u * 3u);
        EXPECT_EQ(k.indexCount % 3, 0u);
        next += k.indexCount;
        for (std::uint32_t i = k.firstIndex; i < k.firstIndex + k.indexCount; ++i)
            EXPECT_LE(glm::length(pos[c.indices[i]] - k.center), k.radius);
        // Clusters are octree cells: 64 triangles of unit cells span at most a 8 x 8 cell.
        EXPECT_LT(k.radius, 6.f);
    }
    EXPECT_EQ(next, c.indices.size());
}

TEST(CasterClusters, TrianglesNoBoundHoldsStayInAClusterNeverCulled) {
    std::vector<glm::vec3> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {std::nanf(""), 0, 0}};
    std::vector<std::uint32_t> idx = {0, 1, 2, 0, 1, 3, 0, 1, 9, 2, 1};  // NaN vertex, index out of range, partial
    const ClusteredTriangles c = clusterTriangles(pos, idx, 0);  // 0 per cluster: treated as 1
    ASSERT_EQ(c.clusters.size(), 2u);
    EXPECT_EQ(c.clusters[0].indexCount, 3u);
    EXPECT_EQ(c.clusters[1].indexCount, 6u);
    EXPECT_TRUE(std::isinf(c.clusters[1].radius));
    EXPECT_EQ(triangles(c.indices, 0, c.indices.size()), triangles(idx, 0, 9)) << "the partial triangle is dropped";
    Frustum nowhere = frustumFromClip(glm::perspective(1.f, 1.f, 0.1f, 1.f) *
                                      glm::lookAt(glm::vec3(100), glm::vec3(200), glm::vec3(0, 1, 0)));
    EXPECT_FALSE(mayBeVisible(nowhere, c.clusters[0].center, c.clusters[0].radius));
    EXPECT_TRUE(mayBeVisible(nowhere, c.clusters[1].center, c.clusters[1].radius));
}

// A point the clip transform puts inside its volume is visible; a sphere well
// outside one plane is not.
TEST(CasterClusters, FrustumTestIsConservativeAndCulls) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    int inside = 0, culled = 0;
    for (int f = 0; f < 50; ++f) {
        const glm::vec3 eye(u(rng) * 5, u(rng) * 5, u(rng) * 5);
        const glm::vec3 dir = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 0.01f));
        const glm::vec3 up = std::abs(dir.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
        const glm::mat4 clip = glm::perspective(glm::radians(90.f), 1.f, 1e-3f, 20.f) * glm::lookAt(eye, eye + dir, up);
        const Frustum fr = frustumFromClip(clip);
        for (int s = 0; s < 400; ++s) {
            const glm::vec3 p = eye + glm::vec3(u(rng), u(rng), u(rng)) * 8.f;
            const glm::vec4 c = clip * glm::vec4(p, 1.f);
            const bool in = std::abs(c.x) <= c.w && std::abs(c.y) <= c.w && std::abs(c.z) <= c.w;
            if (in) {
                ++inside;
                EXPECT_TRUE(mayBeVisible(fr, p, 0.f)) << "a point inside the view volume was culled";
            } else {
                culled += !mayBeVisible(fr, p, 0.f);
            }
            EXPECT_FALSE(mayBeVisible(fr, eye - dir * 3.f, 1.f)) << "a sphere behind the eye";
        }
    }
    EXPECT_GT(inside, 1000);
    EXPECT_GT(culled, 5000);
}

TEST(CasterClusters, VisibleRangesMergeNeighboursAsByteOffsets) {
    std::vector<CasterCluster> clusters(4);
    const float x[4] = {0, 1, 50, 2};
    for (int i = 0; i < 4; ++i) {
        clusters[std::size_t(i)].firstIndex = std::uint32_t(i * 30);
        clusters[std::size_t(i)].indexCount = 30;
        clusters[std::size_t(i)].center = glm::vec3(x[i], 0, -5);
        clusters[std::size_t(i)].radius = 0.5f;
    }
    const Frustum fr = frustumFromClip(glm::perspective(glm::radians(90.f), 1.f, 0.1f, 100.f));  // looks down -z
    DrawRanges r;
    CasterView view;
    view.frustum = fr;
    visibleRanges(clusters, view, r);
    ASSERT_EQ(r.count.size(), 2u);
    EXPECT_EQ(r.count[0], 60u);
    EXPECT_EQ(r.first[0], 0u);
    EXPECT_EQ(r.count[1], 30u);
    EXPECT_EQ(r.first[1], 90u * sizeof(std::uint32_t));
}

// A horizon keeps whatever reaches above its cut and what holds the apex,
// and leaves out spheres wholly below it.
TEST(CasterClusters, HorizonCutsOnlyWhatLiesWhollyBelowIt) {
    CasterView v;
    for (glm::vec4& p : v.frustum.planes) p = glm::vec4(0, 0, 0, 1);  // a frustum that culls nothing
    v.horizon = true;
    v.apex = glm::vec3(1, 2, 3);
    v.up = glm::normalize(glm::vec3(0.2f, 1, -0.1f));
    v.horizonCut = 0.15f;
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    int kept = 0, cut = 0;
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 dir = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
        const glm::vec3 p = v.apex + dir * (0.1f + 5.f * (u(rng) + 1.f));
        const float elevation = std::asin(glm::dot(dir, v.up));
        if (elevation >= -v.horizonCut) {
            ++kept;
            EXPECT_TRUE(mayBeVisible(v, p, 0.f)) << "a point above the cut was left out";
        } else if (elevation < -v.horizonCut - 0.01f) {
            cut += !mayBeVisible(v, p, 0.f);
        }
        // a sphere reaching above the cut: one of its points is the point above
        const glm::vec3 q = v.apex + glm::normalize(dir + v.up * 0.5f) * 3.f;
        if (std::asin(glm::dot(glm::normalize(q - v.apex), v.up)) >= -v.horizonCut)
            EXPECT_TRUE(mayBeVisible(v, q - v.up * 0.2f, 0.21f));
    }
    EXPECT_GT(kept, 5000);
    EXPECT_GT(cut, 5000);
    EXPECT_TRUE(mayBeVisible(v, v.apex - v.up * 0.5f, 0.6f)) << "a sphere holding the apex";
    EXPECT_FALSE(mayBeVisible(v, v.apex - v.up * 5.f, 1.f)) << "a sphere well below";
    const glm::vec3 below = v.apex - v.up * 5.f;
    v.up = glm::vec3(std::nanf(""));
    EXPECT_TRUE(mayBeVisible(v, below, 1.f)) << "a degenerate VPL normal cuts nothing";
    v.horizon = false;
    EXPECT_TRUE(mayBeVisible(v, below, 1.f)) << "no horizon, no cut";
}

}  // namespace
