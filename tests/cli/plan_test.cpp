// `vplpool plan` (docs/effects.md): it works on every shared scene, the
// generated ones and the shipped configs, says each effect's rule, and fails
// on bad input as render does; a render records the plan in run.json and
// what each frame ran or kept in the statistics; --no-reuse writes the same bytes.
#include "process_util.h"
#include "shared_scenes.h"

using namespace vpltest;

namespace {

// Every effect the plan lists, once per scene (the per-light ones once per light).
const char* const kSceneEffects[] = {"indirect bounce", "alpha test", "normal mapping", "emission", "volume"};

void expectWholePlan(const Result& r, const std::string& what) {
    ASSERT_EQ(r.code, 0) << what << "\n" << r.output;
    EXPECT_NE(r.output.find("plan for "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("direct light '"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("shadow map '"), std::string::npos) << r.output;
    for (const char* e : kSceneEffects) EXPECT_NE(r.output.find(e), std::string::npos) << what << ": no " << e;
    EXPECT_NE(r.output.find("G-buffer: rendered on"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("expected work:"), std::string::npos) << r.output;
}

class PlanSharedScene : public ::testing::TestWithParam<SharedScene> {};

// No shared scene has volumes; each gets a whole plan.
TEST_P(PlanSharedScene, PrintsEveryEffectWithItsRule) {
    VPL_REQUIRE_SCENES(scenes);
    const Result r = run("plan --scene " + scenes + "/" + GetParam().path + " --frames 3");
    expectWholePlan(r, std::string(GetParam().path) + " (" + GetParam().what + ")");
    EXPECT_NE(r.output.find("off  volume                       no volumes: no volume code runs"), std::string::npos)
        << r.output;
}

VPL_ON_EVERY_SHARED_SCENE(PlanSharedScene);

TEST(Plan, WorksOnTheGeneratedScenesAndTheShippedConfigs) {
    for (const char* scene : {"generated:relic_room", "generated:two_rooms"})
        expectWholePlan(run(std::string("plan --scene ") + scene), scene);
    const std::string src = VPLPOOL_TEST_SOURCE;
    for (const char* cfg : {"configs/default.yaml", "configs/ci-smoke.yaml", "configs/volume_box.yaml",
                            "configs/reuse/camera_moves.yaml", "configs/reuse/still.yaml"})
        expectWholePlan(run("plan " + src + "/" + cfg), cfg);
    const Result vol = run("plan " + src + "/configs/volume_box.yaml");
    EXPECT_NE(vol.output.find("on   volume                       1 volume in the config"), std::string::npos) << vol.output;
    // The default config: a sweeping spot before a still camera.
    const Result def = run("plan");
    EXPECT_NE(def.output.find("G-buffer: rendered on 1 frame (0), kept on 35"), std::string::npos) << def.output;
    EXPECT_NE(def.output.find("pool changes on a still frame"), std::string::npos) << def.output;
}

TEST(Plan, TheModeAndReuseOptionsChangeThePlan) {
    const std::string src = VPLPOOL_TEST_SOURCE;
    const Result direct = run("plan --mode direct");
    ASSERT_EQ(direct.code, 0) << direct.output;
    EXPECT_NE(direct.output.find("off  indirect bounce              mode direct renders no bounce"), std::string::npos)
        << direct.output;
    const Result still = run("plan " + src + "/configs/reuse/still.yaml --mode rsm");
    EXPECT_NE(still.output.find("whole frames kept: 35"), std::string::npos) << still.output;
    const Result off = run("plan " + src + "/configs/reuse/still.yaml --mode rsm --no-reuse");
    EXPECT_NE(off.output.find("whole frames kept: 0; reuse off"), std::string::npos) << off.output;
    EXPECT_NE(off.output.find("G-buffer: rendered on 36 frames (0-35)"), std::string::npos) << off.output;
}

TEST(Plan, BadInputIsExitTwoNamingTheFile) {
    const auto dir = freshTempDir("plan");
    const Result missing = run("plan " + (dir / "nope.yaml").string());
    EXPECT_EQ(missing.code, 2) << missing.output;
    EXPECT_NE(missing.output.find("nope.yaml"), std::string::npos) << missing.output;
    writeText(dir / "bad.yaml", "scene: generated:relic_room\nrender:\n  reuse: maybe\n");
    const Result bad = run("plan " + (dir / "bad.yaml").string());
    EXPECT_EQ(bad.code, 2) << bad.output;
    EXPECT_NE(bad.output.find("bad.yaml:3:"), std::string::npos) << bad.output;
}

// plan accepted 8192x4097, which render refuses (the frame's buffers past the
// memory budget): one check of a render's settings, run by every command that
// plans one (render, plan, farm prepare).
TEST(Plan, RefusesWhatRenderRefuses) {
    const auto dir = freshTempDir("plan_refuses");
    for (const std::string& cmd : {std::string("plan"), "render --out " + (dir / "out").string()}) {
        const Result r = run(cmd + " --scene generated:relic_room --frames 1 --resolution 8192x4097");
        EXPECT_EQ(r.code, 2) << cmd << ": " << r.output;
        EXPECT_NE(r.output.find("--resolution: 8192x4097"), std::string::npos) << cmd << ": " << r.output;
    }
    EXPECT_FALSE(fs::exists(dir / "out"));
}

// A render records the plan, and per frame what ran and what was kept; the
// same render without reuse writes the same PNG and EXR bytes.
TEST(Plan, RenderRecordsThePlanAndThePassesAndNoReuseWritesTheSameBytes) {
    const auto dir = freshTempDir("plan");
    const std::string src = VPLPOOL_TEST_SOURCE;
    const std::string args = "render " + src + "/configs/reuse/still.yaml --mode rsm --frames 3 --resolution 64x64 --exr --out ";
    const Result a = run(args + (dir / "kept").string());
    ASSERT_EQ(a.code, 0) << a.output;
    const Result b = run(args + (dir / "fresh").string() + " --no-reuse");
    ASSERT_EQ(b.code, 0) << b.output;
    for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png", "frame_0001.exr", "frame_0002.exr"})
        EXPECT_EQ(slurp(dir / "kept" / f), slurp(dir / "fresh" / f)) << f;
    const std::string run = slurp(dir / "kept" / "run.json");
    EXPECT_NE(run.find("\"effect_plan\""), std::string::npos);
    EXPECT_NE(run.find("\"whole_frames_kept\": 2"), std::string::npos) << run;
    const auto rows = lines(slurp(dir / "kept" / "stats.csv"));
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_NE(rows[0].find(",passes_run,passes_reused"), std::string::npos) << rows[0];
    EXPECT_NE(rows[1].find(",shadow+rsm+gbuffer+direct+indirect+resolve,"), std::string::npos) << rows[1];
    // Frame 2 is kept whole: nothing ran.
    EXPECT_NE(rows[3].find(",,shadow+rsm+gbuffer+direct+indirect+resolve"), std::string::npos) << rows[3];
    const auto fresh = lines(slurp(dir / "fresh" / "stats.csv"));
    ASSERT_EQ(fresh.size(), 4u);
    EXPECT_EQ(fresh[3].substr(fresh[3].size() - 1), ",") << "reuse off kept something: " << fresh[3];
}

// The mean CIEDE2000 the probe reports for `effect` ("the indirect bounce"), -1 when absent.
double probedMean(const std::string& output, const std::string& effect) {
    const std::string key = "probe: " + effect + " adds mean CIEDE2000 ";
    const auto at = output.find(key);
    return at == std::string::npos ? -1.0 : std::stod(output.substr(at + key.size()));
}

// The probe separates what structure cannot: the bounce inside the white-walled
// relic room changes the image a lot, the bounce of a lone convex scan under
// one light little (measured 6.9 and 0.10 on llvmpipe), and the fog box a lot.
TEST(Plan, TheProbeMeasuresWhatTheBounceAndTheVolumeAdd) {
    const Result room = run("plan --probe");
    ASSERT_EQ(room.code, 0) << room.output;
    EXPECT_GT(probedMean(room.output, "the indirect bounce"), 2.0) << room.output;
    const Result direct = run("plan --probe --mode direct");
    EXPECT_EQ(probedMean(direct.output, "the indirect bounce"), -1.0) << "direct mode has no bounce to probe";
    const std::string src = VPLPOOL_TEST_SOURCE;
    const Result fog = run("plan --probe " + src + "/configs/volume_box.yaml");
    EXPECT_GT(probedMean(fog.output, "the volume"), 2.0) << fog.output;
    VPL_REQUIRE_SCENES(scenes);
    const Result bunny = run("plan --probe --scene " + scenes + "/stanford_bunny/bunny_npm.glb");
    const double b = probedMean(bunny.output, "the indirect bounce");
    EXPECT_GE(b, 0.0) << bunny.output;
    EXPECT_LT(b, 0.5) << bunny.output;
}

}  // namespace

// --animation: a choice the scene can meet plans as render would; one past its animations, or a
// name it lacks, is exit 2 naming the option and what the scene has (docs/cli.md#--animation).
TEST(Plan, TheAnimationOptionIsCheckedAgainstTheScene) {
    VPL_REQUIRE_SCENES(scenes);
    const std::string cube = scenes + "/animated_cube/03_animated_cube.gltf";
    const Result first = run("plan --scene " + cube + " --frames 3 --animation 0");
    EXPECT_EQ(first.code, 0) << first.output;
    const Result past = run("plan --scene " + cube + " --animation 1");
    EXPECT_EQ(past.code, 2) << past.output;
    EXPECT_NE(past.output.find("--animation: animation 1: the scene has 1 animation(s), 0..0"), std::string::npos)
        << past.output;
    const Result unknown = run("plan --scene " + cube + " --animation Jump");
    EXPECT_EQ(unknown.code, 2) << unknown.output;
    EXPECT_NE(unknown.output.find("no animation named 'Jump'; the scene has 0 '"), std::string::npos) << unknown.output;
}
