// The real binary, run as a user would: exit codes (0 ok, 2 bad input or
// usage, 1 other failure), their messages, and the files a render leaves.
#include "io/formats/image_io.h"
#include "process_util.h"
#include "shared_scenes.h"

#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace {

using vpltest::Result;
using vpltest::run;
using vpltest::slurp;
using vpltest::statsWithoutTimes;
using vpltest::writeText;

}  // namespace

TEST(Cli, VersionNamesBuildAndBackends) {
    const Result r = run("--version");
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("vplpool 0."), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("build"), std::string::npos);
    EXPECT_NE(r.output.find("egl:"), std::string::npos);
    EXPECT_NE(r.output.find("osmesa:"), std::string::npos);
}

TEST(Cli, UsageErrorsExitWithTwo) {
    EXPECT_EQ(run("frobnicate").code, 2);
    EXPECT_EQ(run("render --no-such-flag").code, 2);
    const Result frames = run("render --scene generated:relic_room --frames 0");
    EXPECT_EQ(frames.code, 2);
    EXPECT_NE(frames.output.find("--frames"), std::string::npos) << frames.output;
    // Every command that takes --frames reads it with one parser, which names the bad item.
    const std::string sweepConfig = std::string(VPLPOOL_TEST_SOURCE) + "/configs/sweeps/two_rooms.yaml";
    for (const std::string& cmd : {std::string("render"), std::string("reference"), "sweep " + sweepConfig}) {
        const Result bad = run(cmd + " --scene generated:relic_room --frames 1,5,10-x:2 --out " +
                               (fs::path(VPLPOOL_TEST_TMP) / "never_written").string());
        EXPECT_EQ(bad.code, 2) << cmd << ": " << bad.output;
        EXPECT_NE(bad.output.find("--frames: '10-x:2' (in '1,5,10-x:2')"), std::string::npos) << cmd << ": " << bad.output;
    }
    EXPECT_FALSE(fs::exists(fs::path(VPLPOOL_TEST_TMP) / "never_written"));
    const Result res = run("render --scene generated:relic_room --resolution 64by64");
    EXPECT_EQ(res.code, 2);
    EXPECT_NE(res.output.find("--resolution"), std::string::npos) << res.output;
    const Result mode = run("render --scene generated:relic_room --mode fancy");
    EXPECT_EQ(mode.code, 2);
    EXPECT_NE(mode.output.find("unknown mode"), std::string::npos) << mode.output;
}

// Each mode's statistics say what it did: allsm renders a shadow map for every
// VPL on every frame it renders, pooled only for the VPLs it adds, rsm none.
// The scene holds still, so with reuse allsm keeps frame 1 whole, its VPLs'
// maps included, and renders them again only with --no-reuse.
TEST(Cli, EveryModeReportsItsShadowMapWork) {
    const auto dir = vpltest::freshTempDir("cli");
    for (const std::string variant : {"rsm", "pooled", "allsm", "allsm --no-reuse"}) {
        const std::string mode = variant.substr(0, variant.find(' '));
        const bool reuse = variant.find("--no-reuse") == std::string::npos;
        const auto out = dir / (reuse ? mode : mode + "_fresh");
        const Result r = run("render --scene generated:relic_room --frames 2 --resolution 32x32 --vpls 64 --mode " +
                             variant + " --out " + out.string());
        ASSERT_EQ(r.code, 0) << r.output;
        std::stringstream csv(slurp(out / "stats.csv"));
        std::string header, line;
        std::getline(csv, header);
        std::vector<std::string> names;
        std::stringstream hs(header);
        for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
        for (int frame = 0; frame < 2; ++frame) {
            ASSERT_TRUE(std::getline(csv, line)) << mode;
            std::map<std::string, std::string> row;
            std::stringstream ls(line);
            for (size_t i = 0; i < names.size(); ++i) std::getline(ls, row[names[i]], ',');
            EXPECT_EQ(row["mode"], mode);
            const int shadowMaps = std::stoi(row["shadow_maps_rendered"]);
            if (mode == "allsm") {
                EXPECT_EQ(shadowMaps, frame == 1 && reuse ? 0 : 64) << variant << " frame " << frame;
                if (frame == 1 && reuse) EXPECT_NE(row["passes_reused"].find("vpl_shadow"), std::string::npos);
            }
            if (mode == "rsm") {
                EXPECT_EQ(shadowMaps, 0);
            }
            if (mode == "pooled") {
                EXPECT_EQ(shadowMaps, std::stoi(row["vpl_added"]));
                EXPECT_LE(std::stoi(row["pool_size"]), 64 - std::stoi(row["unpooled_vpls"]));
                if (frame == 0) {
                    EXPECT_EQ(shadowMaps, std::stoi(row["pool_size"]));  // filled before frame 0
                }
            }
        }
    }
}

TEST(Cli, MissingSceneNamesTheFileAndWritesNothing) {
    const auto dir = vpltest::freshTempDir("cli");
    const Result r = run("render --scene " + (dir / "nope.glb").string() + " --out " + (dir / "out").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("nope.glb"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, ConfigErrorsCarryLineAndColumn) {
    const auto dir = vpltest::freshTempDir("cli");
    writeText(dir / "bad.yaml", "scene: generated:relic_room\nresolution: [64, 64]\nrender:\n  modde: direct\n");
    const Result r = run("render " + (dir / "bad.yaml").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("bad.yaml:4:3"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("modde"), std::string::npos) << r.output;
}

TEST(Cli, UnwritableOutputIsAFailureWithOne) {
    const auto dir = vpltest::freshTempDir("cli");
    writeText(dir / "file", "x");
    const Result r = run("render --scene generated:relic_room --frames 1 --resolution 16x16 --out " +
                         (dir / "file" / "sub").string());
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("file/sub"), std::string::npos) << r.output;
}

TEST(Cli, RenderWritesFramesStatisticsAndRunReport) {
    const auto dir = vpltest::freshTempDir("cli");
    const std::string args = "render --scene generated:relic_room --frames 2 --resolution 64x64 --exr --out ";
    const Result a = run(args + (dir / "a").string());
    ASSERT_EQ(a.code, 0) << a.output;
    for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0000.exr", "frame_0001.exr", "stats.csv",
                          "stats.jsonl", "run.json"})
        EXPECT_TRUE(fs::exists(dir / "a" / f)) << f;
    EXPECT_TRUE(vpltest::isWholePng(dir / "a" / "contact_sheet.png"));
    for (const auto& e : fs::directory_iterator(dir / "a"))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
    const std::string csv = slurp(dir / "a" / "stats.csv");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
    EXPECT_EQ(csv.rfind("frame,time_s,mode,pool_size,vpl_added,vpl_removed_occluded,vpl_removed_aged,"
                        "shadow_maps_rendered,unpooled_vpls,frame_ms,vpl_age_mean,vpl_age_max,vpl_flux_total,ms_",
                        0),
              0u)
        << csv;
    const std::string run1 = slurp(dir / "a" / "run.json");
    EXPECT_NE(run1.find("\"gl_renderer\""), std::string::npos);
    EXPECT_NE(run1.find("\"complete\""), std::string::npos);

    // The same render again gives identical images and statistics (timings aside).
    const Result b = run(args + (dir / "b").string());
    ASSERT_EQ(b.code, 0) << b.output;
    for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0000.exr", "frame_0001.exr"})
        EXPECT_EQ(slurp(dir / "a" / f), slurp(dir / "b" / f)) << f;
    EXPECT_EQ(statsWithoutTimes(dir / "a" / "stats.csv"), statsWithoutTimes(dir / "b" / "stats.csv"));
}

TEST(Cli, BatchKeepsGoingPastAFailingConfigAndReportsIt) {
    const auto dir = vpltest::freshTempDir("cli");
    writeText(dir / "good.yaml", "scene: generated:relic_room\nresolution: [16, 16]\nframes: 1\noutput:\n  folder: good\n");
    writeText(dir / "bad.yaml", "scene: missing.glb\nframes: 1\noutput:\n  folder: bad\n");
    const Result r = run("render " + (dir / "bad.yaml").string() + " " + (dir / "good.yaml").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("1 of 2 renders failed"), std::string::npos) << r.output;
    // The summary: configs, what finished, frames written, and the failure with its reason.
    EXPECT_NE(r.output.find("vplpool: batch of 2 renders in "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(" s: 1 finished, 1 frame written\n"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("  " + (dir / "bad.yaml").string() + ":1:8: scene file not found"), std::string::npos)
        << r.output;
    EXPECT_TRUE(fs::exists(dir / "good" / "frame_0000.png"));
    EXPECT_FALSE(fs::exists(dir / "bad"));
}

// Scenes given in place of configs render as with --scene, each into ./out/<stem>.
TEST(Cli, ScenesAsArgumentsRenderEachIntoItsOwnFolder) {
    const auto dir = vpltest::freshTempDir("cli");
    ASSERT_EQ(run("generate relic_room " + (dir / "room.glb").string()).code, 0);
    ASSERT_EQ(run("generate two_rooms " + (dir / "Rooms.GLB").string()).code, 0);
    const Result r = run("render room.glb Rooms.GLB --frames 1 --resolution 16x16", dir);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "out" / "room" / "frame_0000.png")) << r.output;
    EXPECT_TRUE(fs::exists(dir / "out" / "Rooms" / "frame_0000.png")) << r.output;
    EXPECT_NE(slurp(dir / "out" / "Rooms" / "run.json").find("Rooms.GLB"), std::string::npos);

    const Result both = run("render room.glb --scene Rooms.GLB --frames 1 --resolution 16x16", dir);
    EXPECT_EQ(both.code, 2) << both.output;
    EXPECT_NE(both.output.find("--scene: 'room.glb' is a scene already"), std::string::npos) << both.output;
}

// Two configs of one batch writing into one folder: the later one would
// overwrite the earlier one's frames, so it is refused; the batch goes on.
TEST(Cli, BatchRefusesASecondConfigWritingIntoTheSameFolder) {
    const auto dir = vpltest::freshTempDir("cli");
    const std::string body = "resolution: [16, 16]\nframes: 2\n";
    writeText(dir / "a.yaml", "scene: generated:relic_room\n" + body + "output: {folder: shared}\n");
    writeText(dir / "b.yaml", "scene: generated:two_rooms\n" + body + "output:\n  folder: ./shared/\n");
    writeText(dir / "c.yaml", "scene: generated:two_rooms\n" + body + "output: {folder: own}\n");
    const Result r = run("render a.yaml b.yaml c.yaml", dir);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("b.yaml:5:11: output folder " + (dir / "shared").string() +
                            " is where a.yaml, earlier in this batch, writes its frames"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("1 of 3 renders failed"), std::string::npos) << r.output;
    // a.yaml's sequence is whole and still a.yaml's; c.yaml rendered.
    EXPECT_NE(slurp(dir / "shared" / "run.json").find("relic_room"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "shared" / "frame_0001.png"));
    EXPECT_TRUE(fs::exists(dir / "own" / "frame_0001.png"));

    // Scenes with one name from two folders would share ./out/<stem>: the same.
    fs::create_directories(dir / "x");
    fs::create_directories(dir / "y");
    ASSERT_EQ(run("generate relic_room " + (dir / "x" / "scan.glb").string()).code, 0);
    ASSERT_EQ(run("generate two_rooms " + (dir / "y" / "scan.glb").string()).code, 0);
    const Result s = run("render x/scan.glb y/scan.glb --frames 1 --resolution 16x16", dir);
    EXPECT_EQ(s.code, 2) << s.output;
    EXPECT_NE(s.output.find("y/scan.glb: output folder " + (dir / "out" / "scan").string() +
                            " is where x/scan.glb, earlier in this batch"),
              std::string::npos)
        << s.output;
}

// A shorter run into a folder that holds a longer one: the new run writes its
// frames, leaves the others where they are and says that they are not its own.
TEST(Cli, RenderingAgainNamesTheFramesOfTheEarlierRunItLeaves) {
    const auto dir = vpltest::freshTempDir("cli");
    const std::string args = "render --scene generated:relic_room --resolution 16x16 --out " + (dir / "o").string();
    ASSERT_EQ(run(args + " --frames 4").code, 0);
    const Result again = run(args + " --frames 1");
    ASSERT_EQ(again.code, 0) << again.output;
    EXPECT_NE(again.output.find("holds 3 frame file(s) of an earlier run that this run does not write "
                                "(frame_0001.png ... frame_0003.png)"),
              std::string::npos)
        << again.output;
    EXPECT_TRUE(fs::exists(dir / "o" / "frame_0003.png"));
    EXPECT_EQ(vpltest::lines(slurp(dir / "o" / "stats.jsonl")).size(), 1u);
    const Result same = run(args + " --frames 4");
    ASSERT_EQ(same.code, 0) << same.output;
    EXPECT_EQ(same.output.find("earlier run"), std::string::npos) << same.output;
}

// --turntable N: N frames of one revolution; with a shorter period the
// sequence repeats exactly, frame for frame.
TEST(Cli, TurntableRevolvesAndRepeatsAfterItsPeriod) {
    const auto dir = vpltest::freshTempDir("cli");
    const Result r = run("render --scene generated:relic_room --turntable 3 --mode direct --resolution 32x32 --out " +
                         (dir / "t").string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "t" / "frame_0002.png"));
    EXPECT_FALSE(fs::exists(dir / "t" / "frame_0003.png"));
    EXPECT_NE(slurp(dir / "t" / "frame_0000.png"), slurp(dir / "t" / "frame_0001.png"));
    EXPECT_NE(slurp(dir / "t" / "run.json").find("\"turntable\": {"), std::string::npos);

    writeText(dir / "loop.yaml",
              "scene: generated:relic_room\nframes: {start: 0, end: 3, fps: 2}\nturntable: {period_s: 1, start_deg: 30}\n"
              "render: {mode: direct}\nresolution: [32, 32]\noutput: {folder: loop}\n");
    const Result loop = run("render loop.yaml", dir);
    ASSERT_EQ(loop.code, 0) << loop.output;
    EXPECT_EQ(slurp(dir / "loop" / "frame_0000.png"), slurp(dir / "loop" / "frame_0002.png"));
    EXPECT_EQ(slurp(dir / "loop" / "frame_0001.png"), slurp(dir / "loop" / "frame_0003.png"));
    EXPECT_NE(slurp(dir / "loop" / "frame_0000.png"), slurp(dir / "loop" / "frame_0001.png"));
}

// camera.path in a config: the camera moves inside the room from frame to
// frame, run.json records the keys, and --resume refuses a changed path (the
// frames already written were taken along the other one).
TEST(Cli, CameraPathMovesTheCameraAndResumeSeesAChangedPath) {
    const auto dir = vpltest::freshTempDir("cli");
    const std::string config =
        "scene: generated:relic_room\nframes: {start: 0, end: 2, fps: 1}\nresolution: [32, 32]\nrender: {mode: direct}\n"
        "camera:\n  target: [0, 0.9, 0]\n  path:\n    keys:\n      - {time: 0, position: [0, 1.4, 1.8], fov_deg: 50}\n"
        "      - {time: 2, position: [1.5, 1.2, -1.5], fov_deg: 35}\noutput: {folder: out}\n";
    writeText(dir / "fly.yaml", config);
    const Result r = run("render fly.yaml", dir);
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string f0 = slurp(dir / "out" / "frame_0000.png"), f1 = slurp(dir / "out" / "frame_0001.png"),
                      f2 = slurp(dir / "out" / "frame_0002.png");
    EXPECT_NE(f0, f1);
    EXPECT_NE(f1, f2);
    EXPECT_NE(slurp(dir / "out" / "run.json").find("\"path\": {"), std::string::npos);

    std::string changed = config;
    changed.replace(changed.find("[1.5, 1.2, -1.5]"), 16, "[1.5, 1.2, -1.4]");
    writeText(dir / "fly.yaml", changed);
    const Result resumed = run("render fly.yaml --resume", dir);
    EXPECT_EQ(resumed.code, 2) << resumed.output;
    EXPECT_NE(resumed.output.find("resolved_config.camera.path"), std::string::npos) << resumed.output;
}

// Every shared scene renders through the CLI, three frames so that the pool
// fills and then refreshes; the heavy images on the default back end, and
// Cli.RendersOnEachBackend below runs one Draco scene on each.
class CliSharedScene : public ::testing::TestWithParam<vpltest::SharedScene> {};

TEST_P(CliSharedScene, RendersThreeFrames) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = vpltest::freshTempDir("cli");
    const Result r = run("render --scene " + scenes + "/" + GetParam().path + " --frames 3 --resolution 96x96 --out " +
                         (dir / "out").string());
    ASSERT_EQ(r.code, 0) << GetParam().path << " (" << GetParam().what << ")\n" << r.output;
    EXPECT_TRUE(fs::exists(dir / "out" / "frame_0002.png"));
    EXPECT_EQ(vpltest::lines(slurp(dir / "out" / "stats.jsonl")).size(), 3u);
    EXPECT_NE(slurp(dir / "out" / "run.json").find("\"status\": \"complete\""), std::string::npos);
}

VPL_ON_EVERY_SHARED_SCENE(CliSharedScene);

TEST(Cli, RendersOnEachBackend) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = vpltest::freshTempDir("cli");
    for (const char* backend : {"egl", "osmesa"}) {
        const auto out = dir / backend;
        const Result r = run("render --scene " + scenes + "/draco_box/Box_Draco.glb --frames 2 --resolution 64x64 --backend " +
                             backend + " --out " + out.string());
        ASSERT_EQ(r.code, 0) << backend << "\n" << r.output;
        EXPECT_TRUE(fs::exists(out / "frame_0001.png")) << backend;
        EXPECT_NE(slurp(out / "run.json").find(std::string("\"backend\": \"") + backend), std::string::npos)
            << slurp(out / "run.json");
    }
}

// --ground shadow_catcher over a transparent background, as a catalogue's
// turntable: the scan opaque, its shadow on the invisible ground in the alpha,
// the ground elsewhere not seen; a wrong value is refused naming the option.
TEST(Cli, AShadowCatcherPutsTheShadowInTheAlpha) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = vpltest::freshTempDir("cli");
    const Result r = run("render --scene " + scenes + "/stanford_bunny/bunny_npm.glb --ground shadow_catcher "
                         "--background transparent --mode direct --frames 1 --resolution 64x64 --exr --out " +
                         (dir / "out").string());
    ASSERT_EQ(r.code, 0) << r.output;
    const vpl::ImageRgbF exr = vpl::readExr((dir / "out" / "frame_0000.exr").string());
    ASSERT_EQ(exr.alpha.size(), std::size_t(64 * 64));
    int opaque = 0, shadow = 0, clear = 0;
    for (float a : exr.alpha) {
        opaque += a == 1.f;
        shadow += a > 0.05f && a < 1.f;
        clear += a == 0.f;
    }
    EXPECT_GT(opaque, 100) << "the bunny";
    EXPECT_GT(shadow, 20) << "its shadows on the catcher";
    EXPECT_GT(clear, 1000) << "the ground where no shadow falls, and the background";
    EXPECT_NE(slurp(dir / "out" / "run.json").find("\"shadow_catcher\": true"), std::string::npos);
    const Result bad = run("render --scene " + scenes + "/stanford_bunny/bunny_npm.glb --ground floor --out " +
                           (dir / "bad").string());
    EXPECT_EQ(bad.code, 2) << bad.output;
    EXPECT_NE(bad.output.find("--ground: expected visible, shadow_catcher or none, got 'floor'"), std::string::npos)
        << bad.output;
    EXPECT_FALSE(fs::exists(dir / "bad" / "frame_0000.png"));
}
