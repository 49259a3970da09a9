// Bad input through the real binary: every case exits with 2, the message names
// the file and the place (line:column in a config or .gltf, the JSON path in a
// glTF), and the output folder is left without a single file. The broken
// scenes are derived here from `vplpool generate`, so no shared data is needed.
#include "process_util.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

namespace fs = std::filesystem;

namespace {

using vpltest::Result;
using vpltest::run;
using vpltest::writeText;

std::vector<char> readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const fs::path& p, const std::vector<char>& b) {
    std::ofstream(p, std::ios::binary).write(b.data(), std::streamsize(b.size()));
}

// Regular files anywhere under `dir` (0 when it does not exist).
int filesUnder(const fs::path& dir) {
    if (!fs::exists(dir)) return 0;
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) ++n;
    return n;
}

class BadInput : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = vpltest::freshTempDir("bad_input");
        const Result g = run("generate relic_room " + (dir_ / "room.glb").string());
        ASSERT_EQ(g.code, 0) << g.output;
        room_ = readBytes(dir_ / "room.glb");
        ASSERT_GT(room_.size(), 100u);
    }

    // Renders `args` into a fresh output folder (half the cases have it
    // already, empty) and checks exit code 2, every expected part of the
    // message, and that the folder holds no file afterwards.
    void expectRefused(const std::string& args, const std::vector<std::string>& parts) {
        const fs::path out = dir_ / ("out" + std::to_string(++runs_));
        if (runs_ % 2) fs::create_directories(out);
        const Result r = run("render " + args + " --frames 2 --resolution 16x16 --out " + out.string());
        EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
        EXPECT_NE(r.output.find("vplpool: error: "), std::string::npos) << r.output;
        for (const auto& part : parts) EXPECT_NE(r.output.find(part), std::string::npos) << "lacks '" << part << "':\n" << r.output;
        EXPECT_EQ(filesUnder(out), 0) << args << " left files in " << out;
    }

    fs::path dir_;
    std::vector<char> room_;
    int runs_ = 0;
};

TEST_F(BadInput, BrokenGlbFiles) {
    const fs::path cut = dir_ / "cut.glb";
    writeBytes(cut, std::vector<char>(room_.begin(), room_.begin() + std::ptrdiff_t(room_.size() / 2)));
    expectRefused("--scene " + cut.string(), {cut.string() + ": truncated GLB"});

    std::vector<char> magic = room_;
    magic[0] = 'x';
    writeBytes(dir_ / "magic.glb", magic);
    expectRefused("--scene " + (dir_ / "magic.glb").string(), {"magic.glb: not a GLB file: bad magic"});

    // The Draco payload of the first mesh overwritten: the JSON path of its primitive.
    std::vector<char> draco = room_;
    std::uint32_t jsonLen;
    std::memcpy(&jsonLen, &draco[12], 4);
    const std::size_t bin = 20 + jsonLen + 8;
    for (std::size_t i = bin; i < bin + 64 && i < draco.size(); ++i) draco[i] = char(0xA5 ^ i);
    writeBytes(dir_ / "draco.glb", draco);
    expectRefused("--scene " + (dir_ / "draco.glb").string(),
                  {"draco.glb: meshes[", "].extensions.KHR_draco_mesh_compression", "Draco"});

    // inspect refuses the same way.
    const Result r = run("inspect " + cut.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("truncated GLB"), std::string::npos) << r.output;
}

TEST_F(BadInput, BrokenGltfJson) {
    writeText(dir_ / "syntax.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [{\"mesh\": 0]\n}\n");
    expectRefused("--scene " + (dir_ / "syntax.gltf").string(), {"syntax.gltf:3:", "JSON syntax error"});
    writeText(dir_ / "range.gltf",
              "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": 3}], \"scenes\": [{\"nodes\": [0]}]}");
    expectRefused("--scene " + (dir_ / "range.gltf").string(), {"range.gltf: nodes[0].mesh: index 3 is out of range"});
    writeText(dir_ / "ext.gltf",
              "{\"asset\": {\"version\": \"2.0\"}, \"extensionsRequired\": [\"KHR_gaussian_splatting\"]}");
    expectRefused("--scene " + (dir_ / "ext.gltf").string(),
                  {"ext.gltf: extensionsRequired[0]: required extension 'KHR_gaussian_splatting' is not supported"});
    writeText(dir_ / "nobin.gltf",
              "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"byteLength\": 8, \"uri\": \"gone.bin\"}]}");
    expectRefused("--scene " + (dir_ / "nobin.gltf").string(), {"nobin.gltf: buffers[0].uri: buffer file 'gone.bin' not found"});
}

TEST_F(BadInput, BrokenConfigs) {
    // A type error, a range error, a reference to a generator and to a glTF camera that do not exist.
    const fs::path type = dir_ / "type.yaml";
    writeText(type, "scene: generated:relic_room\nresolution: [64, wide]\n");
    expectRefused(type.string(), {type.string() + ":2:18: resolution[1]: expected an integer"});
    const fs::path range = dir_ / "range.yaml";
    writeText(range, "scene: generated:relic_room\nrender:\n  vpls: 0\n");
    expectRefused(range.string(), {range.string() + ":3:9: render.vpls: must be in 1..4096"});
    const fs::path gen = dir_ / "gen.yaml";
    writeText(gen, "scene: generated:cathedral\n");
    expectRefused(gen.string(), {gen.string() + ":1:8:", "unknown generated scene 'cathedral'"});
    const fs::path cam = dir_ / "cam.yaml";
    writeText(cam, "scene: generated:relic_room\ncamera:\n  gltf: Showcase\n");
    expectRefused(cam.string(), {cam.string() + ":3:9:", "no camera named 'Showcase'"});
    // A config whose scene is broken: the scene file is named.
    writeBytes(dir_ / "cut.glb", std::vector<char>(room_.begin(), room_.begin() + 40));
    const fs::path broken = dir_ / "broken_scene.yaml";
    writeText(broken, "scene: cut.glb\n");
    expectRefused(broken.string(), {(dir_ / "cut.glb").string() + ": truncated GLB"});
    // A scene that is not there: the config line that names it, and the path it resolved to.
    const fs::path missing = dir_ / "missing_scene.yaml";
    writeText(missing, "# a scan not copied yet\nscene: scans/amphora.glb\n");
    expectRefused(missing.string(),
                  {missing.string() + ":2:8: scene file not found: " + (dir_ / "scans/amphora.glb").string()});
    expectRefused("--scene " + (dir_ / "gone.glb").string(), {"--scene: scene file not found: "});
    // The config's own output folder stays empty too.
    const fs::path own = dir_ / "own.yaml";
    writeText(own, "scene: generated:relic_room\noutput: {folder: own_out}\nlights:\n  - {gltf: Sun}\n");
    const Result r = run("render " + own.string() + " --frames 1 --resolution 16x16");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(own.string() + ":4:12: the scene has no light named 'Sun'"), std::string::npos) << r.output;
    EXPECT_EQ(filesUnder(dir_ / "own_out"), 0);
}

// The VPL counts: one range (1..4096) for the config and --vpls, and a pooled
// render needs room for its pool whichever way the mode was chosen (both were
// `internal error: VplPool: capacity -16` at run time).
TEST_F(BadInput, VplCountsFollowTheConfigsRules) {
    const fs::path pooled = dir_ / "pooled16.yaml";
    writeText(pooled, "scene: generated:relic_room\nrender:\n  vpls: 16\n");
    expectRefused(pooled.string(), {pooled.string() + ":3:9: render.vpls: 16 VPLs leave the pool no room in pooled mode"});
    const fs::path rsm = dir_ / "rsm16.yaml";
    writeText(rsm, "scene: generated:relic_room\nrender:\n  mode: rsm\n  vpls: 16\n");
    expectRefused(rsm.string() + " --mode pooled",
                  {rsm.string() + ":4:9: render.vpls: 16 VPLs leave the pool no room in pooled mode"});
    expectRefused("--scene generated:relic_room --vpls 0", {"--vpls: must be in 1..4096, got 0"});
    expectRefused("--scene generated:relic_room --vpls 4097", {"--vpls: must be in 1..4096, got 4097"});
    // One VPL is in the range (the CLI refused it); it renders, pooled, 8x8.
    const Result one = run("render --scene generated:relic_room --vpls 1 --frames 1 --resolution 8x8 --out " +
                           (dir_ / "one").string());
    EXPECT_EQ(one.code, 0) << one.output;
    EXPECT_TRUE(fs::exists(dir_ / "one" / "frame_0000.png")) << one.output;
}

// Past a GL limit: refused with exit 2, naming the option or config line and
// the limit, before the renderer allocates (so these runs take well under a
// second). 3000 VPLs need more texture-array layers than llvmpipe's (and
// NVIDIA's) GL_MAX_ARRAY_TEXTURE_LAYERS of 2048: allsm one per VPL, pooled one
// per pooled VPL (3000 - the default share of 375 unpooled).
TEST_F(BadInput, SettingsPastTheDeviceLimitsAreRefusedUpFront) {
    expectRefused("--scene generated:relic_room --vpls 3000 --mode allsm",
                  {"--vpls: 3000 VPLs in allsm mode need a shadow-map layer each", "GL_MAX_ARRAY_TEXTURE_LAYERS"});
    expectRefused("--scene generated:relic_room --vpls 3000",
                  {"--vpls: 3000 VPLs in pooled mode keep a pool of 2625", "GL_MAX_ARRAY_TEXTURE_LAYERS"});
    // A 16384x16384 frame (an incomplete framebuffer, status 36054, before) and
    // 8192x8192 (std::bad_alloc): past the frame-buffer budget.
    for (const char* res : {"16384x16384", "8192x8192"}) {
        const Result r = run("render --scene generated:relic_room --mode direct --frames 1 --resolution " +
                             std::string(res) + " --out " + (dir_ / "huge").string());
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("vplpool: error: --resolution: " + std::string(res) + " needs "), std::string::npos)
            << r.output;
        EXPECT_NE(r.output.find("more than the budget of 4.0 GiB"), std::string::npos) << r.output;
        EXPECT_EQ(filesUnder(dir_ / "huge"), 0);
    }
    const fs::path big = dir_ / "big.yaml";
    writeText(big, "scene: generated:relic_room\nresolution: [16384, 16384]\nrender: {mode: direct}\n");
    const Result r = run("render " + big.string() + " --frames 1 --out " + (dir_ / "huge").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(big.string() + ":2:13: resolution: 16384x16384 needs"), std::string::npos) << r.output;
}

// inspect of a file that is neither .gltf JSON nor a GLB: said so, without
// echoing its bytes (a JSON syntax error quoting them, before).
TEST_F(BadInput, InspectOfANonGltfFileSaysSo) {
    for (const char* name : {"cloud.vdb", "photo.png"}) {
        const fs::path p = dir_ / name;
        writeBytes(p, {'\x89', 'P', 'N', 'G', 'R', 'A', 'W', 'B', 'Y', 'T', 'E', 'S', '\x01', '\x02'});
        const Result r = run("inspect " + p.string());
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find(p.string() + ": not a glTF file (.gltf JSON or .glb)"), std::string::npos) << r.output;
        EXPECT_EQ(r.output.find("RAWBYTES"), std::string::npos) << r.output;
    }
}

}  // namespace

namespace {

// Probes of the limits: what CLI11 or a plain read would take silently (a
// seed that wraps, an endless "config", a folder for a scene, a range that
// takes minutes to check) is refused at the option or the config's line.
TEST_F(BadInput, OutOfRangeSeedsAreRefusedAsTheConfigRefusesThem) {
    // CLI11 wrapped both to 18446744073709551615.
    for (const char* seed : {"-1", "18446744073709551616", "1e3"})
        expectRefused(std::string("--scene generated:relic_room --mode direct --seed ") + seed,
                      {"--seed: expected an integer 0..18446744073709551615"});
    // The largest seed is a seed.
    const Result r = run("render --scene generated:relic_room --mode direct --frames 1 --resolution 8x8 --seed "
                         "18446744073709551615 --out " + (dir_ / "top").string());
    EXPECT_EQ(r.code, 0) << r.output;
}

TEST_F(BadInput, ConfigsThatAreNotRegularFilesOrTooLargeAreRefusedBeforeReading) {
    // Read to the end before, 4 GB of zeros later it failed.
    if (fs::exists("/dev/zero")) expectRefused("/dev/zero", {"/dev/zero: is a character device, not a regular file"});
    const fs::path big = dir_ / "big.yaml";
    {
        std::ofstream out(big);
        out << "scene: generated:relic_room\n";
        for (int i = 0; out.tellp() <= std::streamoff(1024 * 1024); ++i) out << "# padding line " << i << "\n";
    }
    expectRefused(big.string(), {big.string() + ": the config is ", "at most 1 MiB"});
    // The same text within the limit is a config.
    writeText(dir_ / "small.yaml", "scene: generated:relic_room\n# padding\n");
    const Result r = run("render " + (dir_ / "small.yaml").string() + " --mode direct --frames 1 --resolution 8x8 --out " +
                         (dir_ / "small_out").string());
    EXPECT_EQ(r.code, 0) << r.output;
}

TEST_F(BadInput, AFolderAsTheSceneIsReportedWhereItIsNamed) {
    fs::create_directories(dir_ / "scans");
    const fs::path cfg = dir_ / "folder_scene.yaml";
    writeText(cfg, "# the folder, not the scan in it\nscene: scans\n");
    expectRefused(cfg.string(), {cfg.string() + ":2:8: scene " + (dir_ / "scans").string() + " is a folder, not a glTF file"});
    expectRefused("--scene " + (dir_ / "scans").string(), {"--scene: scene ", "is a folder, not a glTF file"});
}

TEST_F(BadInput, FrameRangesPastTheLimitAreRefusedAtOnce) {
    // Before, each of the 100 million frames was resolved (about 25 s) before the first render.
    const fs::path log = dir_ / "frames.log";
    vpltest::Child child(vpltest::words("render --scene generated:relic_room --mode direct --resolution 8x8 --frames "
                                        "0-100000000 --out " + (dir_ / "frames_out").string()),
                         log);
    ASSERT_TRUE(child.waitForOutput("vplpool: error: ", 10)) << "still running after 10 s";
    const vpltest::Ended e = child.wait();
    EXPECT_EQ(e.exitCode, 2) << e.output;
    EXPECT_NE(e.output.find("--frames: '0-100000000' makes 100000001 frames; a run renders at most 10000000"),
              std::string::npos)
        << e.output;
    const fs::path cfg = dir_ / "long.yaml";
    writeText(cfg, "scene: generated:relic_room\nframes: {start: 0, end: 100000000}\n");
    const Result r = run("render " + cfg.string() + " --resolution 8x8 --out " + (dir_ / "long_out").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(cfg.string() + ":2:25: frames.end: makes 100000001 frames"), std::string::npos) << r.output;
}

}  // namespace

// Non-UTF-8 bytes in a scene's file name or a config string failed after GL
// had started, "internal error: [json.exception.type_error.316] invalid UTF-8
// byte", exit 1, leaving empty statistics files. Refused at input now.
TEST_F(BadInput, TextThatIsNotUtf8IsRefusedWhereItIsGiven) {
    const std::string latin1 = (dir_ / "caf\xe9.glb").string();
    writeBytes(latin1, room_);
    expectRefused("--scene '" + latin1 + "'", {"--scene: '", "caf\\xe9.glb' is not UTF-8 text"});
    writeText(dir_ / "latin1.yaml", "scene: \"caf\xe9.glb\"\n");
    expectRefused((dir_ / "latin1.yaml").string(), {"latin1.yaml:1:8: scene: is not UTF-8 text (\"caf\\xe9.glb\")"});
}

// A camera key at 3e38 was refused as "target must differ from its position
// at t=1s" though the two differed: its curve overflowed. Positions are
// range-checked at their line.
TEST_F(BadInput, PositionsPastTheLimitAreRefusedAtTheirLine) {
    writeText(dir_ / "far.yaml", "scene: generated:relic_room\ncamera:\n  target: [0, 0, 0]\n  path:\n    keys:\n"
                                 "      - {time: 0, position: [0, 1, 3]}\n      - {time: 1, position: [3e38, 1, 3]}\n");
    expectRefused((dir_ / "far.yaml").string(), {"far.yaml:7:", "is too far from the origin: 3e38 on an axis"});
    writeText(dir_ / "far_light.yaml", "scene: generated:relic_room\nlights:\n  - {type: point, position: [0, -2e7, 0], "
                                       "intensity: 10}\n");
    expectRefused((dir_ / "far_light.yaml").string(), {"far_light.yaml:3:", "is too far from the origin: -2e7"});
}

// An environment that cannot be read stops the render before any output,
// naming the file and where it was given (the config's line, or --environment).
TEST_F(BadInput, EnvironmentsThatCannotBeRead) {
    const std::string room = (dir_ / "room.glb").string();
    expectRefused("--scene " + room + " --environment " + (dir_ / "missing.hdr").string(),
                  {"--environment: environment image not found: " + (dir_ / "missing.hdr").string()});
    writeText(dir_ / "not_an_image.exr", "this is not an image");
    expectRefused("--scene " + room + " --environment " + (dir_ / "not_an_image.exr").string(),
                  {"not_an_image.exr", "not a readable image"});
    writeText(dir_ / "env.yaml", "scene: room.glb\nenvironment:\n  file: nowhere/sky.exr\n  intensity: 2\n");
    expectRefused((dir_ / "env.yaml").string(), {"env.yaml:3:9: environment image not found"});
    expectRefused("--scene " + room + " --background environment", {"--background: background environment needs"});
}
