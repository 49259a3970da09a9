// The limits of pipeline/render_limits.h with made-up device limits: every
// refusal names the setting's place (a config line with its key, or the
// option) and the limit. The numbers are the first ones past each limit, and
// llvmpipe's (2048 array layers, 16384 texels per side) where a device is needed.
#include "pipeline/render_limits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>

using namespace vpl;

namespace {

std::string refusal(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

RenderSettings counts(RenderMode mode, int vpls, int unpooled, bool unpooledSet) {
    RenderSettings s;
    s.mode = mode;
    s.vplCount = vpls;
    s.vplCountWhere = SourceLoc{"a.yaml", 3, 9, "render.vpls"};
    s.unpooledVpls = unpooled;
    s.unpooledVplsSet = unpooledSet;
    if (unpooledSet) s.unpooledVplsWhere = SourceLoc{"a.yaml", 4, 18, "render.unpooled_vpls"};
    return s;
}

DeviceLimits llvmpipe() {
    DeviceLimits l;
    l.maxTextureSize = l.maxRenderbufferSize = l.maxViewportWidth = l.maxViewportHeight = 16384;
    l.maxArrayTextureLayers = 2048;
    return l;
}

}  // namespace

TEST(VplCounts, OneRangeFromOneToFourThousandNinetySix) {
    EXPECT_EQ(refusal([] { checkVplCounts(counts(RenderMode::Pooled, 1, 0, true)); }), "");
    EXPECT_EQ(refusal([] { checkVplCounts(counts(RenderMode::AllSm, 4096, 0, false)); }), "");
    EXPECT_EQ(refusal([] { checkVplCounts(counts(RenderMode::Rsm, 0, 0, false)); }),
              "a.yaml:3:9: render.vpls: must be in 1..4096, got 0");
    EXPECT_NE(refusal([] { checkVplCounts(counts(RenderMode::Rsm, 4097, 0, false)); }).find("must be in 1..4096"),
              std::string::npos);
    RenderSettings option = counts(RenderMode::Rsm, 0, 0, false);
    option.vplCountWhere = SourceLoc{"--vpls"};
    EXPECT_EQ(refusal([&] { checkVplCounts(option); }), "--vpls: must be in 1..4096, got 0");
}

// The default unpooled_vpls (32) leaves 16 VPLs no pool: refused at vpls's
// line, where `VplPool: capacity -16` used to be an internal error at run time.
TEST(VplCounts, PooledModeNeedsRoomForThePoolWhicheverWayUnpooledWasChosen) {
    EXPECT_EQ(refusal([] { checkVplCounts(counts(RenderMode::Pooled, 16, 32, false)); }),
              "a.yaml:3:9: render.vpls: 16 VPLs leave the pool no room in pooled mode: unpooled_vpls is 32 (the "
              "default); set render.unpooled_vpls below vpls, or vpls above 32");
    // Other modes draw no pool: the default does not matter there.
    EXPECT_EQ(refusal([] { checkVplCounts(counts(RenderMode::Rsm, 16, 32, false)); }), "");
    // A value that was given is checked against vpls in every mode, at its own line.
    EXPECT_EQ(refusal([] { checkVplCounts(counts(RenderMode::Rsm, 8, 8, true)); }),
              "a.yaml:4:18: render.unpooled_vpls: must be below vpls (8) so the pool holds at least one VPL");
}

TEST(RenderFits, ShadowMapLayersPerModeAgainstTheDeviceLimit) {
    Config cfg;
    cfg.width = cfg.height = 16;
    cfg.render = counts(RenderMode::AllSm, 2048, 32, false);
    EXPECT_EQ(vplShadowLayers(cfg.render), 2048);
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }), "");
    cfg.render.vplCount = 2049;
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }),
              "a.yaml:3:9: render.vpls: 2049 VPLs in allsm mode need a shadow-map layer each, and this GL device "
              "allows 2048 (GL_MAX_ARRAY_TEXTURE_LAYERS): at most 2048 VPLs in allsm mode");
    // Pooled: only the pool's VPLs have shadow maps.
    cfg.render = counts(RenderMode::Pooled, 2080, 32, true);
    EXPECT_EQ(vplShadowLayers(cfg.render), 2048);
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }), "");
    cfg.render.vplCount = 2081;
    cfg.render.vplCountWhere = SourceLoc{"--vpls"};
    const std::string pooled = refusal([&] { checkRenderFits(cfg, llvmpipe()); });
    EXPECT_EQ(pooled.rfind("--vpls: 2081 VPLs in pooled mode keep a pool of 2049", 0), 0u) << pooled;
    EXPECT_NE(pooled.find("GL_MAX_ARRAY_TEXTURE_LAYERS"), std::string::npos) << pooled;
    // Modes without VPL shadow maps have no layer limit.
    cfg.render.mode = RenderMode::Rsm;
    EXPECT_EQ(vplShadowLayers(cfg.render), 0);
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }), "");
}

TEST(RenderFits, ResolutionAgainstTheDeviceAndTheFrameBudget) {
    Config cfg;
    cfg.render.mode = RenderMode::Direct;
    cfg.resolutionWhere = SourceLoc{"--resolution"};
    DeviceLimits small = llvmpipe();
    small.maxTextureSize = 8192;
    cfg.width = 8192, cfg.height = 16;
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, small); }), "");
    cfg.width = 8193;
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, small); }),
              "--resolution: 8193x16 is larger than this GL device allows: GL_MAX_TEXTURE_SIZE is 8192 pixels per side");
    small = llvmpipe();
    small.maxRenderbufferSize = 4096;
    cfg.width = 16, cfg.height = 4097;
    EXPECT_NE(refusal([&] { checkRenderFits(cfg, small); }).find("GL_MAX_RENDERBUFFER_SIZE is 4096"), std::string::npos);
    small = llvmpipe();
    small.maxViewportHeight = 4096;
    EXPECT_NE(refusal([&] { checkRenderFits(cfg, small); }).find("GL_MAX_VIEWPORT_DIMS is 16384x4096"), std::string::npos);

    // The budget, at its edge: the most pixels it allows in one row, and one more.
    const int widest = int(std::min<std::uint64_t>(16384, kFrameBudgetBytes / kFrameBytesPerPixel / 16384));
    cfg.height = 16384;
    cfg.width = widest;
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }), "");
    cfg.width = widest + 1;
    const std::string over = refusal([&] { checkRenderFits(cfg, llvmpipe()); });
    EXPECT_EQ(over.rfind("--resolution: " + std::to_string(widest + 1) + "x16384 needs", 0), 0u) << over;
    EXPECT_NE(over.find("more than the budget of 4.0 GiB"), std::string::npos) << over;
    // A config's line and key.
    cfg.resolutionWhere = SourceLoc{"a.yaml", 7, 13, "resolution"};
    cfg.width = 16384;
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }).rfind("a.yaml:7:13: resolution: 16384x16384 needs", 0),
              0u);
}

// An environment's lights' shadow maps and kept RSMs within their budget,
// refused at the config's `environment:` with the most lights that fit.
TEST(RenderFits, AnEnvironmentsMapsWithinTheirBudget) {
    Config cfg;
    cfg.environment.present = true;
    cfg.environment.where = SourceLoc{"a.yaml", 5, 14, {}};
    EXPECT_EQ(environmentMapsBytes(cfg), 32ull * (1024 * 1024 * 4 + 128 * 128 * 44));  // the defaults: 0.15 GiB
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }), "");
    cfg.render.environmentLights = 256;
    cfg.render.shadowMapSize = 8192;
    const std::string over = refusal([&] { checkRenderFits(cfg, llvmpipe()); });
    EXPECT_EQ(over.rfind("a.yaml:5:14: 256 environment lights (render.environment_lights) with shadow_map_size 8192 "
                         "and rsm_size 128 need 64.2 GiB", 0),
              0u)
        << over;
    EXPECT_NE(over.find("at most 15 lights at these sizes"), std::string::npos) << over;
    cfg.environment.present = false;
    EXPECT_EQ(environmentMapsBytes(cfg), 0u);
    EXPECT_EQ(refusal([&] { checkRenderFits(cfg, llvmpipe()); }), "");
}
