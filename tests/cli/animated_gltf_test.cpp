// A glTF file whose animation morphs its mesh, written by the tests' own glTF
// writer and rendered by the binary: the frames follow the morph, `--animation`
// picks which of the file's animations plays, and inspect lists what moves.
#include "gltf_test_files.h"
#include "process_util.h"

namespace {

using namespace vpltest;
using gltftest::Json;
using gltftest::Mini;

// A panel (two triangles facing +Z) with one morph target that lifts its top
// edge toward the camera. Animation 0 drives the target's weight from 0 to 1
// over 1/24 s (so frame 1 is fully morphed at 24 fps); animation 1 holds the
// node where it is.
fs::path writeMorphingPanel(const fs::path& dir) {
    Mini m;
    const int pos = m.addPositions({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}});
    const int normal = m.addPositions({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    const int idx = m.addIndices({0, 1, 2, 0, 2, 3});
    Json& prim = m.addPrimitive({{"POSITION", pos}, {"NORMAL", normal}}, idx);
    prim["targets"] = {{{"POSITION", m.addPositions({{0, 0, 0}, {0, 0, 0}, {0, -0.5f, 1.2f}, {0, -0.5f, 1.2f}})}}};
    const std::vector<float> times = {0.f, 1.f / 24.f}, weights = {0.f, 1.f};
    const std::vector<glm::vec3> still = {{0, 0, 0}, {0, 0, 0}};
    const int t = m.addAccessor(times.data(), 8, 5126, 2, "SCALAR");
    const int w = m.addAccessor(weights.data(), 8, 5126, 2, "SCALAR");
    const int s = m.addPositions(still);
    m.doc["animations"] = {
        {{"name", "Fold"},
         {"samplers", {{{"input", t}, {"output", w}}}},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}},
        {{"name", "Hold"},
         {"samplers", {{{"input", t}, {"output", s}}}},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}}}};
    return m.writeGltf(dir, "panel");
}

}  // namespace

TEST(AnimatedGltf, TheFramesFollowTheMorphAndTheChosenAnimation) {
    const fs::path dir = freshTempDir("animated_gltf");
    const std::string scene = writeMorphingPanel(dir).string();
    const Result inspect = run("inspect " + scene);
    ASSERT_EQ(inspect.code, 0) << inspect.output;
    EXPECT_NE(inspect.output.find("'Fold': 1 channel(s) (1 of morph weights)"), std::string::npos) << inspect.output;
    EXPECT_NE(inspect.output.find("morph targets: 1 primitive(s)"), std::string::npos) << inspect.output;
    EXPECT_NE(inspect.output.find("warnings: 0"), std::string::npos) << inspect.output;
    const std::string quick = " --frames 2 --resolution 32x32 --mode direct --exposure 0 --out ";
    for (const char* choice : {"all", "0", "Fold", "1"}) {
        const fs::path out = dir / (std::string("out_") + choice);
        const Result r = run("render " + scene + " --animation " + choice + quick + out.string());
        ASSERT_EQ(r.code, 0) << choice << "\n" << r.output;
        const bool moves = std::string(choice) != "1";
        EXPECT_EQ(slurp(out / "frame_0000.png") != slurp(out / "frame_0001.png"), moves)
            << "--animation " << choice << (moves ? ": the panel should fold" : ": the held animation moves nothing");
        EXPECT_NE(slurp(out / "run.json").find("\"animation\": \"" + std::string(choice) + "\""), std::string::npos);
    }
    EXPECT_EQ(slurp(dir / "out_all" / "frame_0001.png"), slurp(dir / "out_Fold" / "frame_0001.png"));
    const Result bad = run("render " + scene + " --animation Walk" + quick + (dir / "bad").string());
    EXPECT_EQ(bad.code, 2) << bad.output;
    EXPECT_NE(bad.output.find("no animation named 'Walk'; the scene has 0 'Fold', 1 'Hold'"), std::string::npos)
        << bad.output;
    EXPECT_FALSE(fs::exists(dir / "bad" / "frame_0000.png"));
}
