// Volumes through the real binary: a bad .vdb (a text file, a missing one)
// exits 2 naming the config's line:column and the file, before any output
// exists; `reference` renders a generated box volume (its image differs from
// the same room without it; the closed-form checks are in
// tests/reference/volume_reference_test.cpp); `render` (GPU) renders it too,
// and refuses a second volume (it renders one) rather than dropping it.
#include "process_util.h"

#include <fstream>

namespace fs = std::filesystem;

namespace {

using vpltest::Result;
using vpltest::run;
using vpltest::writeText;

// A 24x24 view of the generated room with one spot light, `volume` appended under `volumes:`.
std::string configWith(const fs::path& out, const std::string& volume) {
    return "scene: generated:relic_room\n"
           "camera: {position: [0, 1.4, 1.8], target: [0, 0.85, 0], fov_deg: 55}\n"
           "gltf_lights: false\n"
           "lights:\n"
           "  - {name: spot, type: spot, position: [-1.0, 2.4, 0.8], target: [0, 0.5, 0], intensity: 30}\n"
           "resolution: [24, 24]\n"
           "output: {folder: " + out.string() + "}\n"
           "volumes:\n" + volume;
}

}  // namespace

TEST(VolumeCli, BadVdbFilesExitTwoAtTheConfigLineWithNoOutput) {
    const fs::path dir = vpltest::freshTempDir("volcli");
    writeText(dir / "notvdb.vdb", "hello\n");
    struct Case {
        std::string file;
        const char* says;
    } cases[] = {{"notvdb.vdb", "not an OpenVDB file"}, {"absent.vdb", "file not found"}};
    for (const auto& c : cases) {
        const fs::path out = dir / "out";
        writeText(dir / "bad.yaml", configWith(out, "  - file: " + c.file + "\n"));
        for (const char* command : {"reference", "render"}) {
            const Result r = run(std::string(command) + " " + (dir / "bad.yaml").string());
            EXPECT_EQ(r.code, 2) << r.output;
            EXPECT_NE(r.output.find("bad.yaml:9:11"), std::string::npos) << r.output;
            EXPECT_NE(r.output.find((dir / c.file).string()), std::string::npos) << r.output;
            EXPECT_NE(r.output.find(c.says), std::string::npos) << r.output;
            EXPECT_FALSE(fs::exists(out)) << command;
            EXPECT_FALSE(fs::exists(dir / "out_reference")) << command;
        }
    }
}

TEST(VolumeCli, BothBackEndsRenderABoxVolumeAndRenderRefusesASecondOne) {
    const fs::path dir = vpltest::freshTempDir("volcli");
    const std::string box = "  - box: {min: [-1.5, 0, -1.5], max: [1.5, 2.5, 1.5], density: 1}\n"
                            "    albedo: 0.9\n    density_scale: 0.6\n";
    writeText(dir / "box.yaml", configWith(dir / "fog", box));
    const Result r = run("reference " + (dir / "box.yaml").string() + " --spp 1 --bounces 0");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "fog_reference" / "frame_0000.exr"));
    const Result gpu = run("render " + (dir / "box.yaml").string() + " --mode direct");
    ASSERT_EQ(gpu.code, 0) << gpu.output;
    EXPECT_TRUE(fs::exists(dir / "fog" / "frame_0000.png"));

    // The same room without the fog renders another picture.
    writeText(dir / "clear.yaml", configWith(dir / "clear", ""));
    ASSERT_EQ(run("reference " + (dir / "clear.yaml").string() + " --spp 1 --bounces 0").code, 0);
    const std::string fog = vpltest::slurp(dir / "fog_reference" / "frame_0000.png");
    const std::string clear = vpltest::slurp(dir / "clear_reference" / "frame_0000.png");
    EXPECT_NE(fog, clear);

    writeText(dir / "two.yaml", configWith(dir / "two", box + box));
    const Result two = run("render " + (dir / "two.yaml").string());
    EXPECT_EQ(two.code, 2) << two.output;
    EXPECT_NE(two.output.find("two.yaml:12:5"), std::string::npos) << two.output;
    EXPECT_NE(two.output.find("renders one volume"), std::string::npos) << two.output;
    EXPECT_FALSE(fs::exists(dir / "two"));
}

TEST(VolumeCli, ResumeSeesAChangedVolume) {
    // run.json records the volumes, so --resume keeps frames only while the medium is the same.
    const fs::path dir = vpltest::freshTempDir("volcli");
    auto box = [](const char* density) {
        return std::string("  - box: {min: [-1.5, 0, -1.5], max: [1.5, 2.5, 1.5], density: ") + density + "}\n";
    };
    writeText(dir / "fog.yaml", configWith(dir / "fog", box("1")));
    ASSERT_EQ(run("render " + (dir / "fog.yaml").string() + " --mode direct").code, 0);
    const Result same = run("render " + (dir / "fog.yaml").string() + " --mode direct --resume");
    EXPECT_EQ(same.code, 0) << same.output;
    EXPECT_NE(same.output.find("already complete"), std::string::npos) << same.output;
    writeText(dir / "fog.yaml", configWith(dir / "fog", box("2")));
    const Result changed = run("render " + (dir / "fog.yaml").string() + " --mode direct --resume");
    EXPECT_EQ(changed.output.find("already complete"), std::string::npos) << changed.output;
}
