// `render --check-against`: the project's own smoke render against the
// goldens it commits (tests/goldens/ci-smoke, rendered on llvmpipe), a
// deliberate change to the render that the check must catch, and the
// missing-golden and --update-goldens paths.
#include "cli/process_util.h"

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using vpltest::Result;
using vpltest::run;
using vpltest::slurp;
using vpltest::writeText;

std::string smokeConfig() { return vpltest::sourceDir() + "/configs/ci-smoke.yaml"; }
std::string smokeGoldens() { return vpltest::sourceDir() + "/tests/goldens/ci-smoke"; }

TEST(GoldenCheck, CiSmokeMatchesItsGoldens) {
    const auto dir = vpltest::freshTempDir("golden");
    const Result r = run("render " + smokeConfig() + " --out " + (dir / "out").string() + " --check-against " +
                         smokeGoldens());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("4 of 4 frames pass"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "frame_0000_diff.png"));
}

// indirect_clamp 0.02 -> 0.2 stands for a change to the renderer: small in the
// PNGs, caught by the EXRs' relative MSE (0.02 -> 0.05 moved no pixel here).
TEST(GoldenCheck, AChangedClampFailsTheSmokeCheck) {
    const auto dir = vpltest::freshTempDir("golden");
    std::string config = slurp(smokeConfig());
    const std::string from = "render: {mode: pooled,";
    ASSERT_NE(config.find(from), std::string::npos);
    // 10 x the default clamp: 0.05 moved no pixel of these 64^2 frames with interleave 2 (each pixel
    // gathers 16 of the 64 VPLs, none of them as close as the clamp distance).
    config.replace(config.find(from), from.size(), "render: {mode: pooled, indirect_clamp: 0.2,");
    config.replace(config.find("folder: ../out/ci-smoke"), 23, "folder: out");
    writeText(dir / "changed.yaml", config);
    const Result r = run("render changed.yaml --check-against " + smokeGoldens(), dir);
    EXPECT_EQ(r.code, 3) << r.output;
    EXPECT_NE(r.output.find("rel. MSE "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("worst mean dE00: frame_"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("_diff.png, <frame>_heat.png"), std::string::npos) << r.output;
    EXPECT_TRUE(vpltest::isWholePng(dir / "out" / "frame_0002_diff.png"));
    EXPECT_TRUE(vpltest::isWholePng(dir / "out" / "frame_0002_heat.png"));
    // The frames themselves are written whatever the check says.
    EXPECT_TRUE(vpltest::isWholePng(dir / "out" / "frame_0003.png"));
}

TEST(GoldenCheck, AMissingGoldenFailsAndSaysHowToAcceptTheOutput) {
    const auto dir = vpltest::freshTempDir("golden");
    const std::string args = "render --scene generated:relic_room --mode direct --frames 2 --resolution 16x16 --out " +
                             (dir / "out").string() + " --check-against " + (dir / "gold").string();
    const Result none = run(args);
    EXPECT_EQ(none.code, 2) << none.output;
    EXPECT_NE(none.output.find("--check-against: '" + (dir / "gold").string() + "' is not a folder"), std::string::npos)
        << none.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << "checked before rendering";

    ASSERT_EQ(run(args + " --update-goldens").code, 0);
    EXPECT_EQ(slurp(dir / "gold" / "frame_0001.png"), slurp(dir / "out" / "frame_0001.png"));
    fs::remove(dir / "gold" / "frame_0001.png");
    const Result missing = run(args);
    EXPECT_EQ(missing.code, 3) << missing.output;
    EXPECT_NE(missing.output.find("frame_0001: no golden"), std::string::npos) << missing.output;
    EXPECT_NE(missing.output.find("the same command with --update-goldens"), std::string::npos) << missing.output;
    ASSERT_EQ(run(args + " --update-goldens").code, 0);
    EXPECT_EQ(run(args).code, 0);
}

TEST(GoldenCheck, ThresholdOptionsNeedAFolderAndSaneValues) {
    EXPECT_EQ(run("render --scene generated:relic_room --max-de00 1").code, 2);
    EXPECT_EQ(run("render --scene generated:relic_room --update-goldens").code, 2);
    const Result negative = run("render --scene generated:relic_room --check-against . --max-relmse -1");
    EXPECT_EQ(negative.code, 2);
    EXPECT_NE(negative.output.find("--max-relmse: expected a finite number >= 0"), std::string::npos) << negative.output;
    // A run without PNGs has nothing to compare: refused before it renders.
    const auto dir = vpltest::freshTempDir("golden");
    writeText(dir / "exr_only.yaml", "scene: generated:relic_room\nframes: 1\nresolution: [16, 16]\n"
                                     "output: {folder: out, png: false, exr: true}\n");
    const Result noPng = run("render exr_only.yaml --check-against .", dir);
    EXPECT_EQ(noPng.code, 2) << noPng.output;
    EXPECT_NE(noPng.output.find("writes none (output.png: false)"), std::string::npos) << noPng.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "frame_0000.exr"));
}

}  // namespace

// `render g.yaml --out goldens --check-against goldens` overwrote the goldens
// with the new frames, checked them against themselves and passed ("3 of 3
// frames pass", exit 0): the output and goldens folders are kept apart.
TEST(GoldenCheck, AGoldensFolderThatIsInsideOrAroundTheOutputIsRefused) {
    const auto dir = vpltest::freshTempDir("golden_apart");
    const std::string base = "render --scene generated:relic_room --mode direct --frames 2 --resolution 16x16";
    ASSERT_EQ(run(base + " --out out --check-against goldens --update-goldens", dir).code, 0);
    const std::string golden = slurp(dir / "goldens" / "frame_0000.png");
    for (const std::string& out : {"goldens", "goldens/run", "."}) {
        const Result r = run(base + " --exposure 3 --out " + out + " --check-against goldens", dir);
        EXPECT_EQ(r.code, 2) << out << ": " << r.output;
        EXPECT_NE(r.output.find("--out: output folder "), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("the goldens folder"), std::string::npos) << r.output;
        EXPECT_EQ(r.output.find("frames pass"), std::string::npos) << r.output;
    }
    EXPECT_EQ(slurp(dir / "goldens" / "frame_0000.png"), golden);
    EXPECT_FALSE(fs::exists(dir / "goldens" / "run"));
}

// --update-goldens into the scene's folder replaced the scene's texture
// (scan/frame_0000.png) with a render: the goldens folder is a folder the run
// writes, under the rule of the output folder.
TEST(GoldenCheck, UpdateGoldensNeverOverwritesTheScenesFiles) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = vpltest::freshTempDir("golden_scene");
    fs::create_directories(dir / "scan");
    std::string gltf = slurp(fs::path(scenes) / "animated_cube" / "03_animated_cube.gltf");
    const std::string bin = "03_animated_cube.bin";
    ASSERT_NE(gltf.find(bin), std::string::npos);
    gltf.replace(gltf.find(bin), bin.size(), "frame_0000.png");
    writeText(dir / "scan" / "cube.gltf", gltf);
    fs::copy_file(fs::path(scenes) / "animated_cube" / bin, dir / "scan" / "frame_0000.png");
    const std::string before = slurp(dir / "scan" / "frame_0000.png");
    const Result r = run("render scan/cube.gltf --mode direct --frames 1 --resolution 16x16 --out out "
                         "--check-against scan --update-goldens",
                         dir);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--check-against: goldens folder " + (dir / "scan").string() + " holds cube.gltf, frame_0000.png"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(slurp(dir / "scan" / "frame_0000.png"), before);
    EXPECT_FALSE(fs::exists(dir / "out")) << "refused before rendering";
}

// A 3 GB file named as a golden was read whole (4.4 GB, 40 s) before "not a PNG".
TEST(GoldenCheck, AHugeGoldenIsRefusedFromItsHeader) {
    const auto dir = vpltest::freshTempDir("golden_huge");
    fs::create_directories(dir / "goldens");
    writeText(dir / "goldens" / "frame_0000.png", "");
    ASSERT_EQ(::truncate((dir / "goldens" / "frame_0000.png").c_str(), off_t(3) << 30), 0);  // sparse
    const auto t0 = std::chrono::steady_clock::now();
    const Result r = run("render --scene generated:relic_room --mode direct --frames 1 --resolution 16x16 --out out "
                         "--check-against goldens",
                         dir);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("goldens/frame_0000.png: not a PNG file"), std::string::npos) << r.output;
}
