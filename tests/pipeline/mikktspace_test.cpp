// MikkTSpace tangents (pipeline/mikktspace.h) on shapes whose answer is known
// in closed form: glTF's handedness in standard and mirrored layouts, a
// cylinder's circumferential tangent, the angle weighting that sets it apart
// from area weighting, welding, the split of a vertex on a mirrored seam,
// degenerate triangles and UVs, and the broken input files really contain.
#include "pipeline/geometry.h"
#include "pipeline/mikktspace.h"

#include "mesh_expect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

namespace {

using vpl::generateSmoothNormals;
using vpl::mikkTSpaceTangents;

using namespace meshtest;

std::vector<glm::vec4> tangentsOf(const std::vector<glm::vec3>& p, const std::vector<glm::vec2>& uv,
                                  const std::vector<std::uint32_t>& idx) {
    const auto r = mikkTSpaceTangents(p, generateSmoothNormals(p, idx), uv, idx);
    EXPECT_EQ(r.tangents.size(), p.size()) << "nothing to split";
    EXPECT_EQ(r.indices, idx);
    return r.tangents;
}

}  // namespace

// UVs in glTF orientation (origin top-left, v grows down the image, so v
// decreases along +Y): dP/du = +X and cross(N, T) = +Y points to decreasing v,
// which is handedness +1.
TEST(MikkTSpace, TheStandardLayoutIsRightHanded) {
    const auto t = tangentsOf(kQuad, {{0, 1}, {1, 1}, {1, 0}, {0, 0}}, kQuadIndices);
    ASSERT_EQ(t.size(), 4u);
    for (const auto& v : t) {
        expectVec(glm::vec3(v), {1, 0, 0});
        EXPECT_EQ(v.w, 1.f);
    }
}

// Mirrored in U (u = 1 - x), as mirrored halves of scanned or modelled objects
// are: the tangent flips to -X and the frame becomes left-handed (w = -1) so
// that the bitangent still points to decreasing v (+Y). Mirrored in V instead:
// the tangent stays +X and the handedness flips.
TEST(MikkTSpace, AMirroredLayoutIsLeftHanded) {
    const auto n = generateSmoothNormals(kQuad, kQuadIndices);
    const auto t = tangentsOf(kQuad, {{1, 1}, {0, 1}, {0, 0}, {1, 0}}, kQuadIndices);
    for (std::size_t i = 0; i < 4; ++i) {
        expectVec(glm::vec3(t[i]), {-1, 0, 0});
        EXPECT_EQ(t[i].w, -1.f);
        expectVec(glm::cross(n[i], glm::vec3(t[i])) * t[i].w, {0, 1, 0});  // towards decreasing v
    }
    for (const auto& v : tangentsOf(kQuad, {{0, 0}, {1, 0}, {1, 1}, {0, 1}}, kQuadIndices)) {
        expectVec(glm::vec3(v), {1, 0, 0});
        EXPECT_EQ(v.w, -1.f);
    }
}

// Half a cylinder of radius 1 about z with its radial normals, u around it and
// v along it: at every vertex the frame is the circumferential direction
// (-sin a, cos a, 0), the faces' chords on either side weighted alike (by
// their angles, 180 degrees a side inside, 90 on the rims).
TEST(MikkTSpace, ACylinderGetsItsCircumferentialTangent) {
    constexpr int kAround = 24, kAlong = 4;
    std::vector<glm::vec3> p, n;
    std::vector<glm::vec2> uv;
    for (int j = 0; j <= kAlong; ++j)
        for (int i = 0; i <= kAround / 2; ++i) {  // half a turn: no seam
            const float a = 3.14159265f * float(i) / float(kAround / 2);
            p.push_back({std::cos(a), std::sin(a), float(j) * 0.25f});
            n.push_back({std::cos(a), std::sin(a), 0.f});
            uv.push_back({float(i) / float(kAround / 2), 1.f - float(j) / kAlong});
        }
    std::vector<std::uint32_t> idx;
    const std::uint32_t row = kAround / 2 + 1;
    for (std::uint32_t j = 0; j < kAlong; ++j)
        for (std::uint32_t i = 0; i + 1 < row; ++i) {
            const std::uint32_t a = j * row + i, b = a + 1, c = a + row, d = c + 1;
            idx.insert(idx.end(), {a, b, d, a, d, c});
        }
    const auto r = mikkTSpaceTangents(p, n, uv, idx);
    ASSERT_EQ(r.tangents.size(), p.size());
    const auto& t = r.tangents;
    for (std::size_t v = 0; v < p.size(); ++v) {
        const float a = std::atan2(p[v].y, p[v].x);
        expectVec(glm::vec3(t[v]), {-std::sin(a), std::cos(a), 0.f}, 2e-4f);
        EXPECT_EQ(t[v].w, 1.f) << v;
    }
}

// Two faces meet at vertex 0 (normal +Z) with different derivatives: face A
// with a right angle there and tangent +X, face B with an angle of atan(2)
// (63.4 degrees) and tangent (1, -1)/sqrt(2). MikkTSpace weights each by its
// angle; their areas are equal, so area weighting would give the plain mean.
TEST(MikkTSpace, FacesAreWeightedByTheirAngleAtTheVertex) {
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0.5f, 0}};
    const std::vector<glm::vec2> uv = {{0, 1}, {1, 1}, {0, 0}, {-1, 1.5f}};
    const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3};
    const std::vector<glm::vec3> n(4, glm::vec3(0, 0, 1));
    const auto r = mikkTSpaceTangents(p, n, uv, idx);
    const float angleB = std::atan(2.f);
    const glm::vec3 expected =
        glm::normalize(1.5707963f * glm::vec3(1, 0, 0) + angleB * glm::normalize(glm::vec3(1, -1, 0)));
    expectVec(glm::vec3(r.tangents[0]), expected);
    const glm::vec3 mean = glm::normalize(glm::vec3(1, 0, 0) + glm::normalize(glm::vec3(1, -1, 0)));
    EXPECT_GT(glm::length(glm::vec3(r.tangents[0]) - mean), 0.02f) << "not the area-weighted mean";
    expectVec(glm::vec3(r.tangents[1]), {1, 0, 0});  // only face A there
    EXPECT_EQ(r.tangents[0].w, 1.f);

    // The same faces unindexed (six vertices): welded to the same vertices, the same frames.
    const std::vector<glm::vec3> p6 = {p[0], p[1], p[2], p[0], p[2], p[3]};
    const std::vector<glm::vec2> uv6 = {uv[0], uv[1], uv[2], uv[0], uv[2], uv[3]};
    const auto r6 = mikkTSpaceTangents(p6, std::vector<glm::vec3>(6, glm::vec3(0, 0, 1)), uv6, {0, 1, 2, 3, 4, 5});
    for (std::size_t c = 0; c < 6; ++c) EXPECT_EQ(r6.tangents[c], r.tangents[idx[c]]) << c;
}

// Two quads side by side sharing the edge x = 0 with its vertices: the left
// one's UVs mirror the right one's (u = |x|), so the seam's vertices lie in a
// right-handed group and a left-handed one. Each is split: the corners met
// after the first move to a copy of the vertex with their own frame.
TEST(MikkTSpace, AVertexOnAMirroredSeamIsSplit) {
    const std::vector<glm::vec3> p = {{-1, 0, 0}, {0, 0, 0}, {1, 0, 0}, {-1, 1, 0}, {0, 1, 0}, {1, 1, 0}};
    const std::vector<glm::vec2> uv = {{1, 1}, {0, 1}, {1, 1}, {1, 0}, {0, 0}, {1, 0}};
    const std::vector<std::uint32_t> idx = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
    const auto r = mikkTSpaceTangents(p, std::vector<glm::vec3>(6, glm::vec3(0, 0, 1)), uv, idx);
    ASSERT_EQ(r.tangents.size(), 8u) << "the two seam vertices split";
    ASSERT_EQ(r.sourceVertex.size(), 8u);
    for (std::uint32_t v = 0; v < 6; ++v) EXPECT_EQ(r.sourceVertex[v], v);
    EXPECT_EQ(std::set<std::uint32_t>(r.sourceVertex.begin() + 6, r.sourceVertex.end()), (std::set<std::uint32_t>{1, 4}));
    for (std::size_t c = 0; c < idx.size(); ++c) {
        const std::uint32_t v = r.indices[c];
        ASSERT_LT(v, 8u);
        EXPECT_EQ(r.sourceVertex[v], idx[c]) << "a corner keeps its vertex's attributes";
        const bool left = c < 6;
        expectVec(glm::vec3(r.tangents[v]), {left ? -1.f : 1.f, 0, 0});
        EXPECT_EQ(r.tangents[v].w, left ? -1.f : 1.f) << c;
    }
}

// A triangle with two equal positions takes the frame of a good corner at its
// vertices; one with zero UV area joins the group around it; all-equal UVs
// leave every corner with the default frame, made perpendicular.
TEST(MikkTSpace, DegenerateTrianglesAndUvsTakeTheirNeighboursFrames) {
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 1.5f, 0}};
    const std::vector<glm::vec2> uv = {{0, 1}, {1, 1}, {1, 0}, {0, 0}, {0.5f, 0}};  // vertex 4 on the line v = 0
    const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3, 3, 2, 4, /* degenerate: */ 0, 1, 1};
    const std::vector<glm::vec3> n(5, glm::vec3(0, 0, 1));
    const auto r = mikkTSpaceTangents(p, n, uv, idx);
    ASSERT_EQ(r.tangents.size(), 5u);
    for (const auto& t : r.tangents) {
        expectVec(glm::vec3(t), {1, 0, 0});
        EXPECT_EQ(t.w, 1.f);
    }
    for (const auto& uvs : {std::vector<glm::vec2>(4, glm::vec2(0.5f)), std::vector<glm::vec2>{}}) {
        const auto flat = mikkTSpaceTangents(kQuad, std::vector<glm::vec3>(4, glm::vec3(0, 1, 0)), uvs, kQuadIndices);
        for (const auto& t : flat.tangents) {
            expectUnitFinite(glm::vec3(t));
            EXPECT_NEAR(t.y, 0.f, kEps) << "perpendicular to the normal";
            EXPECT_EQ(t.w, 1.f);
        }
    }
}

TEST(MikkTSpace, TangentsStayFiniteForBrokenInput) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {nan, 1, 0}};
    const std::vector<glm::vec3> n = {{0, 0, 1}, {0, 0, 0}, {nan, 0, 0}, {0, 1, 0}};
    const std::vector<glm::vec2> uv = {{0, 0}, {1, 0}, {nan, 1}, {0, 1}};
    const auto r = mikkTSpaceTangents(p, n, uv, {0, 1, 2, 0, 3, 1, 0, 1, 7});
    ASSERT_GE(r.tangents.size(), 4u);
    for (const auto& v : r.tangents) {
        expectUnitFinite(glm::vec3(v));
        EXPECT_TRUE(v.w == 1.f || v.w == -1.f);
    }
    EXPECT_EQ(r.indices[8], 7u) << "an index out of range is kept as it is";
}
