// Exact reuse (pipeline/effect_plan.h): a sequence rendered with reuse gives
// the same bytes, linear and display, as the same sequence with every pass run
// on every frame (render.reuse: false), and, for the modes that carry no state,
// as a fresh renderer given that frame alone. Three sequences: the camera moves
// under still lights, a light moves before a still camera, and nothing moves.
// The scene is the project's relic room under a spot (the indirect bounce's
// primary light) and a point light, so one light's shadow map is kept while
// the other's is drawn again. 64x64 with 48 VPLs keeps a frame near 50 ms on llvmpipe.
#include "gpu/renderer.h"
#include "io/formats/scene_source.h"
#include "pipeline/frame.h"
#include "gl_fixture.h"
#include "relic_room_two_lights.h"

#include <algorithm>
#include <functional>
#include <string>

using namespace vpl;

namespace {

constexpr int kSize = vpltest::kRelicRoomSize;
constexpr int kFrames = 4;

Config baseConfig(RenderMode mode) { return vpltest::relicRoomTwoLights(mode); }

// How frame f differs from frame 0 in a sequence.
using Move = std::function<void(Config&, int)>;
const Move kCameraMoves = [](Config& c, int f) { c.camera.position.x += 0.15f * float(f); };
const Move kSpotMoves = [](Config& c, int f) { c.lights[0].position->x -= 0.1f * float(f); };
const Move kNothingMoves = [](Config&, int) {};

std::vector<FrameSetup> sequence(const Scene& scene, RenderMode mode, const Move& move) {
    std::vector<FrameSetup> frames;
    for (int f = 0; f < kFrames; ++f) {
        Config c = baseConfig(mode);
        move(c, f);
        FrameSetup s = resolveFrame(scene, c, 0);
        s.frame = f;
        frames.push_back(s);
    }
    return frames;
}

std::vector<gpu::RenderedFrame> renderAll(const Scene& scene, RenderMode mode, bool reuse,
                                          const std::vector<FrameSetup>& frames) {
    RenderSettings rs = baseConfig(mode).render;
    rs.reuse = reuse;
    gpu::Renderer r(scene, rs, kSize, kSize);
    std::vector<gpu::RenderedFrame> out;
    for (const auto& f : frames) out.push_back(r.render(f));
    return out;
}

bool has(const std::vector<std::string>& v, const char* name) { return std::find(v.begin(), v.end(), name) != v.end(); }

class Reuse : public vpltest::DefaultBackendTest<::testing::TestWithParam<RenderMode>> {
protected:
    void expectExact(const Move& move, const char* what) {
        const Scene scene = loadScene("generated:relic_room");
        const RenderMode mode = GetParam();
        const auto frames = sequence(scene, mode, move);
        const auto kept = renderAll(scene, mode, true, frames);
        const auto fresh = renderAll(scene, mode, false, frames);
        for (int f = 0; f < kFrames; ++f) {
            EXPECT_TRUE(kept[f].linearRgb == fresh[f].linearRgb) << what << ", frame " << f << ": linear differs";
            EXPECT_TRUE(kept[f].displayRgba8 == fresh[f].displayRgba8) << what << ", frame " << f << ": display differs";
            EXPECT_TRUE(fresh[f].passesReused.empty()) << what << ", frame " << f << ": reuse off kept something";
        }
        // Without carried state a frame is a function of its setup alone: a renderer that saw only it agrees.
        if (mode != RenderMode::Pooled) {
            const auto alone = renderAll(scene, mode, true, {frames.back()});
            EXPECT_TRUE(alone[0].linearRgb == kept.back().linearRgb) << what << ": last frame differs from one rendered alone";
        }
        kept_ = kept;
    }
    std::vector<gpu::RenderedFrame> kept_;
};

TEST_P(Reuse, CameraMovingUnderStillLightsKeepsShadowMapsAndTheRsmExactly) {
    expectExact(kCameraMoves, "camera moves");
    for (int f = 1; f < kFrames; ++f) {
        const auto& k = kept_[f];
        EXPECT_TRUE(has(k.passesReused, "shadow")) << f;
        EXPECT_FALSE(has(k.passesRun, "shadow")) << f;
        EXPECT_TRUE(has(k.passesRun, "gbuffer")) << f;
        if (GetParam() != RenderMode::Direct) {
            EXPECT_TRUE(has(k.passesReused, "rsm")) << f;
            EXPECT_FALSE(has(k.passesRun, "rsm")) << f;
        }
        if (GetParam() == RenderMode::AllSm) EXPECT_EQ(k.pool.shadowMaps, 0) << f;
    }
}

TEST_P(Reuse, LightMovingBeforeAStillCameraKeepsTheGBufferAndTheOtherLightsMapExactly) {
    expectExact(kSpotMoves, "spot moves");
    for (int f = 1; f < kFrames; ++f) {
        const auto& k = kept_[f];
        EXPECT_TRUE(has(k.passesReused, "gbuffer")) << f;
        EXPECT_FALSE(has(k.passesRun, "gbuffer")) << f;
        // The spot's map is drawn again, the point light's kept.
        EXPECT_TRUE(has(k.passesRun, "shadow")) << f;
        EXPECT_TRUE(has(k.passesReused, "shadow")) << f;
        if (GetParam() != RenderMode::Direct) EXPECT_TRUE(has(k.passesRun, "rsm")) << f;
    }
}

TEST_P(Reuse, NothingMovingKeepsWholeFramesWithoutRunningAPassExceptThePoolStep) {
    expectExact(kNothingMoves, "nothing moves");
    const RenderMode mode = GetParam();
    // The whole frame is kept by rule without carried state; pooled keeps it
    // once its pool step leaves the VPLs as they were, which a full pool does
    // within a few still frames.
    const auto& last = kept_.back();
    EXPECT_TRUE(has(last.passesReused, "resolve")) << "the last still frame was rendered again";
    EXPECT_TRUE(has(last.passesReused, "gbuffer"));
    if (mode == RenderMode::Pooled) {
        for (const auto& p : last.passesRun) EXPECT_EQ(p, "validation") << "pooled ran " << p << " on a kept frame";
    } else {
        EXPECT_TRUE(last.passesRun.empty()) << last.passesRun.front();
        for (const auto& [pass, ms] : last.passMs) EXPECT_EQ(ms, 0.0) << pass << " was timed on a kept frame";
    }
    if (mode != RenderMode::Direct) EXPECT_TRUE(has(last.passesReused, "indirect"));
}

INSTANTIATE_TEST_SUITE_P(Modes, Reuse,
                         ::testing::Values(RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm),
                         [](const ::testing::TestParamInfo<RenderMode>& i) { return std::string(toString(i.param)); });

}  // namespace
