// The mesh generators behind the generated scenes. Each property checked here is
// one a renderer relies on: unit normals on the visible side, triangles wound
// CCW seen from that side (glTF front faces), and closed surfaces where a solid
// is meant (so shadow maps and VPL bounces see no cracks).
#include "pipeline/procedural.h"

#include <gtest/gtest.h>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

namespace {

using vpl::MeshData;

// Index of the vertex position after welding positions that coincide (the
// generators duplicate vertices along seams and hard edges).
std::vector<int> weldedIds(const MeshData& m) {
    std::map<std::tuple<long, long, long>, int> ids;
    std::vector<int> out;
    for (const auto& p : m.positions) {
        auto key = std::make_tuple(std::lround(p.x * 1e5), std::lround(p.y * 1e5), std::lround(p.z * 1e5));
        auto it = ids.emplace(key, int(ids.size())).first;
        out.push_back(it->second);
    }
    return out;
}

struct EdgeReport {
    int unpaired = 0;        // directed edges whose reverse never appears
    int overused = 0;        // directed edges used more than once (inconsistent winding or non-manifold)
};

// A closed, consistently wound surface uses every welded directed edge exactly
// once and its reverse exactly once.
EdgeReport checkEdges(const MeshData& m) {
    const auto id = weldedIds(m);
    std::map<std::pair<int, int>, int> directed;
    for (std::size_t t = 0; t < m.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            int a = id[m.indices[t + e]], b = id[m.indices[t + (e + 1) % 3]];
            ++directed[{a, b}];
        }
    EdgeReport r;
    for (const auto& [edge, count] : directed) {
        if (count > 1) ++r.overused;
        if (!directed.count({edge.second, edge.first})) ++r.unpaired;
    }
    return r;
}

// Divergence theorem: positive for a closed surface whose normals face out.
double signedVolume(const MeshData& m) {
    double v = 0;
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
        glm::dvec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                   c = m.positions[m.indices[t + 2]];
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

glm::vec3 faceCross(const MeshData& m, std::size_t t) {
    const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                    c = m.positions[m.indices[t + 2]];
    return glm::cross(b - a, c - a);
}

// Sizes agree, indices in range, normals unit, and every triangle's geometric
// normal agrees with its vertices' stored normals (winding matches normals).
void expectWellFormed(const MeshData& m, float minDot = 0.f) {
    ASSERT_EQ(m.normals.size(), m.positions.size());
    ASSERT_EQ(m.uvs.size(), m.positions.size());
    ASSERT_EQ(m.indices.size() % 3, 0u);
    for (std::uint32_t i : m.indices) ASSERT_LT(i, m.positions.size());
    for (std::size_t i = 0; i < m.normals.size(); ++i)
        ASSERT_NEAR(glm::length(m.normals[i]), 1.f, 1e-5f) << "vertex " << i;
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
        const glm::vec3 c = faceCross(m, t);
        ASSERT_GT(glm::length(c), 1e-10f) << "degenerate triangle " << t / 3;
        const glm::vec3 fn = glm::normalize(c);
        for (int k = 0; k < 3; ++k)
            ASSERT_GT(glm::dot(fn, m.normals[m.indices[t + k]]), minDot)
                << "triangle " << t / 3 << " vertex " << k << " winds against its normal";
    }
}

TEST(Procedural, QuadNormalWindingAndUv) {
    // Oblique, non-unit edges so that normalisation and orientation both matter.
    const glm::vec3 corner(1, 2, 3), eu(2, 0, 1), ev(0, 3, 0);
    MeshData q = vpl::makeQuad(corner, eu, ev, 3, 2);
    EXPECT_EQ(q.vertexCount(), 12u);
    EXPECT_EQ(q.triangleCount(), 12u);
    expectWellFormed(q, 0.9999f);
    const glm::vec3 want = glm::normalize(glm::cross(eu, ev));
    for (const auto& n : q.normals) EXPECT_NEAR(glm::dot(n, want), 1.f, 1e-6f);
    for (const auto& uv : q.uvs) {
        EXPECT_GE(uv.x, 0.f); EXPECT_LE(uv.x, 1.f);
        EXPECT_GE(uv.y, 0.f); EXPECT_LE(uv.y, 1.f);
    }
    double area = 0;
    for (std::size_t t = 0; t < q.indices.size(); t += 3) area += 0.5 * glm::length(faceCross(q, t));
    EXPECT_NEAR(area, glm::length(glm::cross(eu, ev)), 1e-4);
    EXPECT_THROW(vpl::makeQuad(corner, eu, eu * 2.f), std::invalid_argument);
}

TEST(Procedural, BoxOutwardIsClosedWithExactVolume) {
    // A non-cubic box off the origin: 2 x 3 x 4 = 24 m^3.
    const glm::vec3 lo(-1, 0, -2), hi(1, 3, 2);
    MeshData box = vpl::makeBox(lo, hi);
    EXPECT_EQ(box.vertexCount(), 24u);
    EXPECT_EQ(box.triangleCount(), 12u);
    expectWellFormed(box, 0.9999f);
    const glm::vec3 centre = (lo + hi) * 0.5f;
    for (std::size_t t = 0; t < box.indices.size(); t += 3) {
        const glm::vec3 faceCentroid = (box.positions[box.indices[t]] + box.positions[box.indices[t + 1]] +
                                        box.positions[box.indices[t + 2]]) / 3.f;
        EXPECT_GT(glm::dot(box.normals[box.indices[t]], faceCentroid - centre), 0.f) << "triangle " << t / 3;
    }
    EdgeReport e = checkEdges(box);
    EXPECT_EQ(e.unpaired, 0);
    EXPECT_EQ(e.overused, 0);
    EXPECT_NEAR(signedVolume(box), 24.0, 1e-4);
    glm::vec3 bmin(1e9f), bmax(-1e9f);
    for (const auto& p : box.positions) { bmin = glm::min(bmin, p); bmax = glm::max(bmax, p); }
    EXPECT_EQ(bmin, lo);
    EXPECT_EQ(bmax, hi);
}

TEST(Procedural, InwardBoxIsARoom) {
    const glm::vec3 lo(-2, 0, -2), hi(2, 3, 2);
    MeshData room = vpl::makeBox(lo, hi, vpl::Facing::Inward);
    expectWellFormed(room, 0.9999f);
    const glm::vec3 centre = (lo + hi) * 0.5f;
    for (std::size_t t = 0; t < room.indices.size(); t += 3) {
        const glm::vec3 p = room.positions[room.indices[t]];
        const glm::vec3 n = room.normals[room.indices[t]];
        // Inward: the normal points back towards the room's centre.
        EXPECT_LT(glm::dot(n, (p - centre) * glm::abs(n)), 0.f) << "triangle " << t / 3;
    }
    EdgeReport e = checkEdges(room);
    EXPECT_EQ(e.unpaired, 0);
    EXPECT_EQ(e.overused, 0);
    EXPECT_NEAR(signedVolume(room), -48.0, 1e-4);
}

TEST(Procedural, BoxFacesPointAlongTheirAxis) {
    const glm::vec3 lo(0, 0, 0), hi(1, 2, 3);
    const std::array<std::pair<vpl::BoxFace, glm::vec3>, 6> faces = {{
        {vpl::BoxFace::NegX, {-1, 0, 0}}, {vpl::BoxFace::PosX, {1, 0, 0}},
        {vpl::BoxFace::NegY, {0, -1, 0}}, {vpl::BoxFace::PosY, {0, 1, 0}},
        {vpl::BoxFace::NegZ, {0, 0, -1}}, {vpl::BoxFace::PosZ, {0, 0, 1}},
    }};
    for (const auto& [face, axis] : faces) {
        for (vpl::Facing facing : {vpl::Facing::Outward, vpl::Facing::Inward}) {
            MeshData m = vpl::makeBoxFace(lo, hi, face, facing);
            expectWellFormed(m, 0.9999f);
            const glm::vec3 want = facing == vpl::Facing::Outward ? axis : -axis;
            for (const auto& n : m.normals) EXPECT_EQ(n, want);
            // The face lies on the box's boundary plane for its axis.
            const float plane = glm::dot(glm::max(axis, glm::vec3(0)), hi) - glm::dot(glm::max(-axis, glm::vec3(0)), lo);
            for (const auto& p : m.positions) EXPECT_FLOAT_EQ(glm::dot(p, axis), plane);
        }
    }
}

TEST(Procedural, CappedLatheCylinderMatchesPolygonVolume) {
    // A lathed cylinder is an N-gon prism: volume N/2 sin(2pi/N) R^2 H exactly.
    const int segs = 24;
    const float r = 0.5f, h = 2.f;
    vpl::LatheOptions opt;
    opt.segments = segs;
    opt.capStart = opt.capEnd = true;
    MeshData cyl = vpl::makeLathe({{r, 0.f}, {r, h}}, opt);
    expectWellFormed(cyl, 0.9f);
    EdgeReport e = checkEdges(cyl);
    EXPECT_EQ(e.unpaired, 0);
    EXPECT_EQ(e.overused, 0);
    const double want = segs / 2.0 * std::sin(2.0 * glm::pi<double>() / segs) * r * r * h;
    EXPECT_NEAR(signedVolume(cyl), want, 1e-5);
    // Convex: every face's normal points away from the centroid.
    const glm::vec3 centroid(0, h / 2, 0);
    for (std::size_t t = 0; t < cyl.indices.size(); t += 3) {
        const glm::vec3 c = (cyl.positions[cyl.indices[t]] + cyl.positions[cyl.indices[t + 1]] +
                             cyl.positions[cyl.indices[t + 2]]) / 3.f;
        EXPECT_GT(glm::dot(glm::normalize(faceCross(cyl, t)), c - centroid), 0.f);
    }
    // Side normals are exactly radial (smooth shading of a round surface).
    for (std::size_t i = 0; i < cyl.positions.size(); ++i) {
        const glm::vec3 p = cyl.positions[i];
        if (std::abs(cyl.normals[i].y) > 0.5f) continue;  // cap vertex
        EXPECT_NEAR(glm::dot(cyl.normals[i], glm::normalize(glm::vec3(p.x, 0, p.z))), 1.f, 1e-5f);
    }
}

TEST(Procedural, LathePoleHasNoDegenerateTriangles) {
    // A cone ending on the axis: the tip is a fan, volume N/2 sin(2pi/N) R^2 H / 3.
    const int segs = 16;
    vpl::LatheOptions opt;
    opt.segments = segs;
    MeshData cone = vpl::makeLathe({{1.f, 0.f}, {0.f, 1.f}}, opt);
    expectWellFormed(cone);  // also rejects zero-area triangles
    EXPECT_EQ(cone.triangleCount(), std::size_t(2 * segs));  // side fan + bottom cap
    EdgeReport e = checkEdges(cone);
    EXPECT_EQ(e.unpaired, 0);
    EXPECT_EQ(e.overused, 0);
    const double want = segs / 2.0 * std::sin(2.0 * glm::pi<double>() / segs) / 3.0;
    EXPECT_NEAR(signedVolume(cone), want, 1e-5);
}

TEST(Procedural, HollowVesselIsClosedAndFacesOut) {
    // Outside up from a capped foot, over a lip, inside down to a pole on the
    // axis: the shape the generated vase uses. Not star-shaped (the inner wall
    // faces the axis), so "outward" is checked as a positive enclosed volume of
    // a closed, consistently wound surface, which is what outward means here.
    const std::vector<glm::vec2> profile = {
        {0.06f, 0.00f}, {0.07f, 0.02f}, {0.05f, 0.05f}, {0.14f, 0.20f}, {0.06f, 0.40f},
        {0.07f, 0.45f}, {0.05f, 0.45f}, {0.04f, 0.40f}, {0.12f, 0.20f}, {0.00f, 0.08f}};
    vpl::LatheOptions opt;
    opt.segments = 48;
    MeshData vase = vpl::makeLathe(profile, opt);
    expectWellFormed(vase);
    EdgeReport e = checkEdges(vase);
    EXPECT_EQ(e.unpaired, 0);
    EXPECT_EQ(e.overused, 0);
    const double vol = signedVolume(vase);
    EXPECT_GT(vol, 0.0);
    // Bounded above by the solid of the outer profile alone.
    MeshData outer = vpl::makeLathe({profile.begin(), profile.begin() + 6}, {48, true, true, 1.f});
    EXPECT_LT(vol, signedVolume(outer));
    for (const auto& p : vase.positions) {
        EXPECT_LE(std::hypot(p.x, p.z), 0.14f + 1e-5f);
        EXPECT_GE(p.y, 0.f);
        EXPECT_LE(p.y, 0.45f + 1e-6f);
    }
    // The inner floor's normals face up (seen from inside the vessel).
    int poleVertices = 0;
    for (std::size_t i = 0; i < vase.positions.size(); ++i) {
        const glm::vec3 p = vase.positions[i];
        if (p.x == 0.f && p.z == 0.f && std::abs(p.y - 0.08f) < 1e-6f) {
            EXPECT_GT(vase.normals[i].y, 0.f);
            ++poleVertices;
        }
    }
    EXPECT_EQ(poleVertices, 48);
}

TEST(Procedural, AmphoraIsAClosedVaseHalfAMetreTall) {
    // The generated scenes' vase: its layout (0.5 m tall, 0.3 m belly) is what
    // scene_gen's camera framing and the scene tests' bounds assume.
    const std::vector<glm::vec2> profile = vpl::amphoraProfile();
    vpl::LatheOptions opt;
    opt.segments = 48;
    MeshData vase = vpl::makeLathe(profile, opt);
    expectWellFormed(vase);
    EdgeReport e = checkEdges(vase);
    EXPECT_EQ(e.unpaired, 0);
    EXPECT_EQ(e.overused, 0);
    EXPECT_GT(signedVolume(vase), 0.0);
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const auto& p : vase.positions) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
    EXPECT_NEAR(lo.y, 0.f, 1e-6f);
    EXPECT_NEAR(hi.y, 0.5f, 1e-6f);
    EXPECT_NEAR(hi.x, 0.15f, 1e-6f);  // a ring vertex sits at angle 0 on +X
    EXPECT_NEAR(lo.x, -0.15f, 1e-6f);
    EXPECT_LE(hi.z, 0.15f + 1e-6f);
    // The wall never crosses itself: at each height the inside stays within the outside.
    const std::size_t rim = 16;  // index of the first inside point
    auto radiusAt = [&](std::size_t first, std::size_t last, float h) {
        for (std::size_t i = first; i < last; ++i) {
            const glm::vec2 a = profile[i], b = profile[i + 1];
            if ((h - a.y) * (h - b.y) <= 0.f && a.y != b.y) return a.x + (b.x - a.x) * (h - a.y) / (b.y - a.y);
        }
        return -1.f;
    };
    for (float h = 0.075f; h < 0.5f; h += 0.005f) {
        const float outer = radiusAt(0, rim - 1, h), inner = radiusAt(rim, profile.size() - 1, h);
        ASSERT_GT(outer, 0.f) << h;
        if (inner >= 0.f) {
            EXPECT_GT(outer - inner, 0.008f) << "wall thinner than 8 mm at h = " << h;
        }
    }
}

TEST(Procedural, UncappedLatheIsOpenExactlyAtItsEnds) {
    // Without caps a tube is open along its two end rings and nowhere else.
    const int segs = 12;
    vpl::LatheOptions opt;
    opt.segments = segs;
    opt.capStart = opt.capEnd = false;
    MeshData tube = vpl::makeLathe({{1.f, 0.f}, {1.2f, 0.5f}, {1.f, 1.f}}, opt);
    expectWellFormed(tube);
    EdgeReport e = checkEdges(tube);
    EXPECT_EQ(e.unpaired, 2 * segs);
    EXPECT_EQ(e.overused, 0);
}

TEST(Procedural, LatheCreaseSplitsRings) {
    // A 90-degree turn is a hard edge with crease 1 rad, smooth with crease 2 rad.
    const std::vector<glm::vec2> profile = {{1.f, 0.f}, {1.f, 1.f}, {0.5f, 1.f}};
    vpl::LatheOptions hard{8, false, false, 1.f};
    vpl::LatheOptions soft{8, false, false, 2.f};
    EXPECT_EQ(vpl::makeLathe(profile, hard).vertexCount(), 4u * 9u);
    EXPECT_EQ(vpl::makeLathe(profile, soft).vertexCount(), 3u * 9u);
}

TEST(Procedural, LatheRejectsBadProfiles) {
    EXPECT_THROW(vpl::makeLathe({{1.f, 0.f}}), std::invalid_argument);
    EXPECT_THROW(vpl::makeLathe({{1.f, 0.f}, {1.f, 0.f}}), std::invalid_argument);
    EXPECT_THROW(vpl::makeLathe({{-1.f, 0.f}, {1.f, 1.f}}), std::invalid_argument);
    EXPECT_THROW(vpl::makeLathe({{1.f, 0.f}, {1.f, 1.f}}, {2, true, false, 1.f}), std::invalid_argument);
}

TEST(Procedural, MirroringTransformKeepsWindingWithNormals) {
    MeshData box = vpl::makeBox({0, 0, 0}, {1, 1, 1});
    vpl::transformMesh(box, glm::scale(glm::mat4(1.f), glm::vec3(-2.f, 1.f, 1.f)));
    expectWellFormed(box, 0.9999f);
    EXPECT_NEAR(signedVolume(box), 2.0, 1e-5);

    MeshData a = vpl::makeQuad({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    vpl::appendMesh(a, vpl::makeQuad({0, 0, 1}, {1, 0, 0}, {0, 1, 0}));
    EXPECT_EQ(a.vertexCount(), 8u);
    EXPECT_EQ(*std::max_element(a.indices.begin(), a.indices.end()), 7u);
    EXPECT_EQ(*std::min_element(a.indices.begin() + 6, a.indices.end()), 4u);
    expectWellFormed(a, 0.9999f);
}

}  // namespace
