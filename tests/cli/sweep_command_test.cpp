// `vplpool sweep` as a user runs it, on a tiny grid of the two_rooms leak
// scene: the report files appear, one row per run, and the numbers say what
// the method is about (pooled leaks far less red light through the wall
// than rsm). 48x36 pixels, two frames, a 16-spp reference: a few seconds.
#include "io/formats/image_io.h"
#include "pipeline/metrics.h"
#include "process_util.h"
#include "shared_scenes.h"

#include <gtest/gtest.h>

using namespace vpltest;

namespace {

const char* kSweep =
    "scene: generated:two_rooms\n"
    "camera: {gltf: Camera}\n"
    "gltf_lights: false\n"
    "lights:\n"
    "  - {name: spot, type: spot, position: [-1.5, 2.4, 0], direction: [0, -1, 0], intensity: 40,\n"
    "     inner_cone_deg: 30, outer_cone_deg: 50,\n"
    "     path: {keys: [{time: 0, position: [-1.6, 2.4, 0.2]}, {time: 1, position: [-1.0, 2.4, -0.4]}]}}\n"
    "frames: {start: 0, end: 1}\n"
    "resolution: [48, 36]\n"
    "render: {vpls: 64, unpooled_vpls: 16, exposure_ev: 1}\n"
    "output: {folder: out}\n"
    "sweep: {modes: [rsm, pooled], vpls: [64], reference_spp: 16}\n";

std::vector<std::vector<std::string>> csvRows(const std::string& text) {
    std::vector<std::vector<std::string>> rows;
    std::stringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> cells;
        std::stringstream cs(line);
        for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
        rows.push_back(cells);
    }
    return rows;
}

}  // namespace

TEST(Sweep, WritesTheReportAndPooledLeaksLessThanRsm) {
    const auto dir = freshTempDir("sweep");
    writeText(dir / "sweep.yaml", kSweep);
    // --frames and --spp as the config has them: the report's command must carry them.
    const Ended r = runVplpool({"sweep", (dir / "sweep.yaml").string(), "--frames", "2", "--spp", "16"}, dir / "sweep.log");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(slurp(dir / "out" / "sweep.md").find("- command: `vplpool sweep " + (dir / "sweep.yaml").string() + " --frames 2 --spp 16`"),
              std::string::npos);
    for (const char* f : {"sweep.csv", "sweep.md", "sweep.svg", "reference/frame_0001.exr", "runs/0/frame_0000.png",
                          "runs/1/label.txt"})
        EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
    const auto rows = csvRows(slurp(dir / "out" / "sweep.csv"));
    ASSERT_EQ(rows.size(), 3u) << "header and one row per run";
    const auto& header = rows[0];
    const auto col = [&](const char* name) {
        return std::size_t(std::find(header.begin(), header.end(), name) - header.begin());
    };
    ASSERT_LT(col("rel_mse"), header.size());
    EXPECT_EQ(rows[1][col("mode")], "rsm");
    EXPECT_EQ(rows[2][col("mode")], "pooled");
    const double rsmError = std::stod(rows[1][col("rel_mse")]), pooledError = std::stod(rows[2][col("rel_mse")]);
    EXPECT_LT(pooledError, 0.5 * rsmError) << "rsm's light through the wall should dominate its error";
    // Each run's indirect light and the reference's are written as EXRs, the very images behind
    // the indirect metrics: their luminance sums give the table's energy ratio.
    for (int run = 0; run < 2; ++run) {
        vpl::RadianceSums sums, referenceSums;
        for (const char* frame : {"frame_0000", "frame_0001"}) {
            const auto image = vpl::readExr((dir / "out/runs" / std::to_string(run) / (std::string(frame) + ".indirect.exr")).string());
            const auto reference = vpl::readExr((dir / "out/reference" / (std::string(frame) + ".indirect.exr")).string());
            ASSERT_EQ(image.width * image.height, 48 * 36);
            sums.add(image.rgb);
            referenceSums.add(reference.rgb);
        }
        ASSERT_GT(referenceSums.luminance, 0.0);
        EXPECT_NEAR(sums.luminance / referenceSums.luminance, std::stod(rows[size_t(run) + 1][col("indirect_energy_ratio")]),
                    2e-5)
            << "run " << run;
    }
    const std::string svg = slurp(dir / "out" / "sweep.svg");
    EXPECT_EQ(svg.rfind("<svg", 0), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_NE(slurp(dir / "out" / "sweep.md").find("GL_RENDERER"), std::string::npos);
    // report.html: the same runs, plotted (a point per run, the front joined) and tabled, self-contained.
    const std::string html = slurp(dir / "out" / "report.html");
    EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
    EXPECT_EQ(html.find("http"), std::string::npos);
    EXPECT_NE(html.find(">Pareto front<"), std::string::npos);
    std::size_t points = 0;
    for (auto p = html.find("<circle class=\"marker\""); p != std::string::npos; p = html.find("<circle class=\"marker\"", p + 1))
        ++points;
    EXPECT_EQ(points, 2u) << "one point per run";
    EXPECT_NE(html.find("<td>pooled vpls=64"), std::string::npos);
}

TEST(Sweep, AConfigWithoutASweepSectionIsBadInput) {
    const auto dir = freshTempDir("sweep");
    writeText(dir / "plain.yaml", "scene: generated:two_rooms\noutput: {folder: out}\n");
    const Ended r = runVplpool({"sweep", (dir / "plain.yaml").string()}, dir / "plain.log");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("no `sweep:` section"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv"));
}

// sweep wrote into its output folder without the rules of every folder a
// command writes: one holding the scene's files, or one another process holds.
TEST(Sweep, ItsOutputFolderFollowsTheFolderRules) {
    const auto dir = freshTempDir("sweep_rules");
    ASSERT_EQ(run("generate relic_room " + (dir / "scan" / "room.glb").string()).code, 0);
    writeText(dir / "scan" / "s.yaml", "scene: room.glb\nresolution: [16, 16]\nframes: {start: 0, end: 0}\n"
                                       "sweep: {modes: [direct], reference_spp: 1}\noutput: {folder: .}\n");
    const Ended r = runVplpool({"sweep", (dir / "scan" / "s.yaml").string()}, dir / "sweep.log");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("output folder " + (dir / "scan").string() + " holds room.glb"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "scan" / "reference"));
}

// Ctrl-C while the reference is being traced (the sweep's first and longest
// phase) ends the process by the signal and says what was done, as a render
// does; it used to end with exit 1 and no word. 200 reference frames: the
// signal lands after the first one, long before the last.
TEST(Sweep, SigintDuringTheReferenceEndsByTheSignalAndSaysSo) {
    const auto dir = freshTempDir("sweep");
    std::string config = kSweep;
    config.replace(config.find("frames: {start: 0, end: 1}"), std::string("frames: {start: 0, end: 1}").size(),
                   "frames: {start: 0, end: 199}");
    writeText(dir / "long.yaml", config);
    Child child({"sweep", (dir / "long.yaml").string()}, dir / "long.log");
    ASSERT_TRUE(child.waitForOutput("reference frame 0:", 60)) << slurp(dir / "long.log");
    child.signal(SIGINT);
    const Ended e = child.wait();
    EXPECT_EQ(e.signal, SIGINT) << "exit code " << e.exitCode << "\n" << e.output;
    EXPECT_NE(e.output.find("interrupted by SIGINT during the reference"), std::string::npos) << e.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv"));
    EXPECT_TRUE(fs::exists(dir / "out" / "reference" / "frame_0000.exr"));
}

// Every shared scene goes through the whole sweep (reference, GPU direct, one
// pooled run, metrics, report) at 16x16 with a 1-spp reference: a scene the
// loader refuses is refused cleanly (exit 2), never a crash.
// A tiny sweep (one mode, one reference sample) over every shared scene: the
// reference's Embree scene and the GPU's agree on what they load.
class SweepSharedScene : public ::testing::TestWithParam<vpltest::SharedScene> {};

TEST_P(SweepSharedScene, Runs) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = freshTempDir("sweep");
    writeText(dir / "tiny.yaml",
              "scene: generated:two_rooms\nframes: {start: 0, end: 1}\nresolution: [16, 16]\n"
              "render: {vpls: 16, unpooled_vpls: 4}\noutput: {folder: out}\n"
              "sweep: {modes: [pooled], reference_spp: 1}\n");
    const Ended r = runVplpool({"sweep", (dir / "tiny.yaml").string(), "--scene", scenes + "/" + GetParam().path,
                                "--out", (dir / "out").string()},
                               dir / "sweep.log");
    ASSERT_EQ(r.exitCode, 0) << GetParam().path << " (" << GetParam().what << ")\n" << r.output;
    EXPECT_TRUE(fs::exists(dir / "out" / "sweep.csv"));
}

VPL_ON_EVERY_SHARED_SCENE(SweepSharedScene);
