// Interleaved VPL sampling (render.interleave = k): each pixel of a k x k
// block gathers one of k^2 VPL subsets, scaled by k^2, and a geometry-aware
// k x k filter combines them. With the same VPLs (rsm mode, one seed) the
// filtered image must carry the same light as k = 1's on average, and no
// light may cross a depth discontinuity.
//
// The scene, built here so every quantity is known: a floor (y = 0) seen
// straight down by the top camera; a wall at z = -2, outside the view, lit
// low by a horizontal spot, whose VPLs light the floor (the floor's own VPLs
// are coplanar with it and add nothing); and a plate at y = 1.5 between the
// camera and the floor, facing up. Every VPL lies below the plate's plane
// (the lit wall ends near y = 1.3), so k = 1 gives the plate's top no
// indirect light at all, while the floor around it has plenty: a filter
// that averaged across the plate's edge would carry light onto it.
#include "hard/hard_util.h"
#include "plane_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace vpl;
using namespace vplhard;

namespace {

constexpr float kPlateY = 1.5f;

Scene wallFloorScene(bool withPlate) {
    Scene s;
    s.sourcePath = "test:wall_floor";
    const int grey = addMaterial(s, glm::vec3(0.8f), "grey");
    addMesh(s, makeQuad({-4, 0, 4}, {8, 0, 0}, {0, 0, -8}), grey, "floor");           // normal +y
    addMesh(s, makeQuad({-4, 0, -2}, {8, 0, 0}, {0, 3, 0}), grey, "wall");            // normal +z
    if (withPlate) addMesh(s, makeQuad({-0.5f, kPlateY, 0.5f}, {1, 0, 0}, {0, 0, -1}), grey, "plate");  // +y
    return s;
}

Config wallFloorConfig(int interleave, bool tiled = true) {
    Config cfg;
    cfg.width = cfg.height = kSize;
    cfg.camera.kind = CameraSpec::Kind::LookAt;
    cfg.camera.position = vpltest::topCamera().position;
    cfg.camera.target = glm::vec3(0);
    cfg.camera.up = glm::vec3(0, 0, -1);
    cfg.camera.yfovRad = glm::radians(60.f);
    cfg.gltfLights = false;
    cfg.lights.push_back(spotLight({0, 0.6f, 1.f}, {0, 0.6f, -2.f}, 60.f, 10.f, 15.f));
    cfg.render.mode = RenderMode::Rsm;  // fresh VPLs from one seed: every k shades the same set
    cfg.render.toneMap = ToneMap::Clamp;
    cfg.render.shadowMapSize = 256;
    cfg.render.rsmSize = 64;
    cfg.render.vplCount = 256;
    cfg.render.interleave = interleave;
    cfg.render.tiled = tiled;
    return cfg;
}

struct Indirect {
    std::vector<double> luminance;   // indirect light per pixel: the mode's image minus direct light's
    std::vector<float> position;     // render-space xyzw per pixel (w = 0: nothing seen)
    gpu::RenderedFrame frame;
};

Indirect renderIndirect(const Scene& scene, const Config& cfg) {
    Indirect out;
    Config direct = cfg;
    direct.render.mode = RenderMode::Direct;
    gpu::Renderer d(scene, direct.render, cfg.width, cfg.height);
    const gpu::RenderedFrame base = d.render(resolveFrame(scene, direct, 0));
    gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
    out.frame = r.render(resolveFrame(scene, cfg, 0));
    out.position = r.readWorldPositions();
    for (int i = 0; i < cfg.width * cfg.height; ++i) out.luminance.push_back(luminanceAt(out.frame, i) - luminanceAt(base, i));
    return out;
}

double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
}

class Interleave : public vpltest::GlBackendTest {};

// On the floor alone the indirect light is smooth and the filter rejects no
// neighbour, so each of the k^2 subsets is evaluated once per pixel, shifted
// by at most k - 1 pixels: the image mean differs from k = 1's only by that
// shift at the image's border, ~(k - 1)/64 of the pixels times the light's
// relative change over a few pixels there; 1% bounds it for k <= 4 with room.
TEST_P(Interleave, TheFilteredEstimateCarriesTheSameLightAsEveryVplAtEveryPixel) {
    const Scene scene = wallFloorScene(false);
    const Indirect all = renderIndirect(scene, wallFloorConfig(1));
    const double reference = mean(all.luminance);
    ASSERT_GT(reference, 1e-4) << "the wall's VPLs must light the floor for this test to mean anything";
    for (int k : {2, 3, 4}) {
        const Indirect inter = renderIndirect(scene, wallFloorConfig(k));
        ASSERT_TRUE(allFinite(inter.frame.linearRgb));
        const double m = mean(inter.luminance);
        // Per pixel the estimate is noisier (k^2 times fewer VPLs before the filter); on average it is the same.
        double worst = 0;
        for (std::size_t i = 0; i < all.luminance.size(); ++i)
            worst = std::max(worst, std::abs(inter.luminance[i] - all.luminance[i]) / std::max(all.luminance[i], 1e-6));
        std::printf("k=%d: mean indirect %.6g against %.6g (ratio %.5f), worst pixel off by %.1f%%\n", k, m, reference,
                    m / reference, 100 * worst);
        EXPECT_NEAR(m / reference, 1.0, 0.01) << "k=" << k;
    }
}

TEST_P(Interleave, NoIndirectLightCrossesADepthDiscontinuity) {
    const Scene scene = wallFloorScene(true);
    const Indirect all = renderIndirect(scene, wallFloorConfig(1));
    // Pixels on the plate (y = 1.5), and floor pixels within 4 pixels of one.
    std::vector<int> plate, floorNearPlate;
    auto onPlate = [&](int x, int y) { return all.position[(y * kSize + x) * 4 + 1] > kPlateY - 0.01f; };
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            if (onPlate(x, y)) {
                plate.push_back(y * kSize + x);
                continue;
            }
            bool near = false;
            for (int dy = -4; dy <= 4; ++dy)
                for (int dx = -4; dx <= 4; ++dx) {
                    const int qx = x + dx, qy = y + dy;
                    near |= qx >= 0 && qy >= 0 && qx < kSize && qy < kSize && onPlate(qx, qy);
                }
            if (near) floorNearPlate.push_back(y * kSize + x);
        }
    ASSERT_GT(plate.size(), 50u);
    ASSERT_GT(floorNearPlate.size(), 50u);
    double plateLight = 0, floorLight = 0;
    for (int i : plate) plateLight = std::max(plateLight, std::abs(all.luminance[std::size_t(i)]));
    for (int i : floorNearPlate) floorLight += all.luminance[std::size_t(i)] / double(floorNearPlate.size());
    ASSERT_LT(plateLight, 1e-6) << "k = 1 must leave the plate without indirect light";
    ASSERT_GT(floorLight, 1e-3) << "the floor beside the plate must be lit, or a leak could not show";
    for (int k : {2, 3, 4}) {
        const Indirect inter = renderIndirect(scene, wallFloorConfig(k));
        double leak = 0;
        for (int i : plate) leak = std::max(leak, std::abs(inter.luminance[std::size_t(i)]));
        EXPECT_LT(leak, 1e-6 * floorLight + 1e-7) << "k=" << k << ": light from the floor reached the plate";
        double floorInter = 0;
        for (int i : floorNearPlate) floorInter += inter.luminance[std::size_t(i)] / double(floorNearPlate.size());
        // The floor at the plate's edge loses the plate's windows, not its light.
        EXPECT_NEAR(floorInter / floorLight, 1.0, 0.1) << "k=" << k;
    }
}

TEST_P(Interleave, TiledAndPerPixelGatheringGiveTheSameImage) {
    const Scene scene = wallFloorScene(true);
    for (int k : {1, 3}) {
        Config tiled = wallFloorConfig(k, true), perPixel = wallFloorConfig(k, false);
        gpu::Renderer a(scene, tiled.render, kSize, kSize), b(scene, perPixel.render, kSize, kSize);
        const auto fa = a.render(resolveFrame(scene, tiled, 0));
        const auto fb = b.render(resolveFrame(scene, perPixel, 0));
        EXPECT_EQ(fa.linearRgb, fb.linearRgb) << "k=" << k;
    }
}

// Per-pixel gathering draws the VPLs in chunks of VPLS_PER_CHUNK (a uniform
// block each) summed by blending; the tiled gather walks them all in one
// pass. Past one chunk the two agree up to float summation order, with every
// chunk counted and, interleaved, each pixel's subset taken from the whole
// set's numbering (816 VPLs a chunk is not a multiple of k^2 = 9 or 4).
TEST_P(Interleave, PerPixelChunksAddUpToTheTiledGather) {
    const Scene scene = wallFloorScene(true);
    for (int k : {1, 2, 3}) {
        Config tiled = wallFloorConfig(k, true), perPixel = wallFloorConfig(k, false);
        tiled.render.vplCount = perPixel.render.vplCount = 2000;  // three chunks, the last one partial
        gpu::Renderer a(scene, tiled.render, kSize, kSize), b(scene, perPixel.render, kSize, kSize);
        const auto fa = a.render(resolveFrame(scene, tiled, 0));
        const auto fb = b.render(resolveFrame(scene, perPixel, 0));
        ASSERT_EQ(fa.linearRgb.size(), fb.linearRgb.size());
        double worst = 0, sum = 0;
        for (std::size_t i = 0; i < fa.linearRgb.size(); ++i) {
            const double x = fa.linearRgb[i], y = fb.linearRgb[i];
            worst = std::max(worst, std::abs(x - y) / (std::max(std::abs(x), std::abs(y)) + 1e-3));
            sum += x;
        }
        EXPECT_GT(sum, 0.0) << "k=" << k;
        EXPECT_LT(worst, 1e-4) << "k=" << k << ": per-pixel chunks differ from the tiled gather";
    }
}

TEST_P(Interleave, AStaticPooledSequenceStaysBitIdentical) {
    const Scene scene = wallFloorScene(true);
    Config cfg = wallFloorConfig(3);
    cfg.render.mode = RenderMode::Pooled;
    cfg.render.unpooledVpls = 32;
    gpu::Renderer r(scene, cfg.render, kSize, kSize);
    const FrameSetup f = resolveFrame(scene, cfg, 0);
    const auto first = r.render(f);
    const auto second = r.render(f);
    EXPECT_EQ(first.linearRgb, second.linearRgb);
    EXPECT_EQ(second.pool.added, 0);
}

VPL_ON_BOTH_BACKENDS(Interleave);

}  // namespace
