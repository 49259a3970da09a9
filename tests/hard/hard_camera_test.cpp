// A camera inside geometry: inside a closed box floating in a lit room, and
// inside the solid dividing wall of two_rooms with the light in the right
// room. No light can reach these surfaces, so the reference is black. What a
// shadow-mapped renderer may show is light leaking past the biases near the
// enclosure's edges: direct light only within a few shadow-map texels of an
// edge (exactly black beyond), indirect light from shadowed VPLs only a small
// fraction of what rsm (no visibility) leaks. Every pixel must see the
// enclosure (the near plane must not clip it) at a finite position inside it.
#include "hard_util.h"

#include "io/formats/scene_source.h"

using namespace vpl;
using namespace vplhard;

namespace {

class HardCamera : public HardTest {};

// Distance from p (on the enclosure's boundary) to the nearest face plane other than its own.
float edgeDistance(const glm::vec3& p, const Bounds& b) {
    float best = 1e30f;
    for (int c = 0; c < 3; ++c)
        for (float plane : {b.min[c], b.max[c]}) {
            const float d = std::abs(p[c] - plane);
            if (d > 1e-4f) best = std::min(best, d);
        }
    return best;
}

// Seen from inside, an enclosure's faces are back faces: its materials are made
// double-sided, as glTF has a surface meant to be seen from both sides (a
// single-sided one is culled and the camera sees through it: AuthoredSurfaces).
Scene doubleSided(Scene scene) {
    for (auto& m : scene.materials) m.doubleSided = true;
    return scene;
}

void expectDarkInside(const Scene& scene, const Config& cfg, const Bounds& inside) {
    // The spot's 2D shadow map spans its cone plus 2 degrees a side (gpu/render_space.cpp).
    const FrameSetup setup = resolveFrame(scene, cfg, 0);
    const FrameLight& light = setup.lights[0];
    const float texelAtUnitDist =
        2.f * std::tan(light.outerConeRad + glm::radians(2.f)) / float(cfg.render.shadowMapSize);
    double leak[4] = {};
    const RenderMode modes[4] = {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm};
    for (int m = 0; m < 4; ++m) {
        SCOPED_TRACE(toString(modes[m]));
        const auto frames = renderChecked(scene, withMode(cfg.render, modes[m]), {setup});
        const Frame& f = frames[0];
        if (modes[m] != RenderMode::Direct) {
            EXPECT_GT(f.img.pool.totalFlux, 0.0) << "the room outside should be lit";
        }
        int outside = 0, uncovered = 0, litBeyondEdges = 0;
        for (int i = 0; i < kSize * kSize; ++i) {
            const float* p = &f.positions[std::size_t(i) * 4];
            if (p[3] == 0.f) {
                ++uncovered;
                continue;
            }
            const glm::vec3 q(p[0], p[1], p[2]);
            outside += glm::any(glm::lessThan(q, inside.min - 1e-4f)) || glm::any(glm::greaterThan(q, inside.max + 1e-4f));
            leak[m] += f.img.linearRgb[std::size_t(i) * 3];
            const float band = 3.f * texelAtUnitDist * glm::length(light.position - q);
            if (modes[m] == RenderMode::Direct && f.img.linearRgb[std::size_t(i) * 3] > 0.f && edgeDistance(q, inside) > band)
                ++litBeyondEdges;
        }
        EXPECT_EQ(uncovered, 0) << "the near plane clips the enclosure";
        EXPECT_EQ(outside, 0);
        EXPECT_EQ(litBeyondEdges, 0) << "direct light inside, beyond 3 shadow texels from an edge";
    }
    // Indirect light that leaks in, relative to rsm's (which ignores visibility).
    const double rsmLeak = leak[1] - leak[0], pooledLeak = leak[2] - leak[0], allsmLeak = leak[3] - leak[0];
    std::printf("indirect leak: rsm %.4f, pooled %.4f (%.2f%%), allsm %.5f (%.2f%%); direct %.4f\n", rsmLeak, pooledLeak,
                100 * pooledLeak / rsmLeak, allsmLeak, 100 * allsmLeak / rsmLeak, leak[0]);
    EXPECT_GT(rsmLeak, 0.0);
    EXPECT_LT(allsmLeak, 0.03 * rsmLeak);  // measured 0-1.8%
    // Pooled's unpooled VPLs have no visibility: they carry the strata the pool
    // misses (here the dim light that came through the door: measured 6-53%),
    // so pooled leaks at worst as rsm does (method.md, robustness).
    EXPECT_LT(pooledLeak, rsmLeak);
}

Config insideConfig(const glm::vec3& eye, const glm::vec3& target, float fovDeg, const LightSpec& light) {
    Config cfg = lookAtConfig(eye, target, fovDeg);
    cfg.lights.push_back(light);
    // Biases are a few shadow-map texels: at these sizes they stay below the
    // 0.1 m wall's thickness at the distances here (at 256^2 and 64^2 light
    // leaks through it when the wall is seen from inside).
    cfg.render.shadowMapSize = 1024;
    cfg.render.vplShadowMapSize = 128;
    cfg.render.vplCount = 64;  // keeps allsm's 64 x 5 faces of 128^2 affordable on llvmpipe
    cfg.render.unpooledVpls = 8;
    return cfg;
}

TEST_P(HardCamera, InsideAClosedBoxInALitRoom) {
    Scene scene = closedRoom({-2, 0, -2}, {2, 3, 2}, glm::vec3(0.7f));
    const Bounds box{glm::vec3(-0.4f, 0.8f, -0.3f), glm::vec3(0.4f, 1.4f, 0.3f)};
    addMesh(scene, makeBox(box.min, box.max), addMaterial(scene, glm::vec3(0.8f), "box"), "box");
    expectDarkInside(doubleSided(scene),
                     insideConfig({0.1f, 1.1f, 0.05f}, {-0.3f, 0.9f, -1.f}, 90.f,
                                  spotLight({1.2f, 2.8f, 1.2f}, {0, 0, 0}, 40.f, 30, 60)),
                     box);
}

TEST_P(HardCamera, InsideTheDividingWallOfTwoRooms) {
    const Scene scene = doubleSided(loadScene("generated:two_rooms"));
    // Pier z in [0.4, 1.5] of the wall x in [-0.05, 0.05], looking at either face.
    const Bounds pier{glm::vec3(-0.05f, 0.f, 0.4f), glm::vec3(0.05f, 2.5f, 1.5f)};
    for (float lookX : {1.f, -1.f}) {
        SCOPED_TRACE(lookX);
        expectDarkInside(scene,
                         insideConfig({0.f, 1.f, 0.9f}, {lookX, 1.f, 0.9f}, 60.f,
                                      spotLight({1.5f, 2.4f, 0.f}, {1.f, 0.f, 0.f}, 40.f, 30, 60)),
                         pier);
    }
}

VPL_HARD_DEFAULT_BACKEND(HardCamera);

}  // namespace
