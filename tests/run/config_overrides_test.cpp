// Command-line overrides on top of configs, every combination of a few configs
// with --mode and --vpls (and frame options): each ends in a config whose
// settings the renderer can build (the pool included), or in an InputError
// naming the option or the config's line; never in an internal error. Before
// the VPL-count rule ran over the overrides, `render: {vpls: 16}` and a
// `mode: rsm` config under --mode pooled reached VplPool with a negative
// capacity ("internal error: VplPool: capacity -16").
#include "io/formats/config_yaml.h"
#include "pipeline/error.h"
#include "pipeline/vpl.h"
#include "run/config_overrides.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace {

using vpl::Config;
using vpl::InputError;
using vpl::ConfigOverrides;

// The pool the renderer builds from these settings (gpu/vpl_lighting.cpp).
void buildPool(const vpl::RenderSettings& s) {
    vpl::PoolSettings pool;
    pool.capacity = s.poolCapacity();
    pool.minRemoved = s.poolMinRemoved;
    pool.maxAdded = s.poolMaxAdded;
    vpl::VplPool check(pool);
}

// "" when the overrides apply and the pool builds; the InputError's text otherwise.
std::string outcome(const std::string& configText, const ConfigOverrides& o) {
    Config cfg = vpl::parseConfigText(configText, "c.yaml", "/tmp");
    try {
        vpl::applyOverrides(cfg, o, "c.yaml");
    } catch (const InputError& e) {
        return e.what();
    }
    if (cfg.render.mode == vpl::RenderMode::Pooled) buildPool(cfg.render);
    return "";
}

const std::vector<std::string> kConfigs = {
    "scene: generated:relic_room\n",
    "scene: generated:relic_room\nrender:\n  vpls: 16\n  mode: rsm\n",
    "scene: generated:relic_room\nrender:\n  vpls: 64\n  unpooled_vpls: 63\n",
    "scene: generated:relic_room\nrender:\n  mode: allsm\n  vpls: 1\n",
    "scene: generated:relic_room\nrender:\n  mode: direct\n  vpls: 2\n  unpooled_vpls: 0\n",
    "scene: generated:relic_room\nframes: {start: 0, end: 9}\nturntable: {period_s: 1}\n",
};

TEST(ConfigOverrides, EveryCombinationEndsInABuildableConfigOrAPlacedError) {
    int accepted = 0, refused = 0;
    for (const std::string& text : kConfigs)
        for (const char* mode : {"", "direct", "rsm", "pooled", "allsm"})
            for (std::optional<int> vpls : {std::optional<int>{}, std::optional<int>{0}, std::optional<int>{1},
                                            std::optional<int>{2}, std::optional<int>{16}, std::optional<int>{33},
                                            std::optional<int>{4096}, std::optional<int>{4097}})
                for (const char* frames : {"", "0", "2-3", "50-60"}) {
                    ConfigOverrides o;
                    o.mode = mode;
                    o.vpls = vpls;
                    o.frames = frames;
                    const std::string what = text + " --mode '" + mode + "' --vpls " +
                                             (vpls ? std::to_string(*vpls) : "(none)") + " --frames '" + frames + "'";
                    std::string error;
                    // Anything but an InputError (a failed check, VplPool's capacity check) escapes to gtest.
                    ASSERT_NO_THROW(error = outcome(text, o)) << what;
                    if (error.empty()) {
                        ++accepted;
                        continue;
                    }
                    ++refused;
                    const bool placed = error.rfind("c.yaml:", 0) == 0 || error.rfind("--", 0) == 0;
                    EXPECT_TRUE(placed) << what << "\n" << error;
                }
    // The grid holds both outcomes in number: it tests the rule, not one side of it.
    EXPECT_GT(accepted, 100);
    EXPECT_GT(refused, 100);
}

TEST(ConfigOverrides, ThePoolRuleRunsOverTheOverrides) {
    ConfigOverrides pooled;
    pooled.mode = "pooled";
    // The config's 16 VPLs, all but the default 32 unpooled: no room, named at the config's vpls line.
    EXPECT_EQ(outcome(kConfigs[1], pooled).rfind("c.yaml:3:9: render.vpls: 16 VPLs leave the pool no room", 0), 0u)
        << outcome(kConfigs[1], pooled);
    // --vpls carries the config's share of unpooled VPLs over, leaving the pool room.
    ConfigOverrides more = pooled;
    more.vpls = 256;
    EXPECT_EQ(outcome(kConfigs[1], more), "");
    ConfigOverrides one = pooled;
    one.vpls = 1;
    EXPECT_EQ(outcome(kConfigs[0], one), "");
    ConfigOverrides none;
    none.vpls = 0;
    EXPECT_EQ(outcome(kConfigs[0], none), "--vpls: must be in 1..4096, got 0");
}

TEST(ConfigOverrides, InterleaveReplacesTheConfigsAndIsRangeChecked) {
    const std::string text = "scene: generated:relic_room\nrender: {interleave: 2}\n";
    Config cfg = vpl::parseConfigText(text, "c.yaml", "/tmp");
    EXPECT_EQ(cfg.render.interleave, 2);
    ConfigOverrides o;
    o.interleave = 4;
    vpl::applyOverrides(cfg, o, "c.yaml");
    EXPECT_EQ(cfg.render.interleave, 4);
    for (int bad : {0, 9}) {
        o.interleave = bad;
        EXPECT_EQ(outcome(text, o), "--interleave: must be in 1..8, got " + std::to_string(bad));
    }
}

// 0 turns a config's near-field rays off again; -1 and 65 sit just outside 0..64.
TEST(ConfigOverrides, NearFieldRaysReplacesTheConfigsAndIsRangeChecked) {
    const std::string text = "scene: generated:relic_room\nrender: {near_field_rays: 8}\n";
    Config cfg = vpl::parseConfigText(text, "c.yaml", "/tmp");
    EXPECT_EQ(cfg.render.nearFieldRays, 8);
    ConfigOverrides o;
    o.nearFieldRays = 0;
    vpl::applyOverrides(cfg, o, "c.yaml");
    EXPECT_EQ(cfg.render.nearFieldRays, 0);
    o.nearFieldRays = 64;
    vpl::applyOverrides(cfg, o, "c.yaml");
    EXPECT_EQ(cfg.render.nearFieldRays, 64);
    for (int bad : {-1, 65}) {
        o.nearFieldRays = bad;
        EXPECT_EQ(outcome(text, o), "--near-field-rays: must be in 0..64, got " + std::to_string(bad));
    }
}

// --background replaces the config's: transparent, or R,G,B; anything else names the option.
TEST(ConfigOverrides, BackgroundIsTransparentOrAColour) {
    const std::string text = "scene: generated:relic_room\nrender: {background: [0.1, 0.2, 0.3]}\n";
    Config cfg = vpl::parseConfigText(text, "c.yaml", "/tmp");
    EXPECT_FALSE(cfg.render.transparentBackground);
    ConfigOverrides o;
    o.background = "transparent";
    vpl::applyOverrides(cfg, o, "c.yaml");
    EXPECT_TRUE(cfg.render.transparentBackground);
    EXPECT_EQ(cfg.render.background, glm::vec3(0.f));
    o.background = "0.5,0,2";
    vpl::applyOverrides(cfg, o, "c.yaml");
    EXPECT_FALSE(cfg.render.transparentBackground);
    EXPECT_EQ(cfg.render.background, glm::vec3(0.5f, 0.f, 2.f));
    for (const char* bad : {"clear", "1,2", "1,2,3,4", "1,-2,3", "1,,3", "nan,0,0", ""}) {
        o.background = bad;
        EXPECT_EQ(outcome(text, o), std::string("--background: expected transparent, environment or R,G,B (three "
                                                "numbers >= 0, linear radiance), got '") + bad + "'");
    }
}

// --environment replaces the config's environment: a file (made absolute),
// generated:sky or R,G,B; it is seen behind the scene unless a background was
// chosen; --background environment without one names the option.
TEST(ConfigOverrides, EnvironmentIsAFileTheSkyOrAColour) {
    const std::string text = "scene: generated:relic_room\n";
    const auto with = [&](const std::string& env, std::optional<std::string> background = {}) {
        Config cfg = vpl::parseConfigText(text, "c.yaml", "/tmp");
        ConfigOverrides o;
        o.environment = env;
        o.background = background;
        vpl::applyOverrides(cfg, o, "c.yaml");
        return cfg;
    };
    const Config sky = with("generated:sky");
    EXPECT_TRUE(sky.environment.present);
    EXPECT_EQ(sky.environment.file, "generated:sky");
    EXPECT_TRUE(sky.render.environmentBackground);
    const Config grey = with("0.2,0.2,0.2", "0,0,0");
    EXPECT_TRUE(grey.environment.file.empty());
    EXPECT_EQ(grey.environment.color, glm::vec3(0.2f));
    EXPECT_FALSE(grey.render.environmentBackground) << "--background wins";
    EXPECT_TRUE(std::filesystem::path(with("studio.hdr").environment.file).is_absolute());
    ConfigOverrides o;
    o.environment = "generated:sea";
    EXPECT_EQ(outcome(text, o), "--environment: unknown generated environment 'generated:sea'; known: generated:sky");
    o.environment = "1,-1,1";
    EXPECT_EQ(outcome(text, o), "--environment: expected a file, generated:sky or R,G,B (three numbers >= 0), got '1,-1,1'");
    ConfigOverrides b;
    b.background = "environment";
    EXPECT_EQ(outcome(text, b), "--background: background environment needs an environment (the config's "
                                "`environment:` or --environment)");
}

// --effects replaces the config's effects: (every form), keeps effects_probe's
// thresholds, and names itself when it is wrong.
TEST(ConfigOverrides, EffectsReplacesTheConfigsChoiceAndKeepsItsThresholds) {
    const std::string text = "scene: generated:relic_room\neffects: [indirect]\neffects_probe: {max_mean_de00: 0.25}\n";
    const auto with = [&](const std::string& spec) {
        Config cfg = vpl::parseConfigText(text, "c.yaml", "/tmp");
        ConfigOverrides o;
        o.effects = spec;
        vpl::applyOverrides(cfg, o, "c.yaml");
        return cfg.effects;
    };
    EXPECT_EQ(vpl::parseConfigText(text, "c.yaml", "/tmp").effects.choice, vpl::EffectsSettings::Choice::List);
    const vpl::EffectsSettings a = with("auto");
    EXPECT_EQ(a.choice, vpl::EffectsSettings::Choice::Auto);
    EXPECT_DOUBLE_EQ(a.maxMeanDe00, 0.25);
    EXPECT_EQ(a.where.file, "--effects");
    EXPECT_EQ(with("all").choice, vpl::EffectsSettings::Choice::All);
    const vpl::EffectsSettings v = with("volumes");
    EXPECT_EQ(v.choice, vpl::EffectsSettings::Choice::List);
    EXPECT_FALSE(v.listIndirect);
    EXPECT_TRUE(v.listVolumes);
    const vpl::EffectsSettings both = with("indirect,volumes");
    EXPECT_TRUE(both.listIndirect && both.listVolumes);
    const vpl::EffectsSettings none = with("none");
    EXPECT_EQ(none.choice, vpl::EffectsSettings::Choice::List);
    EXPECT_FALSE(none.listIndirect || none.listVolumes);
    for (const char* bad : {"sometimes", "indirect,", "indirect,fog", ""}) {
        ConfigOverrides o;
        o.effects = bad;
        EXPECT_EQ(outcome(text, o).rfind("--effects: ", 0), 0u) << bad << ": " << outcome(text, o);
    }
}

}  // namespace
