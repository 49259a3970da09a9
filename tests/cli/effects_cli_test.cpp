// `effects: all | auto | [list]` and --effects (docs/effects.md#skipping-on-the-probe):
// under auto the probe decides before any output, and a skipped bounce renders
// exactly what --mode direct renders; the relic room keeps its bounce; a list
// runs what it names; --effects replaces the config's; run.json records the
// probe's numbers and the decision, and --resume decides alike.
#include "process_util.h"
#include "shared_scenes.h"

#include <nlohmann/json.hpp>

using namespace vpltest;

namespace {

nlohmann::json runJson(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "run.json")); }

// The plan's entry for `effect` ("indirect", "volume") in run.json.
nlohmann::json planned(const nlohmann::json& run, const std::string& effect) {
    for (const auto& e : run["effect_plan"]["effects"])
        if (e["effect"] == effect) return e;
    return nullptr;
}

nlohmann::json decision(const nlohmann::json& run, const std::string& effect) {
    for (const auto& e : run["effects_decision"]["decisions"])
        if (e["effect"] == effect) return e;
    return nullptr;
}

void expectSameFrames(const fs::path& a, const fs::path& b, int frames) {
    ASSERT_EQ(int(framePngs(a).size()), frames) << a;
    for (const auto& name : framePngs(a)) EXPECT_EQ(slurp(a / name), slurp(b / name)) << name << " differs";
}

// The Cesium milk truck under the automatic studio rig, on no ground: the bounce
// adds a mean ΔE00 of 0.05 and a 95th percentile of 0 at the probe (measured
// 2026-12-25), under both default thresholds, so auto skips it; the frames are
// then those of --mode direct, byte for byte (exposure metered alike). (The
// bunny, which this test used, keeps its bounce under the rig: its fill and rim
// light the folds the bounce fills, 95th percentile 1.06.)
TEST(Effects, AutoSkipsTheBounceOfALoneScanAndRendersWhatModeDirectRenders) {
    VPL_REQUIRE_SCENES(scenes);
    const fs::path dir = freshTempDir("effects_auto_scan");
    const std::string scene = scenes + "/cesium_milk_truck/CesiumMilkTruck.gltf";
    const std::string common = "render --scene " + scene + " --resolution 64x64 --frames 0-1 --exr --out ";
    const Result a = run(common + (dir / "auto").string() + " --effects auto");
    ASSERT_EQ(a.code, 0) << a.output;
    EXPECT_NE(a.output.find("indirect bounce: off: the probe measured mean ΔE00 "), std::string::npos) << a.output;
    const Result d = run(common + (dir / "direct").string() + " --mode direct");
    ASSERT_EQ(d.code, 0) << d.output;
    expectSameFrames(dir / "auto", dir / "direct", 2);
    for (const char* exr : {"frame_0000.exr", "frame_0001.exr"})
        EXPECT_EQ(slurp(dir / "auto" / exr), slurp(dir / "direct" / exr)) << exr;

    const nlohmann::json r = runJson(dir / "auto");
    EXPECT_EQ(r["effects"]["indirect"], false) << r["effects"];
    EXPECT_EQ(r["resolved_config"]["effects"]["choice"], "auto");
    EXPECT_EQ(r["resolved_config"]["render"]["mode"], "pooled") << "the config as asked";
    const nlohmann::json dec = decision(r, "indirect");
    ASSERT_TRUE(dec.is_object()) << r["effects_decision"];
    EXPECT_EQ(dec["on"], false);
    EXPECT_LT(dec["probe"]["mean_de00"].get<double>(), 0.5);
    EXPECT_GT(dec["probe"]["max_de00"].get<double>(), 0.0) << "the bounce adds something: its cost is on record";
    EXPECT_EQ(r["effects_decision"]["max_mean_de00"], 0.5);
    EXPECT_EQ(r["effects_decision"]["probe"]["frame"], 0);
    const nlohmann::json p = planned(r, "indirect");
    EXPECT_EQ(p["on"], false);
    EXPECT_EQ(p["skipped"], true);
    EXPECT_DOUBLE_EQ(p["probe"]["mean_de00"].get<double>(), dec["probe"]["mean_de00"].get<double>());
    EXPECT_NE(p["reason"].get<std::string>().find("the probe measured"), std::string::npos) << p;

    // A resumed run probes the same frame and decides the same: it resumes, and frame 2 is direct's.
    const Result resumed = run("render --scene " + scene + " --resolution 64x64 --frames 0-2 --exr --out " +
                               (dir / "auto").string() + " --effects auto --resume");
    ASSERT_EQ(resumed.code, 0) << resumed.output;
    EXPECT_NE(resumed.output.find("resuming at frame 2"), std::string::npos) << resumed.output;
    ASSERT_EQ(run("render --scene " + scene + " --resolution 64x64 --frames 0-2 --exr --out " + (dir / "direct").string() +
                  " --mode direct --resume").code, 0);
    expectSameFrames(dir / "auto", dir / "direct", 3);
    // Another choice is another render.
    const Result other = run(common + (dir / "auto").string() + " --effects all --resume");
    EXPECT_EQ(other.code, 2) << other.output;
    EXPECT_NE(other.output.find("effects"), std::string::npos) << other.output;
}

// The relic room's white walls: the bounce adds a mean ΔE00 of about 7, so auto keeps it.
TEST(Effects, AutoKeepsTheBounceOfTheRelicRoom) {
    const fs::path dir = freshTempDir("effects_auto_room");
    const std::string src = VPLPOOL_TEST_SOURCE;
    const Result a = run("render " + src + "/configs/default.yaml --resolution 64x64 --frames 1 --effects auto --out " +
                         (dir / "out").string());
    ASSERT_EQ(a.code, 0) << a.output;
    EXPECT_NE(a.output.find("indirect bounce: on: the probe measured mean ΔE00 "), std::string::npos) << a.output;
    const nlohmann::json r = runJson(dir / "out");
    EXPECT_EQ(r["effects"]["indirect"], true);
    EXPECT_GT(decision(r, "indirect")["probe"]["mean_de00"].get<double>(), 2.0);
    EXPECT_EQ(planned(r, "indirect")["on"], true);
    EXPECT_EQ(planned(r, "indirect")["skipped"], false);
    EXPECT_NE(slurp(dir / "out" / "stats.csv").find("indirect"), std::string::npos) << "the gather ran";

    const Result plan = run("plan " + src + "/configs/default.yaml --effects auto");
    ASSERT_EQ(plan.code, 0) << plan.output;
    EXPECT_NE(plan.output.find("on   indirect bounce"), std::string::npos) << plan.output;
    EXPECT_NE(plan.output.find("kept: the probe measured mean ΔE00"), std::string::npos) << plan.output;
}

// A list runs what it names; a config's `effects: []` renders the room as
// --mode direct does; --effects indirect on the command line brings the bounce back.
TEST(Effects, AListRunsWhatItNamesAndTheOptionReplacesTheConfigs) {
    const fs::path dir = freshTempDir("effects_list");
    const std::string src = VPLPOOL_TEST_SOURCE;
    writeText(dir / "none.yaml", "scene: generated:relic_room\neffects: []\nresolution: 48\nframes: {start: 0, end: 1}\n");
    const Result none = run("render " + (dir / "none.yaml").string() + " --out " + (dir / "none").string());
    ASSERT_EQ(none.code, 0) << none.output;
    EXPECT_NE(none.output.find("indirect bounce: off: not named in effects: []"), std::string::npos) << none.output;
    ASSERT_EQ(run("render " + (dir / "none.yaml").string() + " --effects all --mode direct --out " +
                  (dir / "direct").string()).code, 0);
    expectSameFrames(dir / "none", dir / "direct", 2);

    const Result named = run("render " + (dir / "none.yaml").string() + " --effects indirect --out " +
                             (dir / "named").string());
    ASSERT_EQ(named.code, 0) << named.output;
    EXPECT_EQ(runJson(dir / "named")["effects"]["indirect"], true);
    ASSERT_EQ(run("render " + (dir / "none.yaml").string() + " --effects all --out " + (dir / "all").string()).code, 0);
    expectSameFrames(dir / "named", dir / "all", 2);
    EXPECT_NE(slurp(dir / "named" / "frame_0000.png"), slurp(dir / "none" / "frame_0000.png"))
        << "the bounce changes the room";

    // The plan says it without GL: off, and why.
    const Result plan = run("plan " + (dir / "none.yaml").string());
    ASSERT_EQ(plan.code, 0) << plan.output;
    EXPECT_NE(plan.output.find("off  indirect bounce              skipped: not named in effects: []"),
              std::string::npos)
        << plan.output;
    // Volumes named but the scene has none: simply off.
    const Result vol = run("plan " + (dir / "none.yaml").string() + " --effects volumes");
    ASSERT_EQ(vol.code, 0) << vol.output;
    EXPECT_NE(vol.output.find("off  volume                       no volumes"), std::string::npos) << vol.output;
}

// Skipped volumes render the scene without them: `effects: [indirect]` on a fog
// box gives the bytes of the same config with no `volumes:` (the fog changes the
// frame a lot, so a skip that did nothing would show).
TEST(Effects, SkippedVolumesRenderTheSceneWithoutThem) {
    const fs::path dir = freshTempDir("effects_volumes");
    const std::string common = "scene: generated:relic_room\ncamera: {position: [0, 1.4, 1.8], target: [0, 0.85, 0]}\n"
                               "gltf_lights: false\nlights:\n  - {name: spot, type: spot, position: [-1.0, 2.4, 0.8], "
                               "target: [0, 0.5, 0], intensity: 30, outer_cone_deg: 25}\nresolution: 48\n";
    writeText(dir / "fog.yaml", common + "volumes:\n  - box: {min: [-1.5, 0, -1.5], max: [1.5, 2.5, 1.5], density: 1}\n"
                                         "    albedo: 0.9\n    density_scale: 0.6\neffects: [indirect]\n");
    writeText(dir / "clear.yaml", common);
    const Result fog = run("render " + (dir / "fog.yaml").string() + " --out " + (dir / "fog").string());
    ASSERT_EQ(fog.code, 0) << fog.output;
    EXPECT_NE(fog.output.find("volumes: off: not named in effects: [indirect]"), std::string::npos) << fog.output;
    EXPECT_EQ(runJson(dir / "fog")["effects"]["volumes"], false);
    EXPECT_EQ(planned(runJson(dir / "fog"), "volume")["skipped"], true);
    ASSERT_EQ(run("render " + (dir / "clear.yaml").string() + " --out " + (dir / "clear").string()).code, 0);
    expectSameFrames(dir / "fog", dir / "clear", 1);
    ASSERT_EQ(run("render " + (dir / "fog.yaml").string() + " --effects all --out " + (dir / "all").string()).code, 0);
    EXPECT_NE(slurp(dir / "all" / "frame_0000.png"), slurp(dir / "fog" / "frame_0000.png")) << "the fog shows";
}

// Bad input names its place: the option, or the config's line and column.
TEST(Effects, BadSettingsAreRefusedAtTheirPlace) {
    const fs::path dir = freshTempDir("effects_bad");
    const Result opt = run("plan --effects indirect,fog");
    EXPECT_EQ(opt.code, 2) << opt.output;
    EXPECT_NE(opt.output.find("--effects: unknown effect 'fog'"), std::string::npos) << opt.output;
    writeText(dir / "bad.yaml", "scene: generated:relic_room\neffects:\n  - indirect\n  - shadows\n");
    const Result cfg = run("render " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string());
    EXPECT_EQ(cfg.code, 2) << cfg.output;
    EXPECT_NE(cfg.output.find("bad.yaml:4:5"), std::string::npos) << cfg.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << "nothing written";
}

}  // namespace
