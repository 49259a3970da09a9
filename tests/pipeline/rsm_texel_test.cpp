// rsmTexelOf and texelArea: pooled VPLs validated against the light's current
// RSM (a synthetic one, tests/synthetic_rsm.h), in orthographic, perspective
// and cube views, with occluders, and the area a texel stands for.
#include "synthetic_rsm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

using namespace rsmtest;

namespace {

// ---------------------------------------------------------------------------
// rsmTexelOf

// Every lit texel's own point maps back to that texel, for an orthographic
// (directional) and a perspective (spot) light: the pool's VPLs drawn this
// frame are valid this frame.
TEST(RsmTexelOf, EveryTexelsOwnPointMapsBackToIt) {
    for (const glm::mat4& view : {orthoTopDown(), spot({0.3f, -0.2f, 3.f}, {0, 0, 0}, 70.f)}) {
        RsmData rsm = castRsm({view}, 32, {kFloor}, whiteFlux);
        for (int t = 0; t < rsm.texelCount(); ++t) {
            ASSERT_EQ(rsm.position[t].w, 1.f);
            EXPECT_EQ(vpl::rsmTexelOf(rsm, glm::vec3(rsm.position[t]), glm::vec3(rsm.normal[t])), t);
        }
    }
}

// Points on the floor at arbitrary positions (not texel centres), seen by a
// spot, including a grazing one (light 0.6 above the floor, 4 away: 8 degrees
// at the centre), where a texel's footprint on the floor is long and thin.
TEST(RsmTexelOf, ArbitraryPointsOnTheLitPlaneAreValidEvenAtGrazingAngles) {
    struct Case {
        glm::mat4 view;
        const char* name;
    } cases[] = {{orthoTopDown(), "ortho"},
                 {spot({0.3f, -0.2f, 3.f}, {0, 0, 0}, 70.f), "spot"},
                 {spot({0.f, -4.f, 0.6f}, {0, 0, 0}, 40.f, {0, 0, 1}), "grazing"}};
    for (const Case& c : cases) {
        RsmData rsm = castRsm({c.view}, 64, {kFloor}, whiteFlux);
        TestRng rng{5};
        int inside = 0;
        for (int i = 0; i < 2000; ++i) {
            glm::vec3 p(float(rng.uniform() * 4 - 2), float(rng.uniform() * 4 - 2), 0.f);
            glm::vec4 clip = c.view * glm::vec4(p, 1.f);
            // Skip the outermost texel ring, where the point's texel may lie outside.
            const float m = clip.w * (1.f - 2.f / 64.f);
            if (!(clip.w > 0 && std::abs(clip.x) < m && std::abs(clip.y) < m)) continue;
            ++inside;
            int t = vpl::rsmTexelOf(rsm, p, {0, 0, 1});
            ASSERT_GE(t, 0) << c.name << " point " << p.x << " " << p.y;
        }
        EXPECT_GT(inside, 100) << c.name;
    }
}

// VPLs drawn under one pose stay valid under another that still lights their
// points (the pool's normal case), across a spot and a directional light.
TEST(RsmTexelOf, VplsFromAnEarlierPoseStayValidWhenStillLit) {
    glm::vec3 eyeA(0.5f, -0.5f, 2.5f), eyeB(-0.4f, 0.3f, 3.f);
    RsmData a = castRsm({spot(eyeA, {0, 0, 0}, 60.f)}, 64, {kFloor}, spotFlux(eyeA));
    RsmData b = castRsm({spot(eyeB, {0.1f, 0.f, 0.f}, 100.f)}, 64, {kFloor}, spotFlux(eyeB));
    int checked = 0;
    for (const Vpl& v : vpl::sampleVpls(a, 300, 1)) {
        glm::vec4 clip = b.clipFromWorld[0] * glm::vec4(v.position, 1.f);
        if (!(std::abs(clip.x) < 0.95f * clip.w && std::abs(clip.y) < 0.95f * clip.w)) continue;
        ++checked;
        int t = vpl::rsmTexelOf(b, v.position, v.normal);
        ASSERT_GE(t, 0);
        // The texel found is near the point (a texel of B at 3 units is ~0.1 wide).
        EXPECT_LT(glm::distance(glm::vec3(b.position[t]), v.position), 0.2f);
    }
    EXPECT_GT(checked, 250);
}

// An occluder (a 0.6 x 0.6 square at height 0.5) over the floor: floor points
// under it are hidden from the light, points on it and beside it are lit, and
// a point on its underside (a thin sheet's back face) is not lit.
TEST(RsmTexelOf, RejectsPointsHiddenBehindAnOccluder) {
    const Rect occluder{2, 0.5, {-0.3, -0.3}, {0.3, 0.3}};
    const glm::vec3 eye(0, 0, 3);
    for (const glm::mat4& view : {orthoTopDown(), spot(eye, {0, 0, 0}, 60.f)}) {
        RsmData rsm = castRsm({view}, 64, {kFloor, occluder}, whiteFlux);
        for (float x : {-0.25f, -0.1f, 0.f, 0.12f, 0.28f})
            for (float y : {-0.27f, 0.f, 0.2f}) {
                EXPECT_EQ(vpl::rsmTexelOf(rsm, {x, y, 0.f}, {0, 0, 1}), -1) << "floor under occluder " << x << " " << y;
                EXPECT_GE(vpl::rsmTexelOf(rsm, {x, y, 0.5f}, {0, 0, 1}), 0) << "occluder top " << x << " " << y;
                EXPECT_EQ(vpl::rsmTexelOf(rsm, {x, y, 0.5f}, {0, 0, -1}), -1) << "occluder underside";
            }
        // Beside the shadow (the perspective shadow reaches 0.36).
        for (glm::vec3 p : {glm::vec3(0.6f, 0, 0), glm::vec3(-0.5f, 0.5f, 0), glm::vec3(0, -0.8f, 0)})
            EXPECT_GE(vpl::rsmTexelOf(rsm, p, {0, 0, 1}), 0) << p.x << " " << p.y;
        // Slightly above the floor (0.5 texel) is still the floor; a point 0.05 below is not seen.
        EXPECT_GE(vpl::rsmTexelOf(rsm, {0.7f, 0.1f, 0.015f}, {0, 0, 1}), 0);
        EXPECT_EQ(vpl::rsmTexelOf(rsm, {0.7f, 0.1f, -0.2f}, {0, 0, 1}), -1);
    }
}

TEST(RsmTexelOf, RejectsPointsOutsideTheViewsAndUnlitPoints) {
    const glm::vec3 eye(0, 0, 3);
    // Lit only where x < 0.5: the spot's cone edge, or a black floor beyond it.
    FluxFn cone = [](const glm::vec3& p, const glm::vec3&, const glm::vec3&) {
        return p.x < 0.5f ? glm::vec3(1.f) : glm::vec3(0.f);
    };
    RsmData rsm = castRsm({spot(eye, {0, 0, 0}, 60.f)}, 64, {kFloor}, cone);
    EXPECT_GE(vpl::rsmTexelOf(rsm, {0.2f, 0.3f, 0.f}, {0, 0, 1}), 0);
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {0.9f, 0.3f, 0.f}, {0, 0, 1}), -1) << "zero flux";
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {5.f, 0.f, 0.f}, {0, 0, 1}), -1) << "outside the frustum";
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {0.f, 0.f, 4.f}, {0, 0, 1}), -1) << "behind the light";
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {nan, 0.f, 0.f}, {0, 0, 1}), -1);

    RsmData ortho = castRsm({orthoTopDown()}, 32, {kFloor}, whiteFlux);
    EXPECT_EQ(vpl::rsmTexelOf(ortho, {1.5f, 0.f, 0.f}, {0, 0, 1}), -1) << "outside the ortho box";
    // A facing-away normal is unlit by this texel (back of a sheet).
    EXPECT_EQ(vpl::rsmTexelOf(ortho, {0.1f, 0.1f, 0.f}, {0, 0, -1}), -1);
    // A zero normal skips the normal checks.
    EXPECT_GE(vpl::rsmTexelOf(ortho, {0.1f, 0.1f, 0.f}, {0, 0, 0}), 0);
}

// A point light inside a box, as a 6-face cube RSM: points anywhere on the
// walls (edges and corners included, where faces meet) are valid and map to
// a texel near them; points beyond a wall are hidden by it.
TEST(RsmTexelOf, CubeRsmFindsTheFaceThatSeesThePoint) {
    RsmData rsm = castRsm(cubeFaces({0.1f, -0.2f, 0.05f}), 32, boxWalls(), whiteFlux);
    for (int t = 0; t < rsm.texelCount(); ++t) ASSERT_EQ(rsm.position[t].w, 1.f) << t;
    TestRng rng{8};
    std::vector<int> hitsPerLayer(6, 0);
    for (int i = 0; i < 3000; ++i) {
        const int axis = rng.below(3);
        const float side = rng.below(2) ? 1.f : -1.f;
        glm::vec3 p(float(rng.uniform() * 2 - 1), float(rng.uniform() * 2 - 1), float(rng.uniform() * 2 - 1));
        if (i % 10 == 0) p[(axis + 1) % 3] = rng.below(2) ? 1.f : -1.f;  // on an edge
        p[axis] = side;
        glm::vec3 n(0.f);
        n[axis] = -side;  // inward
        int t = vpl::rsmTexelOf(rsm, p, n);
        ASSERT_GE(t, 0) << p.x << " " << p.y << " " << p.z;
        EXPECT_LT(glm::distance(glm::vec3(rsm.position[t]), p), 0.3f);
        hitsPerLayer[t / (32 * 32)]++;
        // Beyond the wall: hidden.
        glm::vec3 beyond = p;
        beyond[axis] = side * 1.3f;
        EXPECT_EQ(vpl::rsmTexelOf(rsm, beyond, n), -1);
    }
    for (int l = 0; l < 6; ++l) EXPECT_GT(hitsPerLayer[l], 100) << "layer " << l;
    for (const glm::vec3& corner : {glm::vec3(1, 1, 1), glm::vec3(-1, 1, -1), glm::vec3(1, -1, -1)})
        EXPECT_GE(vpl::rsmTexelOf(rsm, corner * 0.999f, {0, 0, 0}), 0) << "corner";
}

// The light moves: a pooled VPL's point is now seen by another texel index.
// validatePool rewrites vpl.texel to it (and marks lost points invalid), so
// update's duplicate check skips a candidate on that texel instead of
// comparing indices of two different RSMs.
TEST(RsmTexelOf, ValidatePoolMakesTexelsCurrentForTheDuplicateCheck) {
    RsmData a = castRsm({orthoTopDown()}, 16, {kFloor}, whiteFlux);
    glm::mat4 shifted = glm::ortho(-1.f, 1.f, -1.f, 1.f, 1.f, 20.f) *
                        glm::lookAt(glm::vec3(0.5f, 0, 10), glm::vec3(0.5f, 0, 0), glm::vec3(0, 1, 0));
    RsmData b = castRsm({shifted}, 16, {kFloor}, whiteFlux);
    VplPool pool({8, 0, 8, false});
    std::vector<Vpl> c;
    for (int t : {0, 100, 200}) c.push_back(Vpl{glm::vec3(a.position[t]), {0, 0, 1}, glm::vec3(1.f), t});
    pool.update({}, c, true);
    std::vector<bool> valid = vpl::validatePool(b, pool.vpls());
    // Texel 0 (x = -0.94) is outside the shifted view; the others moved 4 columns left.
    EXPECT_EQ(valid, (std::vector<bool>{false, true, true}));
    EXPECT_EQ(pool.vpls()[0].vpl.texel, -1);
    EXPECT_EQ(pool.vpls()[1].vpl.texel, 96);
    EXPECT_EQ(pool.vpls()[2].vpl.texel, 196);
    std::vector<Vpl> again = {Vpl{glm::vec3(b.position[96]), {0, 0, 1}, glm::vec3(1.f), 96},
                              Vpl{glm::vec3(b.position[100]), {0, 0, 1}, glm::vec3(1.f), 100}};
    auto r = pool.update(valid, again, true);
    EXPECT_EQ(r.addedSlots.size(), 1u);  // 96 is held; 100 is a new point
    EXPECT_EQ(pool.vpls().back().vpl.texel, 100);
}

TEST(RsmTexelOf, InconsistentRsmThrows) {
    RsmData rsm = castRsm({orthoTopDown()}, 8, {kFloor}, whiteFlux);
    rsm.clipFromWorld.clear();
    EXPECT_THROW(vpl::rsmTexelOf(rsm, {0, 0, 0}, {0, 0, 1}), std::invalid_argument);
}


// texelArea: a top-down orthographic view of the floor sees (2 / size)^2 per
// texel; a perspective view at an angle sees footprint^2 / cos.
TEST(RsmTexelOf, TexelAreaMatchesTheGeometry) {
    RsmData ortho = castRsm({orthoTopDown()}, 16, {kFloor}, whiteFlux);
    EXPECT_NEAR(vpl::texelArea(ortho, 5 * 16 + 7), (2.0 / 16) * (2.0 / 16), 1e-6);
    const glm::vec3 eye(0, -2, 2);  // 45 degrees above the floor, looking at the origin
    RsmData persp = castRsm({spot(eye, {0, 0, 0}, 20.f)}, 32, {kFloor}, whiteFlux);
    const int centre = 16 * 32 + 16;
    const double dist = glm::length(glm::vec3(persp.position[centre]) - eye);
    const double footprint = 2.0 * dist * std::tan(glm::radians(10.0)) / 32;
    EXPECT_NEAR(vpl::texelArea(persp, centre), footprint * footprint / std::cos(glm::radians(45.0)),
                0.05 * footprint * footprint);
    RsmData empty = castRsm({orthoTopDown()}, 4, {}, whiteFlux);
    EXPECT_EQ(vpl::texelArea(empty, 3), 0.0);
}

}  // namespace
