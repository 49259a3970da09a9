#include "pipeline/bvh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace vpl;

namespace {

// Brute force over the corners, with the same triangle test as closestHit: the reference the walk must match.
bool bruteHit(const std::vector<glm::vec3>& c, const glm::vec3& o, const glm::vec3& d, float tMin, float tMax,
              float& t) {
    bool hit = false;
    for (std::size_t i = 0; i + 2 < c.size(); i += 3) {
        const glm::vec3 e1 = c[i + 1] - c[i], e2 = c[i + 2] - c[i];
        const glm::vec3 p = glm::cross(d, e2);
        const float det = glm::dot(e1, p);
        if (det == 0.f || !(glm::dot(glm::cross(e1, e2), glm::cross(e1, e2)) > 0.f)) continue;
        const glm::vec3 s = o - c[i];
        const float u = glm::dot(s, p) / det;
        const glm::vec3 q = glm::cross(s, e1);
        const float v = glm::dot(d, q) / det;
        const float dist = glm::dot(e2, q) / det;
        if (u >= 0.f && v >= 0.f && u + v <= 1.f && dist > tMin && dist < tMax) {
            tMax = dist;
            t = dist;
            hit = true;
        }
    }
    return hit;
}

// Small random triangles in a unit cube, some stretched: a soup with overlap, like a scan's folds.
std::vector<glm::vec3> soup(int n, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.f, 1.f), s(-0.06f, 0.06f);
    std::vector<glm::vec3> c;
    for (int i = 0; i < n; ++i) {
        const glm::vec3 a(u(rng), u(rng), u(rng));
        const float stretch = i % 7 == 0 ? 5.f : 1.f;
        c.push_back(a);
        c.push_back(a + stretch * glm::vec3(s(rng), s(rng), s(rng)));
        c.push_back(a + glm::vec3(s(rng), s(rng), s(rng)));
    }
    return c;
}

TEST(Bvh, ShortAndLongRaysFindTheNearestHitBruteForceFinds) {
    std::mt19937 rng(7);
    const std::vector<glm::vec3> corners = soup(3000, rng);
    const Bvh bvh = buildBvh(corners);
    ASSERT_EQ(bvh.triangles.size(), 3000u);
    EXPECT_LE(bvh.depth, kBvhMaxDepth);
    std::uniform_real_distribution<float> u(0.f, 1.f), n(-1.f, 1.f);
    int hits = 0;
    for (int r = 0; r < 4000; ++r) {
        const glm::vec3 o(u(rng), u(rng), u(rng));
        glm::vec3 d(n(rng), n(rng), n(rng));
        if (r % 50 == 0) d = glm::vec3(0.f, 0.f, 1.f);  // axis-aligned: 1/0 in the slab test
        const float tMax = r % 2 ? 0.05f : 3.f;        // the near-field pass's rays are short
        float tb = -1.f, tw = -1.f;
        int tri = -1;
        const bool b = bruteHit(corners, o, d, 1e-4f, tMax, tb);
        const bool w = closestHit(bvh, o, d, 1e-4f, tMax, tw, tri);
        ASSERT_EQ(b, w) << "ray " << r;
        if (!b) continue;
        ++hits;
        EXPECT_FLOAT_EQ(tb, tw) << "ray " << r;
        ASSERT_GE(tri, 0);
        ASSERT_LT(tri, int(bvh.triangles.size()));
        // The triangle it names is where the hit lies: the walk and the layout agree.
        const BvhTriangle& t = bvh.triangles[std::size_t(tri)];
        const glm::vec3 nrm = glm::normalize(glm::cross(glm::vec3(t.e1), glm::vec3(t.e2)));
        EXPECT_NEAR(glm::dot(o + tw * d - glm::vec3(t.v0), nrm), 0.f, 1e-4f) << "ray " << r;
    }
    EXPECT_GT(hits, 500);  // the test sees hits, short and long
}

TEST(Bvh, LeavesOutWhatNoRayCanHitAndCopesWithNothing) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<glm::vec3> corners = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},      // a triangle
                                      {0, 0, 0}, {1, 1, 1}, {2, 2, 2},      // no area
                                      {nan, 0, 0}, {1, 0, 0}, {0, 1, 0}};   // not finite
    const Bvh bvh = buildBvh(corners);
    ASSERT_EQ(bvh.triangles.size(), 1u);
    float t = 0.f;
    int tri = -1;
    EXPECT_TRUE(closestHit(bvh, {0.2f, 0.2f, 1.f}, {0, 0, -1}, 0.f, 2.f, t, tri));
    EXPECT_FLOAT_EQ(t, 1.f);
    EXPECT_FALSE(closestHit(bvh, {0.2f, 0.2f, 1.f}, {0, 0, -1}, 0.f, 0.9f, t, tri));  // beyond tMax
    EXPECT_FALSE(closestHit(bvh, {0.2f, 0.2f, 1.f}, {0, 0, 1}, 0.f, 2.f, t, tri));    // behind
    EXPECT_FALSE(closestHit(buildBvh({}), {0, 0, 0}, {1, 0, 0}, 0.f, 1.f, t, tri));
}

TEST(Bvh, ManyTrianglesInOnePlaceStayWithinTheWalksStack) {
    // Every centroid the same: no split separates them, and the depth must still be bounded.
    std::vector<glm::vec3> corners;
    for (int i = 0; i < 500; ++i) {
        const float s = 1.f + float(i) * 1e-3f;
        corners.insert(corners.end(), {{-s, -s, 0}, {2 * s, -s, 0}, {-s, 2 * s, 0}});
    }
    const Bvh bvh = buildBvh(corners);
    EXPECT_LE(bvh.depth, kBvhMaxDepth);
    float t = 0.f;
    int tri = -1;
    EXPECT_TRUE(closestHit(bvh, {0.f, 0.f, 1.f}, {0, 0, -1}, 0.f, 2.f, t, tri));
    EXPECT_FLOAT_EQ(t, 1.f);
}

}  // namespace
