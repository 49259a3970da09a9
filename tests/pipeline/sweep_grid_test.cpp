// The sweep's grid and its Pareto front, without rendering.
#include "pipeline/sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace vpl;

namespace {

TEST(Sweep, EachModeGetsOnlyTheSettingsThatApplyToIt) {
    RenderSettings base;
    SweepSpec spec;
    spec.vpls = {64, 256};
    spec.poolMaxAdded = {4, 8, 16};
    spec.vplShadowMapSize = {32, 64};
    const auto runs = expandSweep(base, spec);
    int rsm = 0, pooled = 0, allsm = 0;
    for (const auto& r : runs) {
        (r.settings.mode == RenderMode::Rsm ? rsm : r.settings.mode == RenderMode::Pooled ? pooled : allsm)++;
        if (r.settings.mode != RenderMode::Pooled) {
            EXPECT_EQ(r.settings.poolMaxAdded, base.poolMaxAdded) << r.label;
        }
        if (r.settings.mode == RenderMode::Rsm) {
            EXPECT_EQ(r.settings.vplShadowMapSize, base.vplShadowMapSize) << r.label;
        }
    }
    EXPECT_EQ(rsm, 2);         // vpls only
    EXPECT_EQ(allsm, 2 * 2);   // vpls x shadow-map size
    EXPECT_EQ(pooled, 2 * 3 * 2);
    // Modes in the default order, labels unique.
    EXPECT_EQ(runs.front().settings.mode, RenderMode::Rsm);
    EXPECT_EQ(runs.back().settings.mode, RenderMode::AllSm);
    for (std::size_t i = 0; i < runs.size(); ++i)
        for (std::size_t j = i + 1; j < runs.size(); ++j) EXPECT_NE(runs[i].label, runs[j].label);
}

TEST(Sweep, EmptyListsKeepTheBaseAndInvalidPoolSplitsAreSkipped) {
    RenderSettings base;
    base.vplCount = 64;
    SweepSpec spec;
    spec.modes = {RenderMode::Pooled, RenderMode::Direct};
    spec.unpooledVpls = {16, 64, 100};
    const auto runs = expandSweep(base, spec);
    ASSERT_EQ(runs.size(), 2u);  // pooled with 16 unpooled; direct once
    EXPECT_EQ(runs[0].settings.unpooledVpls, 16);
    EXPECT_EQ(runs[0].settings.vplCount, 64);
    EXPECT_EQ(runs[0].label, "pooled vpls=64 unpooled=16 L=2 U=8 sm=64 rsm=128 clamp=0.02 per-pixel k=2");
    EXPECT_EQ(runs[1].label, "direct");
}

TEST(Sweep, InterleaveIsAnAxisOfEveryIndirectMode) {
    RenderSettings base;
    SweepSpec spec;
    spec.modes = {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled};
    spec.interleave = {1, 2, 4};
    const auto runs = expandSweep(base, spec);
    ASSERT_EQ(runs.size(), 1u + 3u + 3u);  // direct gathers nothing: one run
    EXPECT_EQ(runs[0].label, "direct");
    EXPECT_EQ(runs[1].settings.interleave, 1);
    EXPECT_EQ(runs[1].label, "rsm vpls=256 rsm=128 clamp=0.02 per-pixel");  // k = 1 names no k
    EXPECT_EQ(runs[3].settings.interleave, 4);
    EXPECT_EQ(runs[3].label, "rsm vpls=256 rsm=128 clamp=0.02 per-pixel k=4");
    EXPECT_EQ(runs[5].label, "pooled vpls=256 unpooled=32 L=2 U=8 sm=64 rsm=128 clamp=0.02 per-pixel k=2");
}

TEST(Sweep, NearFieldRaysIsAnAxisOfEveryIndirectModeAndNamedWhenOn) {
    RenderSettings base;
    SweepSpec spec;
    spec.modes = {RenderMode::Direct, RenderMode::Rsm, RenderMode::AllSm};
    spec.nearFieldRays = {0, 8};
    const auto runs = expandSweep(base, spec);
    ASSERT_EQ(runs.size(), 1u + 2u + 2u);  // direct gathers no indirect light: one run
    EXPECT_EQ(runs[0].label, "direct");
    EXPECT_EQ(runs[0].settings.nearFieldRays, 0);
    EXPECT_EQ(runs[1].settings.nearFieldRays, 0);
    EXPECT_EQ(runs[1].label, "rsm vpls=256 rsm=128 clamp=0.02 per-pixel k=2");  // 0 = off names nothing
    EXPECT_EQ(runs[2].settings.nearFieldRays, 8);
    EXPECT_EQ(runs[2].label, "rsm vpls=256 rsm=128 clamp=0.02 per-pixel k=2 nf=8");
    EXPECT_EQ(runs[4].label, "allsm vpls=256 sm=64 rsm=128 clamp=0.02 per-pixel k=2 nf=8");
}

TEST(Sweep, ParetoFrontKeepsTheUndominated) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // (time, error): 0 and 2 and 4 are on the front; 1 is dominated by 0, 3 by 2,
    // 5 equals 4 in both (neither dominates), 6 is not finite.
    const std::vector<SweepPoint> pts = {{1, 10}, {2, 10}, {3, 5}, {3, 6}, {8, 1}, {8, 1}, {nan, 0}};
    const std::vector<bool> expected = {true, false, true, false, true, true, false};
    EXPECT_EQ(paretoFront(pts), expected);
    EXPECT_TRUE(paretoFront({}).empty());
}

}  // namespace
