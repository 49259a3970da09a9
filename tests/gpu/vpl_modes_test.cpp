// The VPL modes against each other at equal VPL count. Visibility is what
// separates them: `rsm` shades VPLs without it (light leaks through walls),
// `allsm` renders a shadow map for every VPL every frame (the accuracy
// ceiling), `pooled` keeps shadowed VPLs across frames. The leak case is the
// project's own two_rooms scene: the light and a red floor in the left room,
// the camera in the right room, a wall with a door between them.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/scene_source.h"
#include "pipeline/frame.h"
#include "gl_fixture.h"
#include "gpu/two_rooms_spot.h"
#include "shared_scenes.h"
#include "test_util.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

using namespace vpl;

namespace {

constexpr int kSize = 64;

Config twoRoomsConfig(RenderMode mode) {
    Config cfg = vpltest::twoRoomsSpotConfig(mode, kSize);
    cfg.render.vplCount = 128;
    cfg.render.unpooledVpls = 16;
    cfg.render.shadowMapSize = 256;
    return cfg;
}

struct Render {
    std::vector<float> rgb;       // linear radiance
    std::vector<float> position;  // world xyzw per pixel
    gpu::RenderedFrame frame;
};

Render renderMode(const Scene& scene, Config cfg, RenderMode mode, int frames = 1) {
    cfg.render.mode = mode;
    gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
    Render out;
    for (int f = 0; f < frames; ++f) out.frame = r.render(resolveFrame(scene, cfg, 0));
    out.rgb = out.frame.linearRgb;
    out.position = r.readWorldPositions();
    return out;
}

// Mean red radiance over pixels that see the right room (x > 0.1, away from the door's wall).
double rightRoomMean(const Render& r, int channel) {
    double sum = 0;
    int n = 0;
    for (int i = 0; i < kSize * kSize; ++i) {
        if (r.position[i * 4 + 3] == 0.f || r.position[i * 4] < 0.1f) continue;
        sum += r.rgb[i * 3 + channel];
        ++n;
    }
    return n ? sum / n : 0;
}

class VplModes : public vpltest::GlBackendTest {};
// The costly cases (many frames, or a 31k-triangle scan) on the default back end alone.
class VplModesCostly : public vpltest::GlBackendTest {};

TEST_P(VplModes, PooledStopsTheLeakThroughTheWallThatRsmShows) {
    const Scene scene = loadScene("generated:two_rooms");
    const Config cfg = twoRoomsConfig(RenderMode::Pooled);
    const Render direct = renderMode(scene, cfg, RenderMode::Direct);
    const Render rsm = renderMode(scene, cfg, RenderMode::Rsm);
    const Render pooled = renderMode(scene, cfg, RenderMode::Pooled);
    const Render allsm = renderMode(scene, cfg, RenderMode::AllSm);
    for (const Render* r : {&direct, &rsm, &pooled, &allsm})
        for (float v : r->rgb) ASSERT_TRUE(std::isfinite(v));
    // Indirect red light in the right room (the direct light cannot reach it but through the door).
    const double d = rightRoomMean(direct, 0);
    const double leakRsm = rightRoomMean(rsm, 0) - d, leakPooled = rightRoomMean(pooled, 0) - d,
                 leakAllsm = rightRoomMean(allsm, 0) - d;
    std::printf("right-room indirect red: rsm %.5f pooled %.5f allsm %.5f (direct %.5f)\n", leakRsm, leakPooled,
                leakAllsm, d);
    EXPECT_GT(leakRsm, 0.0);
    EXPECT_LT(leakPooled, 0.5 * leakRsm);
    EXPECT_NEAR(leakPooled, leakAllsm, 0.25 * leakRsm + 1e-6);
}

TEST_P(VplModes, ShadowMapWorkMatchesEachMode) {
    const Scene scene = loadScene("generated:two_rooms");
    const Config cfg = twoRoomsConfig(RenderMode::Pooled);
    const Render allsm = renderMode(scene, cfg, RenderMode::AllSm);
    EXPECT_EQ(allsm.frame.pool.shadowMaps, cfg.render.vplCount);
    const Render rsm = renderMode(scene, cfg, RenderMode::Rsm);
    EXPECT_EQ(rsm.frame.pool.shadowMaps, 0);
    EXPECT_EQ(rsm.frame.pool.unpooled, cfg.render.vplCount);
    const Render pooled = renderMode(scene, cfg, RenderMode::Pooled);
    EXPECT_EQ(pooled.frame.pool.shadowMaps, pooled.frame.pool.added);
    EXPECT_EQ(pooled.frame.pool.size, cfg.render.poolCapacity());  // filled before the first frame
}

TEST_P(VplModes, StaticLightCausesNoChurnAndIdenticalFrames) {
    const Scene scene = loadScene("generated:two_rooms");
    Config cfg = twoRoomsConfig(RenderMode::Pooled);
    gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
    const FrameSetup f = resolveFrame(scene, cfg, 0);
    const auto first = r.render(f);
    const auto second = r.render(f);
    const auto third = r.render(f);
    EXPECT_EQ(second.pool.added, 0);
    EXPECT_EQ(second.pool.removedOccluded + second.pool.removedAged, 0);
    EXPECT_EQ(second.linearRgb, third.linearRgb);
    EXPECT_EQ(first.pool.size, third.pool.size);
}

// The pool's weights keep the image from drifting as it ages: after the light
// moves away and back, pooled (whose VPLs were partly sampled at the other pose)
// gives the same indirect light as a pool filled at the return pose.
TEST_P(VplModes, MovingAwayAndBackKeepsTheEnergy) {
    const Scene scene = loadScene("generated:two_rooms");
    Config cfg = twoRoomsConfig(RenderMode::Pooled);
    cfg.render.poolMinRemoved = 4;
    cfg.render.poolMaxAdded = 16;
    gpu::Renderer fresh(scene, cfg.render, cfg.width, cfg.height);
    FrameSetup home = resolveFrame(scene, cfg, 0);
    const auto reference = fresh.render(home);

    gpu::Renderer aged(scene, cfg.render, cfg.width, cfg.height);
    aged.render(home);
    FrameSetup away = home;
    for (int step = 1; step <= 6; ++step) {
        away.lights[0].position = home.lights[0].position + glm::vec3(0.15f * float(step), 0.f, 0.1f * float(step));
        aged.render(away);
    }
    const auto back = aged.render(home);
    auto total = [](const gpu::RenderedFrame& f) {
        double s = 0;
        for (float v : f.linearRgb) s += v;
        return s;
    };
    std::printf("image total: fresh %.4f after moving away and back %.4f (VPL flux %.4f vs %.4f)\n", total(reference),
                total(back), reference.pool.totalFlux, back.pool.totalFlux);
    EXPECT_NEAR(total(back), total(reference), 0.05 * total(reference));
}

// The Cornell box with its spot light: pooled stays close to allsm's indirect
// light at equal VPL count, and rsm (no visibility) is further from it. The
// floor pixels the blocks shadow from the light are the region compared for
// leaks: they are lit only indirectly, by walls and block faces that the blocks
// partly hide from them, which rsm ignores.
TEST_P(VplModes, CornellPooledIsCloseToAllsm) {
    VPL_REQUIRE_SCENES(scenes);
    const Scene scene = loadScene(scenes + "/cornell_box/CornellBox_spot.glb");
    Config cfg;
    cfg.width = cfg.height = kSize;
    cfg.render.vplCount = 128;
    cfg.render.unpooledVpls = 16;
    cfg.render.shadowMapSize = 256;
    cfg.render.toneMap = ToneMap::Clamp;
    const Render direct = renderMode(scene, cfg, RenderMode::Direct);
    const Render rsm = renderMode(scene, cfg, RenderMode::Rsm);
    const Render pooled = renderMode(scene, cfg, RenderMode::Pooled);
    const Render allsm = renderMode(scene, cfg, RenderMode::AllSm);
    double errPooled = 0, errRsm = 0, total = 0, shadowRsm = 0, shadowPooled = 0;
    for (size_t i = 0; i < direct.rgb.size(); ++i) {
        const double ref = allsm.rgb[i] - direct.rgb[i];
        errPooled += std::abs(pooled.rgb[i] - allsm.rgb[i]);
        errRsm += std::abs(rsm.rgb[i] - allsm.rgb[i]);
        total += std::abs(ref);
        const size_t px = i / 3;
        const bool floor = direct.position[px * 4 + 3] != 0.f && std::abs(direct.position[px * 4 + 1]) < 1e-3f;
        if (floor && direct.rgb[px * 3] == 0.f) {  // floor in the blocks' direct shadow
            shadowRsm += rsm.rgb[i];
            shadowPooled += pooled.rgb[i];
        }
    }
    std::printf("Cornell: |pooled-allsm| %.4f, |rsm-allsm| %.4f of allsm's indirect; shadowed floor rsm %.3f pooled %.3f\n",
                errPooled / total, errRsm / total, shadowRsm, shadowPooled);
    // rsm and allsm draw the same VPLs (same seed, same RSM), so their difference
    // is visibility alone, while pooled's VPLs were drawn differently: per-pixel
    // distance to allsm is VPL noise here, not a ranking of the methods (that
    // needs the reference renderer). The bound is from measurement: 0.21 at 128
    // VPLs and 64x64 on both back ends.
    EXPECT_LT(errPooled / total, 0.3);
    EXPECT_LT(shadowPooled, shadowRsm);
}

double sum(const std::vector<float>& v, int channel) {
    double s = 0;
    for (std::size_t i = channel; i < v.size(); i += 3) s += v[i];
    return s;
}

// A slow sweep: the spot slides 3 cm a frame across the left room for 16
// frames. At every pose, pooled's indirect light (image minus direct) must
// match allsm's at the same pose in each colour channel, with no drift as the
// pool ages: VPLs sampled under earlier poses must not brighten, darken or
// tint the image. allsm draws its VPLs afresh each frame with full
// visibility, so it is the unbiased VPL estimate at that pose. Both are
// noisy (a few VPLs near corners dominate), so the test sums four seeds and
// uses a larger clamp (0.1 of the scene radius) than the default: the clamp
// is applied to both alike and is linear in the VPL weights being tested.
TEST_P(VplModesCostly, SlowSweepTracksAllsmWithoutDrift) {
    const Scene scene = loadScene("generated:two_rooms");
    Config cfg = twoRoomsConfig(RenderMode::Pooled);
    cfg.width = cfg.height = 32;
    // The camera looks into the lit room so the indirect light is large.
    cfg.camera.kind = CameraSpec::Kind::LookAt;
    cfg.camera.position = glm::vec3(1.2f, 1.5f, 1.2f);
    cfg.camera.target = glm::vec3(-1.5f, 0.3f, -0.3f);
    cfg.camera.yfovRad = 1.2f;
    cfg.render.indirectClamp = 0.1f;
    const int frames = 16, seeds = 4;
    std::vector<double> pooledSum(frames * 3, 0.0), allsmSum(frames * 3, 0.0);
    const FrameSetup home = resolveFrame(scene, cfg, 0);
    cfg.render.mode = RenderMode::Direct;
    gpu::Renderer direct(scene, cfg.render, cfg.width, cfg.height);
    for (int s = 0; s < seeds; ++s) {
        cfg.render.seed = 1000 + std::uint64_t(s);
        cfg.render.mode = RenderMode::Pooled;
        gpu::Renderer pooled(scene, cfg.render, cfg.width, cfg.height);
        cfg.render.mode = RenderMode::AllSm;
        gpu::Renderer allsm(scene, cfg.render, cfg.width, cfg.height);
        for (int f = 0; f < frames; ++f) {
            FrameSetup at = home;
            at.lights[0].position += glm::vec3(0.03f * float(f), 0.f, -0.015f * float(f));
            const auto d = direct.render(at), p = pooled.render(at), a = allsm.render(at);
            for (int c = 0; c < 3; ++c) {
                pooledSum[f * 3 + c] += sum(p.linearRgb, c) - sum(d.linearRgb, c);
                allsmSum[f * 3 + c] += sum(a.linearRgb, c) - sum(d.linearRgb, c);
            }
        }
    }
    double worst = 0, firstQuarter = 0, lastQuarter = 0;
    for (int f = 0; f < frames; ++f)
        for (int c = 0; c < 3; ++c) {
            ASSERT_GT(allsmSum[f * 3 + c], 0.0);
            const double ratio = pooledSum[f * 3 + c] / allsmSum[f * 3 + c];
            worst = std::max(worst, std::abs(ratio - 1.0));
            if (f < frames / 4) firstQuarter += ratio / (3.0 * frames / 4);
            if (f >= frames - frames / 4) lastQuarter += ratio / (3.0 * frames / 4);
        }
    std::printf("slow sweep, pooled / allsm indirect per channel and frame: worst |ratio - 1| %.4f, "
                "mean of the first quarter %.4f, of the last %.4f\n", worst, firstQuarter, lastQuarter);
    // Measured on both back ends (llvmpipe): worst 0.18, quarters 0.907 and 0.935. The
    // level is noise-bound (each seed's allsm and pool err alike over all
    // frames: 48 seeds bring fresh pools within 1.5% of allsm), the drift
    // much less so.
    EXPECT_LT(worst, 0.25);
    EXPECT_NEAR(firstQuarter, 1.0, 0.15);
    EXPECT_NEAR(lastQuarter, firstQuarter, 0.06) << "the pooled image drifts as the pool ages";
}

// The statue scan under the automatic key light: the only indirect light is
// the bust's own, between the wreath, the face and the folds of the cloak,
// where visibility matters. rsm (no visibility) adds light that the bust hides
// from itself, so its indirect light exceeds allsm's; pooled's stays near allsm's.
TEST_P(VplModesCostly, StatuePooledKeepsTheSelfOcclusionThatRsmMisses) {
    VPL_REQUIRE_SCENES(scenes);
    const Scene scene = loadScene(scenes + "/statue_bust_man_wreath/BustManWreath.glb");
    Config cfg;
    cfg.width = cfg.height = kSize;
    cfg.render.vplCount = 128;
    cfg.render.unpooledVpls = 16;
    cfg.render.toneMap = ToneMap::Clamp;
    // The view this test was measured from: the automatic camera's before its
    // framing kept a margin (the bounding sphere tangent to the field of view).
    // At 64^2 the bust's indirect light comes from a few VPLs, and the margin
    // alone moved pooled / allsm from 0.91 to 0.897.
    {
        const glm::vec3 centre = scene.bounds.center();
        cfg.camera.kind = CameraSpec::Kind::LookAt;
        cfg.camera.target = centre;
        cfg.camera.position =
            centre + glm::normalize(glm::vec3(0.f, 0.4f, 1.f)) * (scene.bounds.radius() / std::sin(cfg.camera.yfovRad * 0.5f));
    }
    // The studio rig's key alone (the automatic light this test was measured
    // under): with the fill and rim the 128 VPLs are shared by three lights and
    // the few near-field VPLs that light the bust at 64^2 move pooled / allsm
    // by more than the 10% asked (0.81-1.12 at 128-384 VPLs, measured).
    const FrameLight key = resolveFrame(scene, cfg, 0).lights.at(0);
    LightSpec spot;
    spot.name = "key";
    spot.type = LightType::Spot;
    spot.position = key.position;
    spot.target = key.position + key.direction;
    spot.intensity = key.intensity;
    spot.innerConeRad = key.innerConeRad;
    spot.outerConeRad = key.outerConeRad;
    cfg.lights = {spot};
    // Every VPL at every pixel: the test is about visibility. The bust's
    // indirect light at 64^2 comes from a few near-field VPLs, and
    // interleaving them (which shades each at one pixel of a block) moves
    // pooled / allsm by more than the 10% asked here: 0.59-1.14 at k = 2-4
    // over seeds 0-2 (measured), against 0.91 at k = 1, seed 0.
    cfg.render.interleave = 1;
    const Render direct = renderMode(scene, cfg, RenderMode::Direct);
    const Render rsm = renderMode(scene, cfg, RenderMode::Rsm);
    const Render pooled = renderMode(scene, cfg, RenderMode::Pooled);
    const Render allsm = renderMode(scene, cfg, RenderMode::AllSm);
    for (const Render* r : {&rsm, &pooled, &allsm})
        for (float v : r->rgb) ASSERT_TRUE(std::isfinite(v));
    double iRsm = 0, iPooled = 0, iAllsm = 0;
    for (int c = 0; c < 3; ++c) {
        iRsm += sum(rsm.rgb, c) - sum(direct.rgb, c);
        iPooled += sum(pooled.rgb, c) - sum(direct.rgb, c);
        iAllsm += sum(allsm.rgb, c) - sum(direct.rgb, c);
    }
    std::printf("statue indirect total: rsm %.3f pooled %.3f allsm %.3f\n", iRsm, iPooled, iAllsm);
    ASSERT_GT(iAllsm, 0.0);
    EXPECT_GT(iRsm, 1.1 * iAllsm);
    EXPECT_NEAR(iPooled / iAllsm, 1.0, 0.1);
}

// Every shared scene renders in every mode with nothing non-finite, two frames
// each with the light moved in between (so pooled validates, retires and adds).
// On the default back end: VplModes' cheaper cases cover both.
class VplModesSharedScene : public vpltest::DefaultBackendTest<::testing::TestWithParam<vpltest::SharedScene>> {};

TEST_P(VplModesSharedScene, RendersInEveryModeWithNothingNonFinite) {
    VPL_REQUIRE_SCENES(scenes);
    const std::string path = scenes + "/" + GetParam().path;
    const Scene scene = loadScene(path);
    Config cfg;
    cfg.width = cfg.height = 32;
    cfg.render.vplCount = 24;
    cfg.render.unpooledVpls = 8;
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm}) {
        cfg.render.mode = mode;
        gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
        FrameSetup f = resolveFrame(scene, cfg, 0);
        for (int k = 0; k < 2; ++k) {
            if (k == 1)
                for (auto& l : f.lights) l.position += glm::vec3(0.03f * scene.bounds.radius());
            const auto out = r.render(f);
            for (float v : out.linearRgb) ASSERT_TRUE(std::isfinite(v)) << path << " " << toString(mode);
            ASSERT_TRUE(std::isfinite(out.pool.totalFlux)) << path << " " << toString(mode);
        }
    }
}

VPL_ON_EVERY_SHARED_SCENE(VplModesSharedScene);

VPL_ON_BOTH_BACKENDS(VplModes);
VPL_ON_DEFAULT_BACKEND(VplModesCostly);

}  // namespace
