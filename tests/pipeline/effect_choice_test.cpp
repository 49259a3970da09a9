// The choice of the optional effects (pipeline/effect_choice.h): numbers in,
// on/off and a reason out. The numbers are the probe's measurements from
// docs/effects.md (a lone scan, the relic room, the fog box's bounce), so the
// tests say what the defaults do to the scenes they were chosen from.
#include "pipeline/effect_choice.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace vpl {
namespace {

EffectsSettings autoSettings() {
    EffectsSettings s;
    s.choice = EffectsSettings::Choice::Auto;
    return s;
}

ProbeMeasure measured(double mean, double p95, double max) { return {mean, p95, max, 25.0, 8.0}; }

TEST(EffectChoice, AllRunsWhatTheRulesTurnOnAndNothingElse) {
    const EffectsSettings all;
    EXPECT_TRUE(chooseEffect(all, SwitchableEffect::Indirect, true, std::nullopt).on);
    EXPECT_FALSE(chooseEffect(all, SwitchableEffect::Indirect, false, std::nullopt).on);
    EXPECT_FALSE(needsProbe(all));
}

// The bunny (mean 0.10, 95th percentile 0.32) and the statue (0.27, 0.45) are
// below both defaults; their maxima (28, 62) do not enter.
TEST(EffectChoice, AutoSkipsWhatIsBelowBothThresholdsWhateverTheMaximum) {
    const EffectsSettings s = autoSettings();
    EXPECT_TRUE(needsProbe(s));
    for (const ProbeMeasure& m : {measured(0.10, 0.32, 27.7), measured(0.27, 0.45, 61.6)}) {
        const EffectChoice c = chooseEffect(s, SwitchableEffect::Indirect, true, m);
        EXPECT_FALSE(c.on) << c.reason;
        EXPECT_TRUE(c.calledFor);
        ASSERT_TRUE(c.probe.has_value());
        EXPECT_DOUBLE_EQ(c.probe->mean, m.mean);
        EXPECT_NE(c.reason.find("the probe measured mean ΔE00"), std::string::npos) << c.reason;
        EXPECT_NE(c.reason.find("< threshold 0.5"), std::string::npos) << c.reason;
    }
}

// Either number at or above its threshold keeps the effect: the relic room
// (mean 6.93), and the fog box's bounce whose mean 0.32 is below 0.5 but whose
// 95th percentile 1.43 is not below 1.0.
TEST(EffectChoice, AutoKeepsAnEffectWhenEitherNumberReachesItsThreshold) {
    const EffectsSettings s = autoSettings();
    const EffectChoice room = chooseEffect(s, SwitchableEffect::Indirect, true, measured(6.93, 17.1, 54.2));
    EXPECT_TRUE(room.on);
    EXPECT_NE(room.reason.find("mean ΔE00 6.930 >= threshold 0.5"), std::string::npos) << room.reason;
    const EffectChoice fog = chooseEffect(s, SwitchableEffect::Indirect, true, measured(0.32, 1.43, 11.8));
    EXPECT_TRUE(fog.on);
    EXPECT_NE(fog.reason.find("95th percentile ΔE00 1.430 >= threshold 1"), std::string::npos) << fog.reason;
    // The thresholds are strict: equal is not below.
    EXPECT_TRUE(chooseEffect(s, SwitchableEffect::Volumes, true, measured(0.5, 0.1, 1)).on);
    EXPECT_TRUE(chooseEffect(s, SwitchableEffect::Volumes, true, measured(0.1, 1.0, 1)).on);
    EXPECT_FALSE(chooseEffect(s, SwitchableEffect::Volumes, true, measured(0.49, 0.99, 1)).on);
}

TEST(EffectChoice, TheThresholdsAreTheSettings) {
    EffectsSettings s = autoSettings();
    s.maxMeanDe00 = 0.05;
    EXPECT_TRUE(chooseEffect(s, SwitchableEffect::Indirect, true, measured(0.10, 0.32, 27.7)).on);
    s.maxMeanDe00 = 10;
    s.maxP95De00 = 20;
    EXPECT_FALSE(chooseEffect(s, SwitchableEffect::Indirect, true, measured(6.93, 17.1, 54.2)).on);
}

TEST(EffectChoice, AnEffectOffByRuleStaysOffAndIsNotProbed) {
    const EffectChoice c = chooseEffect(autoSettings(), SwitchableEffect::Volumes, false, std::nullopt);
    EXPECT_FALSE(c.on);
    EXPECT_FALSE(c.calledFor);
    EXPECT_FALSE(c.probe.has_value());
    // Under auto an effect the rules turn on must have been probed: deciding without is a bug.
    EXPECT_THROW(chooseEffect(autoSettings(), SwitchableEffect::Indirect, true, std::nullopt), std::logic_error);
}

TEST(EffectChoice, AListRunsTheNamedEffectsTheSceneCallsFor) {
    EffectsSettings s;
    std::string error;
    ASSERT_TRUE(parseEffectsSpec("volumes", s, error)) << error;
    const EffectChoice indirect = chooseEffect(s, SwitchableEffect::Indirect, true, std::nullopt);
    EXPECT_FALSE(indirect.on);
    EXPECT_EQ(indirect.reason, "not named in effects: [volumes]");
    EXPECT_TRUE(chooseEffect(s, SwitchableEffect::Volumes, true, std::nullopt).on);
    EXPECT_FALSE(chooseEffect(s, SwitchableEffect::Volumes, false, std::nullopt).on) << "named but not called for";
    EXPECT_FALSE(needsProbe(s));
}

TEST(EffectChoice, SpecsParseAndBadOnesSayWhy) {
    EffectsSettings s;
    std::string error;
    ASSERT_TRUE(parseEffectsSpec("indirect,volumes", s, error));
    EXPECT_EQ(describeEffects(s), "[indirect, volumes]");
    ASSERT_TRUE(parseEffectsSpec("none", s, error));
    EXPECT_EQ(describeEffects(s), "[]");
    ASSERT_TRUE(parseEffectsSpec("auto", s, error));
    EXPECT_EQ(describeEffects(s), "auto");
    EXPECT_FALSE(parseEffectsSpec("indirect,,volumes", s, error));
    EXPECT_NE(error.find("an empty name"), std::string::npos) << error;
    EXPECT_FALSE(parseEffectsSpec("shadows", s, error));
    EXPECT_NE(error.find("unknown effect 'shadows'"), std::string::npos) << error;
    EXPECT_EQ(describeEffects(s), "auto") << "a failed parse leaves the settings as they were";
}

TEST(EffectChoice, SkippingTheBounceIsModeDirectAndSkippingVolumesIsNone) {
    Config cfg;
    cfg.render.mode = RenderMode::Pooled;
    cfg.volumes.resize(1);
    const EffectsSettings s = autoSettings();
    const std::vector<EffectChoice> both = {
        chooseEffect(s, SwitchableEffect::Indirect, true, measured(0.1, 0.3, 20)),
        chooseEffect(s, SwitchableEffect::Volumes, true, measured(0.1, 0.3, 20))};
    const Config skipped = applyEffectChoices(cfg, both);
    EXPECT_EQ(skipped.render.mode, RenderMode::Direct);
    EXPECT_TRUE(skipped.volumes.empty());
    EXPECT_EQ(skipped.render.vplCount, cfg.render.vplCount) << "everything else as given";
    const std::vector<EffectChoice> kept = {
        chooseEffect(s, SwitchableEffect::Indirect, true, measured(7, 17, 54)),
        chooseEffect(s, SwitchableEffect::Volumes, true, measured(18, 59, 66))};
    const Config same = applyEffectChoices(cfg, kept);
    EXPECT_EQ(same.render.mode, RenderMode::Pooled);
    EXPECT_EQ(same.volumes.size(), 1u);
}

}  // namespace
}  // namespace vpl
