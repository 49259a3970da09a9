// Normal generation and tangent orthonormalisation on shapes whose answer is known in closed form,
// (the tangents themselves: tests/pipeline/mikktspace_test.cpp),
// plus the degenerate inputs scans and broken files really contain.
#include "pipeline/geometry.h"

#include "mesh_expect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using vpl::generateSmoothNormals;

using namespace meshtest;

TEST(Geometry, TriangleNormalFollowsCounterClockwiseWinding) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
    auto n = generateSmoothNormals(p, {0, 1, 2});
    ASSERT_EQ(n.size(), 3u);
    for (const auto& v : n) expectVec(v, {0, 0, 1});
    // Reversed winding faces the other way.
    auto r = generateSmoothNormals(p, {0, 2, 1});
    for (const auto& v : r) expectVec(v, {0, 0, -1});
}

TEST(Geometry, QuadNormalsAreFlatAndUnit) {
    auto n = generateSmoothNormals(kQuad, kQuadIndices);
    ASSERT_EQ(n.size(), 4u);
    for (const auto& v : n) expectVec(v, {0, 0, 1});
}

// Two triangles folded along the shared edge (0,1): one facing +Z with area 2,
// one facing -Y with area 0.5. The shared vertices get the area-weighted mean
// normalize(4*Z - 1*Y) (twice the areas); the unshared ones keep their own face normal.
TEST(Geometry, SharedVertexNormalIsAreaWeighted) {
    std::vector<glm::vec3> p = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, -0.5f}};
    std::vector<std::uint32_t> idx = {0, 1, 2, 0, 3, 1};
    glm::vec3 faceB = glm::cross(p[3] - p[0], p[1] - p[0]);  // twice area B times its normal
    glm::vec3 faceA = glm::cross(p[1] - p[0], p[2] - p[0]);
    ASSERT_NEAR(glm::length(faceA), 4.f, kEps);  // area 2
    ASSERT_NEAR(glm::length(faceB), 1.f, kEps);  // area 0.5
    auto n = generateSmoothNormals(p, idx);
    glm::vec3 expected = glm::normalize(faceA + faceB);
    expectVec(n[0], expected);
    expectVec(n[1], expected);
    expectVec(n[2], glm::normalize(faceA));
    expectVec(n[3], glm::normalize(faceB));
}

TEST(Geometry, DegenerateAndBrokenTrianglesGiveFiniteNormals) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0},      // collinear
                                {5, 5, 5},                              // isolated
                                {nan, 0, 0}, {0, inf, 0}, {0, 0, 1}};   // non-finite
    std::vector<std::uint32_t> idx = {0, 1, 2,    // zero area
                                      1, 1, 1,    // repeated index
                                      4, 5, 6,    // non-finite
                                      0, 1, 99,   // out of range
                                      0, 1};      // trailing partial triangle
    auto n = generateSmoothNormals(p, idx);
    ASSERT_EQ(n.size(), p.size());
    for (const auto& v : n) {
        expectUnitFinite(v);
        expectVec(v, vpl::kFallbackNormal);
    }
    EXPECT_TRUE(generateSmoothNormals({}, {0, 1, 2}).empty());
}

TEST(Geometry, OrthonormalizeTangent) {
    glm::vec4 t = vpl::orthonormalizeTangent({0, 0, 1}, {2, 0, 3, -5});
    expectVec(glm::vec3(t), {1, 0, 0});
    EXPECT_EQ(t.w, -1.f);
    // Parallel to the normal: any perpendicular.
    glm::vec4 p = vpl::orthonormalizeTangent({0, 0, 1}, {0, 0, 2, 1});
    expectUnitFinite(glm::vec3(p));
    EXPECT_NEAR(p.z, 0.f, kEps);
}

TEST(Geometry, AnyPerpendicular) {
    for (glm::vec3 n : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, -3), glm::vec3(1, 2, 3)}) {
        glm::vec3 p = vpl::anyPerpendicular(n);
        expectUnitFinite(p);
        EXPECT_NEAR(glm::dot(p, glm::normalize(n)), 0.f, kEps);
    }
    expectUnitFinite(vpl::anyPerpendicular(glm::vec3(0)));
    expectUnitFinite(vpl::anyPerpendicular(glm::vec3(std::numeric_limits<float>::quiet_NaN())));
}

// The glTF spec's strip/fan orderings, which keep every triangle's winding.
TEST(Geometry, StripAndFanBecomeTriangleLists) {
    EXPECT_EQ(vpl::triangleListFromStrip({0, 1, 2, 3, 4}),
              (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4}));
    EXPECT_EQ(vpl::triangleListFromFan({0, 1, 2, 3}), (std::vector<std::uint32_t>{1, 2, 0, 2, 3, 0}));
    EXPECT_TRUE(vpl::triangleListFromStrip({0, 1}).empty());
    EXPECT_TRUE(vpl::triangleListFromFan({}).empty());

    // A strip over a planar zig-zag: every triangle faces +Z.
    std::vector<glm::vec3> p = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}};
    // Strip 0,1,2 is clockwise from +Z for this layout; use the order that starts counter-clockwise.
    auto list = vpl::triangleListFromStrip({1, 0, 3, 2, 5, 4});
    for (std::size_t t = 0; t < list.size(); t += 3) {
        glm::vec3 face = glm::cross(p[list[t + 1]] - p[list[t]], p[list[t + 2]] - p[list[t]]);
        EXPECT_GT(face.z, 0.f) << "triangle " << t / 3;
    }
}

TEST(Geometry, FlipWindingSwapsTheLastTwoIndices) {
    std::vector<std::uint32_t> idx = {0, 1, 2, 3, 4, 5, 6};
    vpl::flipWinding(idx);
    EXPECT_EQ(idx, (std::vector<std::uint32_t>{0, 2, 1, 3, 5, 4, 6}));
}

}  // namespace
