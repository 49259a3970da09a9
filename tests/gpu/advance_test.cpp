// Renderer::advance (pooled mode): stepping the pool through frames without
// drawing them leaves the renderer where rendering them would have: every
// frame rendered afterwards is the same bytes, linear and display, as in the
// sequence rendered whole, and the stepped frames report the same statistics.
// This is what chunks (docs/farm.md), --resume and frame selections rest on.
// The spot moves, holds still (the RSM is kept), turns off (the pool drains)
// and moves again; with reuse on and off.
#include "gpu/renderer.h"
#include "io/formats/scene_source.h"
#include "pipeline/frame.h"
#include "pipeline/sequence.h"
#include "gl_fixture.h"
#include "relic_room_two_lights.h"

#include <algorithm>
#include <string>

using namespace vpl;

namespace {

constexpr int kSize = vpltest::kRelicRoomSize;
constexpr int kFrames = 10;

Config baseConfig(bool reuse) {
    Config cfg = vpltest::relicRoomTwoLights(RenderMode::Pooled);
    cfg.render.reuse = reuse;
    return cfg;
}

// Frames 0-2 the spot moves, 3-5 it holds still, 6 it is off, 7-9 it moves on.
std::vector<FrameSetup> sequence(const Scene& scene, bool reuse) {
    std::vector<FrameSetup> frames;
    for (int f = 0; f < kFrames; ++f) {
        Config c = baseConfig(reuse);
        const int moved = f <= 2 ? f : f <= 6 ? 2 : f - 4;
        c.lights[0].position->x -= 0.25f * float(moved);
        if (f == 6) c.lights[0].intensity = 0.f;
        FrameSetup s = resolveFrame(scene, c, 0);
        s.frame = f;
        frames.push_back(s);
    }
    return frames;
}

FrameStats statsOf(const gpu::RenderedFrame& r, int frame) {
    FrameStats s;
    s.frame = frame;
    s.mode = "pooled";
    s.passMs = r.passMs;
    s.pool.size = r.pool.size;
    s.pool.added = r.pool.added;
    s.pool.removedOccluded = r.pool.removedOccluded;
    s.pool.removedAged = r.pool.removedAged;
    s.pool.shadowMaps = r.pool.shadowMaps;
    s.pool.unpooled = r.pool.unpooled;
    s.pool.meanAge = r.pool.meanAge;
    s.pool.maxAge = r.pool.maxAge;
    s.pool.totalFlux = r.pool.totalFlux;
    return s;
}

class Advance : public vpltest::DefaultBackendTest<::testing::TestWithParam<bool>> {};

TEST_P(Advance, FramesAfterSteppedOnesAreTheWholeSequencesBytes) {
    const bool reuse = GetParam();
    const Scene scene = loadScene("generated:relic_room");
    const auto frames = sequence(scene, reuse);
    const RenderSettings rs = baseConfig(reuse).render;
    std::vector<gpu::RenderedFrame> whole;
    {
        gpu::Renderer r(scene, rs, kSize, kSize);
        for (const auto& f : frames) whole.push_back(r.render(f));
    }
    // Chunks starting at 1, 4 (inside the still stretch: the RSM kept while stepping), 7 (after the
    // spot was off) and 9; then every other frame stepped, as a selection 0-9:2 does.
    for (int start : {1, 4, 7, 9}) {
        gpu::Renderer r(scene, rs, kSize, kSize);
        for (int f = 0; f < start; ++f) {
            const auto stepped = r.advance(frames[f]);
            EXPECT_EQ(statsDifference(statsOf(stepped, f), statsOf(whole[f], f)), "")
                << "chunk at " << start << ", stepped frame " << f;
            EXPECT_TRUE(stepped.linearRgb.empty());
            for (const auto& p : stepped.passesRun)
                EXPECT_TRUE(p == "rsm" || p == "validation") << "advance ran " << p << " on frame " << f;
        }
        for (int f = start; f < kFrames; ++f) {
            const auto out = r.render(frames[f]);
            EXPECT_TRUE(out.linearRgb == whole[f].linearRgb) << "chunk at " << start << ", frame " << f << ": linear differs";
            EXPECT_TRUE(out.displayRgba8 == whole[f].displayRgba8) << "chunk at " << start << ", frame " << f << ": display differs";
            EXPECT_EQ(statsDifference(statsOf(out, f), statsOf(whole[f], f)), "") << "chunk at " << start << ", frame " << f;
            // The first frame drawn also draws the maps of the VPLs the steps added that are still
            // in the pool (none at 7: the pool drained while the spot was off).
            if (f == start && start != 7)
                EXPECT_GT(out.vplShadowMapsDrawn, out.pool.shadowMaps) << "chunk at " << start;
            else if (f > start)
                EXPECT_EQ(out.vplShadowMapsDrawn, out.pool.shadowMaps) << "chunk at " << start << ", frame " << f;
        }
    }
    {
        gpu::Renderer r(scene, rs, kSize, kSize);
        for (int f = 0; f < kFrames; ++f) {
            if (f % 2) {
                r.advance(frames[f]);
                continue;
            }
            const auto out = r.render(frames[f]);
            EXPECT_TRUE(out.linearRgb == whole[f].linearRgb) << "every other frame stepped, frame " << f;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Reuse, Advance, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& i) { return std::string(i.param ? "on" : "off"); });

TEST(AdvanceModes, OnlyPooledModeCarriesStateToStep) {
    std::unique_ptr<gpu::GlContext> ctx;
    try {
        ctx = gpu::GlContext::create(Backend::Auto);
    } catch (const RuntimeFailure& e) {
        GTEST_SKIP() << "no GL back end: " << e.what();
    }
    const Scene scene = loadScene("generated:relic_room");
    RenderSettings rs = baseConfig(true).render;
    rs.mode = RenderMode::Rsm;
    gpu::Renderer r(scene, rs, kSize, kSize);
    EXPECT_THROW(r.advance(sequence(scene, true)[0]), std::logic_error);
}

}  // namespace
