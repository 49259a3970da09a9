// The glTF loader against broken files, one defect each, built in a temp dir
// or derived from the project's own scenes: the InputError names the file
// and the JSON path, and nothing is allocated for absurd declared sizes.
#include "gltf_test_files.h"
#include "test_util.h"

#include <sys/resource.h>

#include <stb/stb_image_write.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace gltftest;

namespace {

// ---------------------------------------------------------------------------
// Broken files

TEST(GltfLoaderErrors, TruncatedGlb) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    auto bytes = readBytes(dir + "/cornell_box/CornellBox.glb");
    for (std::size_t keep : {bytes.size() / 2, std::size_t(30), std::size_t(8)}) {
        std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep));
        writeBytes(tmp / "cut.glb", cut);
        EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "cut.glb").string()), "", "truncated");
    }
    // A chunk that claims more than the file holds, with a consistent header length.
    Glb g = Glb::parse(bytes);
    auto whole = g.bytes();
    std::uint32_t jsonLen = u32(&whole[12]);
    std::size_t binHeader = 20 + jsonLen;
    std::uint32_t huge = 0x7FFFFFF0u;
    std::memcpy(&whole[binHeader], &huge, 4);
    writeBytes(tmp / "chunk.glb", whole);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "chunk.glb").string()), "", "BIN chunk declares");
}

TEST(GltfLoaderErrors, BadMagicAndVersion) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    auto bytes = readBytes(dir + "/cornell_box/CornellBox.glb");
    auto bad = bytes;
    bad[0] = 'x';
    writeBytes(tmp / "magic.glb", bad);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "magic.glb").string()), "", "bad magic");
    auto v1 = bytes;
    v1[4] = 1;
    writeBytes(tmp / "v1.glb", v1);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "v1.glb").string()), "", "version 1");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(std::vector<std::uint8_t>{1, 2, 3}, "mem"), "", "truncated");
}

TEST(GltfLoaderErrors, JsonSyntaxErrorHasLineAndColumn) {
    auto tmp = vpltest::freshTempDir("gltf");
    writeText(tmp / "broken.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ {\"mesh\": 0 ]\n}\n");
    auto err = errorOf([&] { vpl::loadGltfFile((tmp / "broken.gltf").string()); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->where().line, 3) << err->what();
    EXPECT_GT(err->where().column, 1) << err->what();
    EXPECT_NE(std::string(err->what()).find("JSON syntax error"), std::string::npos) << err->what();
    EXPECT_NE(err->where().file.find("broken.gltf"), std::string::npos);
}

TEST(GltfLoaderErrors, AccessorBeyondItsBufferView) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    m.doc["accessors"][0]["byteOffset"] = 1000000;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "accessors[0]", "exceed");
    // byteOffset + stride * (count - 1) + element size, one byte too many.
    Mini s = Mini::triangle();
    s.doc["accessors"][0]["byteOffset"] = 4;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(s.writeGltf(tmp).string()), "accessors[0]", "exceed");
    // A bufferView past the end of its buffer.
    Mini v = Mini::triangle();
    v.doc["bufferViews"][0]["byteLength"] = 4096;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(v.writeGltf(tmp).string()), "bufferViews[0]", "exceeds");
}

// The process's peak resident memory so far.
std::size_t peakRssBytes() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return std::size_t(u.ru_maxrss) * 1024;  // KiB on Linux
}

TEST(GltfLoaderErrors, HugeDeclaredCountsFailBeforeAllocating) {
    auto tmp = vpltest::freshTempDir("gltf");
    const std::size_t rssBefore = peakRssBytes();
    Mini m = Mini::triangle();
    m.doc["accessors"][0]["count"] = 1ull << 31;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "accessors[0]", "exceed");
    // Without a bufferView an accessor is zeros: the declared count alone is refused.
    Mini z = Mini::triangle();
    z.doc["accessors"][0].erase("bufferView");
    z.doc["accessors"][0]["count"] = 1ull << 31;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(z.writeGltf(tmp).string()), "accessors[0]", "no bufferView");
    // A GLB buffer declaring 4 GB.
    Mini g = Mini::triangle();
    auto bytes = g.glb();
    Glb parsed = Glb::parse(bytes);
    parsed.json["buffers"][0]["byteLength"] = 4000000000ull;
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(parsed.bytes(), "mem.glb"), "buffers[0].byteLength", "BIN chunk");
    // An external buffer declaring more than its file holds.
    Mini e = Mini::triangle();
    auto path = e.writeGltf(tmp);
    Json doc = Json::parse(std::ifstream(path));
    doc["buffers"][0]["byteLength"] = 1ull << 40;
    writeText(path, doc.dump());
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(path.string()), "buffers[0].byteLength", "has");
    // Nothing was allocated or touched at the declared sizes (each would be gigabytes).
    EXPECT_LT(peakRssBytes() - rssBefore, std::size_t(64) << 20);
}

TEST(GltfLoaderErrors, IndexOutOfRange) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m;
    int pos = m.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    int idx = m.addIndices({0, 1, 7});
    m.addPrimitive({{"POSITION", pos}}, idx);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "meshes[0].primitives[0].indices",
                       "index 7");
    // Index count not a multiple of 3 for TRIANGLES.
    Mini c;
    pos = c.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    idx = c.addIndices({0, 1, 2, 0});
    c.addPrimitive({{"POSITION", pos}}, idx);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(c.writeGltf(tmp).string()), "meshes[0].primitives[0].indices",
                       "multiple of 3");
    // An index accessor index beyond the accessors array.
    Mini r = Mini::triangle();
    r.doc["meshes"][0]["primitives"][0]["indices"] = 42;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(r.writeGltf(tmp).string()), "meshes[0].primitives[0].indices",
                       "out of range");
}

TEST(GltfLoaderErrors, WrongAttributeTypesAndCounts) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m;
    std::vector<std::uint16_t> shorts = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int pos = m.addAccessor(shorts.data(), shorts.size() * 2, 5123, 3, "VEC3");
    m.addPrimitive({{"POSITION", pos}});
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "meshes[0].primitives[0].attributes.POSITION",
                       "UNSIGNED_SHORT");
    Mini c;
    pos = c.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    int nrm = c.addPositions({{0, 0, 1}, {0, 0, 1}});
    c.addPrimitive({{"POSITION", pos}, {"NORMAL", nrm}});
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(c.writeGltf(tmp).string()), "meshes[0].primitives[0].attributes.NORMAL",
                       "2 elements");
}

TEST(GltfLoaderErrors, NonFinitePositionsAreRejected) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m;
    int pos = m.addPositions({{0, 0, 0}, {1, std::numeric_limits<float>::quiet_NaN(), 0}, {0, 1, 0}});
    m.addPrimitive({{"POSITION", pos}});
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "accessors[0]", "vertex 1");
}

TEST(GltfLoaderErrors, CorruptDracoBuffer) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    Glb g = Glb::parse(readBytes(dir + "/draco_box/Box_Draco.glb"));
    int view = g.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
    std::size_t off = g.json["bufferViews"][std::size_t(view)].value("byteOffset", 0);
    std::size_t len = g.json["bufferViews"][std::size_t(view)]["byteLength"];
    // Overwrite the whole Draco payload, header included.
    for (std::size_t i = 0; i < len; ++i) g.bin[off + i] = std::uint8_t(0xA5 ^ i);
    writeBytes(tmp / "corrupt.glb", g.bytes());
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "corrupt.glb").string()),
                       "meshes[0].primitives[0].extensions.KHR_draco_mesh_compression", "Draco");

    // Garbage after an intact header: it must be refused or load with valid
    // indices, never crash. Several seeds, since what Draco makes of it varies.
    Glb b = Glb::parse(readBytes(dir + "/stanford_bunny/bunny_npm_draco.glb"));
    int bview = b.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
    std::size_t boff = b.json["bufferViews"][std::size_t(bview)].value("byteOffset", 0);
    std::size_t blen = b.json["bufferViews"][std::size_t(bview)]["byteLength"];
    for (std::uint32_t seed = 1; seed <= 8; ++seed) {
        Glb c = b;
        std::uint32_t x = seed * 2654435761u;
        for (std::size_t i = 16 + seed * 7; i < blen; i += 1 + (x >> 29)) {
            x = x * 1664525u + 1013904223u;
            c.bin[boff + i] = std::uint8_t(x >> 24);
        }
        writeBytes(tmp / "garbled.glb", c.bytes());
        try {
            vpl::Scene s = vpl::loadGltfFile((tmp / "garbled.glb").string());
            expectSaneScene(s, "garbled seed " + std::to_string(seed));
        } catch (const vpl::InputError& e) {
            EXPECT_NE(e.where().jsonPath.find("KHR_draco_mesh_compression"), std::string::npos) << e.what();
        }
    }
}

TEST(GltfLoaderErrors, DracoAttributeIdNotInBitstream) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    Glb g = Glb::parse(readBytes(dir + "/draco_box/Box_Draco.glb"));
    g.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["POSITION"] = 57;
    writeBytes(tmp / "badid.glb", g.bytes());
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "badid.glb").string()),
                       "meshes[0].primitives[0].extensions.KHR_draco_mesh_compression.attributes.POSITION", "57");
}

TEST(GltfLoaderErrors, MissingBufferFile) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    fs::copy_file(dir + "/animated_cube/03_animated_cube.gltf", tmp / "cube.gltf");
    auto err = errorOf([&] { vpl::loadGltfFile((tmp / "cube.gltf").string()); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->where().jsonPath, "buffers[0].uri");
    EXPECT_NE(std::string(err->what()).find("03_animated_cube.bin"), std::string::npos) << err->what();
    EXPECT_NE(err->where().file.find("cube.gltf"), std::string::npos);
}

TEST(GltfLoaderErrors, MissingTextureFile) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    fs::copy_file(dir + "/lights_sphere/sphere_lights.gltf", tmp / "sphere_lights.gltf");
    fs::copy_file(dir + "/lights_sphere/sphere_buffer0.bin", tmp / "sphere_buffer0.bin");
    fs::copy_file(dir + "/lights_sphere/sphere_Texture1_BaseColor.png", tmp / "sphere_Texture1_BaseColor.png");
    auto err = errorOf([&] { vpl::loadGltfFile((tmp / "sphere_lights.gltf").string()); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->where().jsonPath, "images[0].uri");
    EXPECT_NE(std::string(err->what()).find("sphere_Texture0_Normal.png"), std::string::npos) << err->what();
}

TEST(GltfLoaderErrors, UndecodableTexture) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    fs::copy_file(dir + "/lights_sphere/sphere_lights.gltf", tmp / "sphere_lights.gltf");
    fs::copy_file(dir + "/lights_sphere/sphere_buffer0.bin", tmp / "sphere_buffer0.bin");
    fs::copy_file(dir + "/lights_sphere/sphere_Texture1_BaseColor.png", tmp / "sphere_Texture1_BaseColor.png");
    writeText(tmp / "sphere_Texture0_Normal.png", "this is not a PNG");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "sphere_lights.gltf").string()), "images[0]", "cannot decode");
}

TEST(GltfLoaderErrors, UnknownRequiredExtension) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    m.doc["extensionsUsed"] = {"KHR_materials_unlit", "VENDOR_teleport"};
    m.doc["extensionsRequired"] = {"KHR_materials_unlit", "VENDOR_teleport"};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "extensionsRequired[1]", "VENDOR_teleport");
    // Merely used, it is ignored.
    m.doc["extensionsRequired"] = {"KHR_materials_unlit"};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    EXPECT_EQ(s.extensionsUsed.size(), 2u);
    EXPECT_EQ(s.extensionsRequired, std::vector<std::string>{"KHR_materials_unlit"});
}

TEST(GltfLoaderErrors, NodeCyclesAndBadReferences) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini cyc = Mini::triangle();
    cyc.doc["nodes"] = {{{"mesh", 0}, {"children", {1}}}, {{"children", {2}}}, {{"children", {1}}}};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(cyc.writeGltf(tmp).string()), "nodes[", "parent");
    Mini loop = Mini::triangle();
    loop.doc["nodes"] = {{{"mesh", 0}}, {{"children", {2}}}, {{"children", {1}}}};
    loop.doc["scenes"] = {{{"nodes", {0}}}};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(loop.writeGltf(tmp).string()), "nodes[", "cycle");
    Mini self = Mini::triangle();
    self.doc["nodes"][0]["children"] = {0};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(self.writeGltf(tmp).string()), "nodes[0].children[0]", "itself");
    Mini range = Mini::triangle();
    range.doc["nodes"][0]["children"] = {5};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(range.writeGltf(tmp).string()), "nodes[0].children[0]", "below");
    Mini mesh = Mini::triangle();
    mesh.doc["nodes"][0]["mesh"] = 3;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(mesh.writeGltf(tmp).string()), "nodes[0].mesh", "out of range");
    Mini scene = Mini::triangle();
    scene.doc["scenes"][0]["nodes"] = {9};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(scene.writeGltf(tmp).string()), "scenes[0].nodes[0]", "below");
}



TEST(GltfLoaderErrors, GeneratedScenesLoad) {
    // The baseline every derived defect starts from.
    EXPECT_GT(vpl::loadGlbFromMemory(relicRoom(), "relic_room.glb").triangleCount(), 100u);
    EXPECT_EQ(vpl::loadGlbFromMemory(plainBox(), "box.glb").triangleCount(), 12u);
}

// Cut anywhere: the header's length no longer matches, and with the length
// patched to the cut the chunk that runs past the end is named instead.
TEST(GltfLoaderErrors, GeneratedGlbTruncatedAnywhere) {
    const auto& whole = relicRoom();
    const std::size_t jsonEnd = 20 + u32(&whole[12]);
    const std::vector<std::size_t> cuts = {0, 3, 4, 11, 12, 16, 19, 20, 21, 100, jsonEnd - 1, jsonEnd, jsonEnd + 4,
                                           jsonEnd + 8, jsonEnd + 9, whole.size() / 2, whole.size() - 4,
                                           whole.size() - 1};
    for (std::size_t keep : cuts) {
        SCOPED_TRACE("cut at " + std::to_string(keep) + " of " + std::to_string(whole.size()));
        std::vector<std::uint8_t> cut(whole.begin(), whole.begin() + std::ptrdiff_t(keep));
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(cut, "cut.glb"), "", "truncated");
        if (keep < 12) continue;
        std::uint32_t length = std::uint32_t(keep);
        std::memcpy(&cut[8], &length, 4);
        auto err = errorOf([&] { vpl::loadGlbFromMemory(cut, "cut.glb"); });
        ASSERT_TRUE(err);
        EXPECT_EQ(err->where().file, "cut.glb");
        const std::string what = err->what();
        // A cut exactly after the JSON chunk leaves a valid GLB without BIN chunk.
        if (keep == jsonEnd) {
            EXPECT_EQ(err->where().jsonPath, "buffers[0]") << what;
        }
        else EXPECT_NE(what.find("GLB"), std::string::npos) << what;
    }
    // The file form names the file.
    auto tmp = vpltest::freshTempDir("gltf");
    writeBytes(tmp / "cut.glb", std::vector<std::uint8_t>(whole.begin(), whole.begin() + 100));
    auto err = errorOf([&] { vpl::loadGltfFile((tmp / "cut.glb").string()); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->where().file, (tmp / "cut.glb").string());
}

TEST(GltfLoaderErrors, GeneratedGlbBadHeaderAndChunks) {
    const auto& whole = relicRoom();
    const std::size_t jsonEnd = 20 + u32(&whole[12]);
    auto patched = [&](std::size_t at, std::uint32_t v) {
        auto b = whole;
        std::memcpy(&b[at], &v, 4);
        return b;
    };
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(0, 0x46546C68), "m.glb"), "", "bad magic");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(4, 3), "m.glb"), "", "version 3");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(8, std::uint32_t(whole.size() + 4)), "m.glb"), "", "truncated");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(8, std::uint32_t(whole.size() - 4)), "m.glb"), "",
                       "length mismatch");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(12, 0), "m.glb"), "", "empty");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(16, 0x004E4942), "m.glb"), "", "first GLB chunk is not JSON");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(jsonEnd + 4, 0x4E4F534A), "m.glb"), "", "not BIN");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(patched(jsonEnd, 0xFFFFFFF0u), "m.glb"), "", "BIN chunk declares");
    // A .glb file that is not a GLB at all, and GLB bytes read as a .gltf.
    auto tmp = vpltest::freshTempDir("gltf");
    writeText(tmp / "text.glb", "{\"asset\": {\"version\": \"2.0\"}}");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "text.glb").string()), "", "bad magic");
    EXPECT_INPUT_ERROR(vpl::loadGltfFromMemory({}, "empty.gltf"), "", "empty");
    // Bytes that do not open a JSON object are not a glTF, said without quoting them.
    std::vector<std::uint8_t> binary = {'V', 'D', 'B', 0x00, 0xFF, 0x10, 0x80, 0x7F};
    EXPECT_INPUT_ERROR(vpl::loadGltfFromMemory(binary, "binary.gltf"), "", "not a glTF file (.gltf JSON or .glb)");
    auto err = errorOf([&] { vpl::loadGltfFromMemory(binary, "binary.gltf"); });
    ASSERT_TRUE(err);
    EXPECT_EQ(std::string(err->what()).find("VDB"), std::string::npos) << err->what();
    // A JSON syntax error gives its line and column, not the bytes nlohmann last read.
    const std::string garbled = "{\"asset\": \x01\x02SECRET}";
    err = errorOf([&] { vpl::loadGltfFromMemory({garbled.begin(), garbled.end()}, "garbled.gltf"); });
    ASSERT_TRUE(err);
    EXPECT_NE(std::string(err->what()).find("JSON syntax error"), std::string::npos) << err->what();
    EXPECT_EQ(std::string(err->what()).find("last read"), std::string::npos) << err->what();
    EXPECT_EQ(std::string(err->what()).find("SECRET"), std::string::npos) << err->what();
}

// The GLB JSON chunk is reported with the line and column inside the chunk.
TEST(GltfLoaderErrors, GeneratedGlbJsonSyntaxErrorHasLineAndColumn) {
    Glb g = Glb::parse(relicRoom());
    std::string text = g.json.dump(1);
    // Break line 3: an unquoted word where a key belongs.
    std::size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
    text.insert(line3 + 1, "oops ");
    auto err = errorOf([&] { vpl::loadGlbFromMemory(glbWithJsonText(text, g.bin), "syntax.glb"); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->where().file, "syntax.glb");
    EXPECT_EQ(err->where().line, 3) << err->what();
    EXPECT_EQ(err->where().column, 2) << err->what();
    EXPECT_NE(std::string(err->what()).find("JSON syntax error in the GLB JSON chunk"), std::string::npos) << err->what();
    // Unterminated: the error sits at the end of the text.
    std::string open = g.json.dump();
    open.pop_back();
    err = errorOf([&] { vpl::loadGlbFromMemory(glbWithJsonText(open, g.bin), "open.glb"); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->where().line, 1);
    EXPECT_GT(err->where().column, int(open.size()) - 4) << err->what();
    // A number no double can hold is not a syntax error, but still bad input.
    std::string huge = g.json.dump();
    huge.insert(huge.size() - 1, ",\"extras\":1e400");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(glbWithJsonText(huge, g.bin), "huge.glb"), "", "1e400");
}

// Every index into another array, out of range in a scene that is otherwise whole.
TEST(GltfLoaderErrors, GeneratedGlbIndicesOutOfRange) {
    const std::string draco = "meshes[0].primitives[0].extensions.KHR_draco_mesh_compression";
    const std::vector<std::tuple<std::function<void(Json&)>, std::string, std::string>> cases = {
        {[](Json& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 999; },
         "meshes[0].primitives[0].attributes.POSITION", "accessor index below"},
        {[](Json& j) { j["meshes"][0]["primitives"][0]["indices"] = 999; }, "meshes[0].primitives[0].indices",
         "out of range"},
        {[](Json& j) { j["meshes"][0]["primitives"][0]["material"] = 999; }, "meshes[0].primitives[0].material",
         "out of range"},
        {[](Json& j) { j["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 999; },
         draco + ".bufferView", "out of range"},
        {[](Json& j) { j["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["POSITION"] = -1; },
         draco + ".attributes.POSITION", "Draco attribute id"},
        {[](Json& j) { j["bufferViews"][0]["buffer"] = 1; }, "bufferViews[0].buffer", "out of range"},
        {[](Json& j) { j["bufferViews"][0]["byteLength"] = 1u << 30; }, "bufferViews[0]", "exceeds"},
        {[](Json& j) { j["bufferViews"][0]["byteOffset"] = 4294967295u; }, "bufferViews[0]", "exceeds"},
        {[](Json& j) { j["accessors"][0]["bufferView"] = 999; }, "accessors[0].bufferView", "out of range"},
        {[](Json& j) { j["accessors"][0]["componentType"] = 5124; }, "accessors[0].componentType", "unknown"},
        {[](Json& j) { j["accessors"][0]["type"] = "VEC5"; }, "accessors[0].type", "VEC5"},
        {[](Json& j) { j["accessors"][0]["count"] = -3; }, "accessors[0].count", "non-negative integer"},
        {[](Json& j) { j["nodes"][0]["mesh"] = 999; }, "nodes[0].mesh", "out of range"},
        {[](Json& j) { j["nodes"][0]["children"] = {999}; }, "nodes[0].children[0]", "below"},
        {[](Json& j) { j["scenes"][0]["nodes"] = {999}; }, "scenes[0].nodes[0]", "below"},
        {[](Json& j) { j["scene"] = 3; }, "scene", "out of range"},
        {[](Json& j) { j["meshes"][0]["primitives"] = Json::array(); }, "meshes[0].primitives", "non-empty"},
        {[](Json& j) { j["asset"]["version"] = "1.0"; }, "asset.version", "not supported"},
        {[](Json& j) { j.erase("asset"); }, "asset", "required"},
    };
    const Glb base = Glb::parse(relicRoom());
    for (const auto& [edit, path, message] : cases) {
        SCOPED_TRACE(path);
        Glb g = base;
        edit(g.json);
        auto err = errorOf([&] { vpl::loadGlbFromMemory(g.bytes(), "range.glb"); });
        ASSERT_TRUE(err);
        EXPECT_EQ(err->where().jsonPath, path) << err->what();
        EXPECT_NE(std::string(err->what()).find(message), std::string::npos) << err->what();
        EXPECT_EQ(err->where().file, "range.glb");
    }
}

// Plain accessors: an index past the vertex count, an accessor past its view,
// an index accessor of floats.
TEST(GltfLoaderErrors, PlainGlbAccessorsAndIndicesOutOfRange) {
    const Glb base = Glb::parse(plainBox());
    const int indices = base.json["meshes"][0]["primitives"][0]["indices"];
    const int position = base.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    {
        Glb g = base;
        const std::size_t view = g.json["accessors"][std::size_t(indices)]["bufferView"];
        const std::size_t off = g.json["bufferViews"][view].value("byteOffset", 0);
        std::uint32_t big = 24;  // the box has 24 vertices: one past the end
        std::memcpy(&g.bin[off + 4 * 5], &big, 4);
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "idx.glb"), "meshes[0].primitives[0].indices",
                           "index 24 at position 5");
    }
    {
        Glb g = base;
        g.json["accessors"][std::size_t(position)]["byteOffset"] = 12;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "acc.glb"), "accessors[" + std::to_string(position) + "]",
                           "exceed");
    }
    {
        Glb g = base;
        g.json["accessors"][std::size_t(indices)]["componentType"] = 5126;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "float.glb"), "meshes[0].primitives[0].indices",
                           "expected SCALAR of UNSIGNED_BYTE");
    }
    {
        Glb g = base;
        g.json["accessors"][std::size_t(position)]["count"] = 23;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "count.glb"), "meshes[0].primitives[0].attributes.NORMAL",
                           "24 elements but POSITION has 23");
    }
    {
        Glb g = base;
        g.json["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 4;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "light.glb"), "nodes[1].extensions.KHR_lights_punctual.light",
                           "out of range");
    }
}

// Draco payloads overwritten, garbled after their header, or cut short: each
// is refused at its primitive's Draco path or loads whole; never a crash.
TEST(GltfLoaderErrors, GeneratedGlbCorruptDraco) {
    const Glb base = Glb::parse(relicRoom());
    const Json& meshes = base.json["meshes"];
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const std::string path = "meshes[" + std::to_string(m) + "].primitives[0].extensions.KHR_draco_mesh_compression";
        SCOPED_TRACE(path);
        const std::size_t view = meshes[m]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
        const std::size_t off = base.json["bufferViews"][view].value("byteOffset", 0);
        const std::size_t len = base.json["bufferViews"][view]["byteLength"];
        Glb wiped = base;
        for (std::size_t i = 0; i < len; ++i) wiped.bin[off + i] = std::uint8_t(0xA5 ^ i);
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(wiped.bytes(), "wiped.glb"), path, "Draco");
        Glb cut = base;
        cut.json["bufferViews"][view]["byteLength"] = len / 2;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(cut.bytes(), "cut.glb"), path, "Draco");
        for (std::uint32_t seed = 1; seed <= 4; ++seed) {
            Glb g = base;
            std::uint32_t x = seed * 2654435761u + std::uint32_t(m);
            for (std::size_t i = 12 + seed; i < len; i += 1 + (x >> 28)) {
                x = x * 1664525u + 1013904223u;
                g.bin[off + i] = std::uint8_t(x >> 24);
            }
            try {
                expectSaneScene(vpl::loadGlbFromMemory(g.bytes(), "garbled.glb"), "garbled");
            } catch (const vpl::InputError& e) {
                EXPECT_EQ(e.where().jsonPath.rfind(path, 0), 0u) << e.what();
            }
        }
    }
}

// Counts claiming billions: refused from the JSON alone, without allocating.
TEST(GltfLoaderErrors, GeneratedGlbAbsurdCountsAllocateNothing) {
    const std::size_t rssBefore = peakRssBytes();
    const Glb draco = Glb::parse(relicRoom());
    const int position = draco.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    const int indices = draco.json["meshes"][0]["primitives"][0]["indices"];
    const std::string dracoPath = "meshes[0].primitives[0].extensions.KHR_draco_mesh_compression";
    {
        Glb g = draco;
        g.json["accessors"][std::size_t(position)]["count"] = 4000000000ull;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "verts.glb"), dracoPath + ".attributes.POSITION",
                           "4000000000");
    }
    {
        Glb g = draco;
        g.json["accessors"][std::size_t(indices)]["count"] = 3000000000ull;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "faces.glb"), dracoPath, "3000000000");
    }
    {
        Glb g = draco;
        g.json["accessors"][std::size_t(position)]["count"] = 1ull << 62;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "huge.glb"), dracoPath + ".attributes.POSITION", "Draco");
    }
    {
        Glb g = draco;
        g.json["buffers"][0]["byteLength"] = 4000000000ull;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "buffer.glb"), "buffers[0].byteLength", "BIN chunk");
    }
    const Glb plain = Glb::parse(plainBox());
    const int plainPosition = plain.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    {
        Glb g = plain;
        g.json["accessors"][std::size_t(plainPosition)]["count"] = 3000000000ull;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "plain.glb"), "accessors[", "exceed");
    }
    {
        // Without a bufferView an accessor is zeros: a huge count is refused outright.
        Glb g = plain;
        g.json["accessors"][std::size_t(plainPosition)].erase("bufferView");
        g.json["accessors"][std::size_t(plainPosition)]["count"] = 3000000000ull;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "zeros.glb"), "accessors[", "no bufferView");
    }
    {
        Glb g = plain;
        g.json["accessors"][std::size_t(plainPosition)]["sparse"] = {
            {"count", 3000000000ull}, {"indices", {{"bufferView", 0}, {"componentType", 5125}}},
            {"values", {{"bufferView", 0}}}};
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "sparse.glb"), "accessors[", "too large");
    }
    EXPECT_LT(peakRssBytes() - rssBefore, std::size_t(64) << 20);
}

TEST(GltfLoaderErrors, GeneratedGlbUnsupportedRequiredExtension) {
    Glb g = Glb::parse(relicRoom());
    g.json["extensionsUsed"].push_back("KHR_texture_basisu");
    g.json["extensionsRequired"].push_back("KHR_texture_basisu");
    const std::string at = "extensionsRequired[" + std::to_string(g.json["extensionsRequired"].size() - 1) + "]";
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "ext.glb"), at, "'KHR_texture_basisu' is not supported");
    // Draco itself is required by the generated scenes and supported.
    EXPECT_EQ(Glb::parse(relicRoom()).json["extensionsRequired"], Json::array({"KHR_draco_mesh_compression"}));
}

// Numbers the scene stores as 32-bit floats must fit one: a double such as
// 1e39 has no float value (converting it is undefined behaviour).
TEST(GltfLoaderErrors, NumbersBeyondFloatRange) {
    {
        Glb g = Glb::parse(plainBox());
        g.json["nodes"][0]["translation"] = {1e39, 0, 0};
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "far.glb"), "nodes[0].translation", "float range");
    }
    {
        Glb g = Glb::parse(plainBox());
        g.json["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = -1e300;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "bright.glb"),
                           "extensions.KHR_lights_punctual.lights[0].intensity", "float range");
    }
    {
        Glb g = Glb::parse(relicRoom());
        g.json["cameras"][0]["perspective"]["aspectRatio"] = 3.5e38;
        EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "aspect.glb"), "cameras[0].perspective.aspectRatio",
                           "float range");
    }
    // The largest float itself is fine where the loader accepts any value.
    Glb ok = Glb::parse(plainBox());
    ok.json["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = 3.4028234e38;
    EXPECT_EQ(vpl::loadGlbFromMemory(ok.bytes(), "max.glb").lights.size(), 1u);
}

// A sparse index of UINT32_MAX: read through floats it rounds to 2^32, which
// must come back as an out-of-range index, not as whatever the cast gives.
TEST(GltfLoaderErrors, SparseIndexAtUint32Max) {
    Mini m;
    int pos = m.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    std::vector<std::uint32_t> idx = {0, 1, 2};
    int ia = m.addAccessor(idx.data(), 12, 5125, 3, "SCALAR");
    std::vector<std::uint8_t> where = {2};
    std::uint32_t value = 0xFFFFFFFFu;
    int wv = m.addView(where.data(), 1);
    int vv = m.addView(&value, 4);
    m.doc["accessors"][std::size_t(ia)]["sparse"] = {{"count", 1},
                                                     {"indices", {{"bufferView", wv}, {"componentType", 5121}}},
                                                     {"values", {{"bufferView", vv}}}};
    m.addPrimitive({{"POSITION", pos}}, ia);
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(m.glb(), "sparse.glb"), "meshes[0].primitives[0].indices",
                       "index 4294967295 at position 2");
}

// Nesting deep enough to overflow a recursive walker is refused with the path to it.
TEST(GltfLoaderErrors, DeeplyNestedJsonIsRefused) {
    Glb g = Glb::parse(plainBox());
    std::string text = g.json.dump();
    text.pop_back();
    const int depth = 100000;
    text += ",\"extras\":" + std::string(depth, '[') + std::string(depth, ']') + "}";
    auto err = errorOf([&] { vpl::loadGlbFromMemory(glbWithJsonText(text, g.bin), "deep.glb"); });
    ASSERT_TRUE(err);
    EXPECT_EQ(err->where().jsonPath.rfind("extras[0][0][0]", 0), 0u) << err->where().jsonPath;
    EXPECT_NE(std::string(err->what()).find("nested deeper than"), std::string::npos) << err->what();
    // Modest nesting in extras is fine.
    Glb ok = Glb::parse(plainBox());
    Json nested = 1;
    for (int i = 0; i < 20; ++i) nested = Json::array({nested});
    ok.json["extras"] = {{"deep", nested}};
    EXPECT_EQ(vpl::loadGlbFromMemory(ok.bytes(), "nested.glb").triangleCount(), 12u);
}

// Missing and broken external files, named by the URI and the JSON path.
TEST(GltfLoaderErrors, MissingOrBrokenExternalFiles) {
    auto tmp = vpltest::freshTempDir("gltf");
    {
        Mini m = Mini::triangle();
        auto path = m.writeGltf(tmp, "nobin");
        fs::remove(tmp / "nobin.bin");
        auto err = errorOf([&] { vpl::loadGltfFile(path.string()); });
        ASSERT_TRUE(err);
        EXPECT_EQ(err->where().jsonPath, "buffers[0].uri");
        EXPECT_EQ(err->where().file, path.string());
        EXPECT_NE(std::string(err->what()).find("'nobin.bin' not found"), std::string::npos) << err->what();
    }
    {
        // A buffer file shorter than its byteLength.
        Mini m = Mini::triangle();
        auto path = m.writeGltf(tmp, "short");
        std::vector<std::uint8_t> bin = readBytes(tmp / "short.bin");
        ASSERT_GT(bin.size(), 4u);
        bin.erase(bin.end() - 4, bin.end());
        writeBytes(tmp / "short.bin", bin);
        EXPECT_INPUT_ERROR(vpl::loadGltfFile(path.string()), "buffers[0].byteLength", "short.bin");
    }
    {
        // A 9e9-byte buffer file whose size matches its byteLength (sparse: it
        // takes no disk) is refused by the cap, before a byte of it is read:
        // reading it was a std::bad_alloc.
        Mini m = Mini::triangle();
        auto path = m.writeGltf(tmp, "huge");
        const std::uint64_t huge = 9000000000ull;
        m.doc["buffers"][0]["byteLength"] = huge;
        writeText(path, m.doc.dump(1));
        fs::resize_file(tmp / "huge.bin", huge);
        EXPECT_INPUT_ERROR(vpl::loadGltfFile(path.string()), "buffers[0].byteLength",
                           "is 9000000000 bytes, past what a scene's buffers may hold: 2147483648 bytes (2 GiB) in all");
        fs::remove(tmp / "huge.bin");
        // The cap is on all buffers together: two of 1.5 GiB (sparse files again).
        Mini two = Mini::triangle();
        for (const char* name : {"a.bin", "b.bin"}) {
            writeText(tmp / name, "");
            fs::resize_file(tmp / name, 3ull << 29);
        }
        two.doc["buffers"] = Json::array({{{"byteLength", 3ull << 29}, {"uri", "a.bin"}},
                                          {{"byteLength", 3ull << 29}, {"uri", "b.bin"}}});
        writeText(tmp / "two.gltf", two.doc.dump(1));
        EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "two.gltf").string()), "buffers[1].byteLength",
                           "and the buffers before it hold 1610612736");
        fs::remove(tmp / "a.bin");
        fs::remove(tmp / "b.bin");
    }
    auto textured = [&](const std::string& image) {
        Mini m = Mini::triangle();
        m.doc["meshes"][0]["primitives"][0]["material"] = 0;
        m.doc["images"] = {{{"uri", image}}};
        m.doc["textures"] = {{{"source", 0}}};
        m.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
        return m.writeGltf(tmp, "textured");
    };
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("missing.png").string()), "images[0].uri", "'missing.png' not found");
    writeText(tmp / "empty.png", "");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("empty.png").string()), "images[0].uri", "empty");
    writeText(tmp / "text.png", "not a PNG at all");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("text.png").string()), "images[0]", "cannot decode");
    // PNG headers alone (IHDR, no pixel data) claiming too many pixels: refused
    // before anything is allocated for them.
    auto pngHeader = [](std::uint32_t w, std::uint32_t h) {
        std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
        for (std::uint32_t v : {w, h})
            for (int i = 3; i >= 0; --i) b.push_back(std::uint8_t(v >> (8 * i)));
        b.insert(b.end(), {8, 6, 0, 0, 0, 0, 0, 0, 0});  // 8-bit RGBA, CRC not checked
        return b;
    };
    writeBytes(tmp / "wide.png", pngHeader(16385, 1));
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("wide.png").string()), "images[0]", "16385x1 is outside 1..16384");
    writeBytes(tmp / "big.png", pngHeader(16384, 16384));
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("big.png").string()), "images[0]",
                       "declares 16384x16384 pixels, more than its 33 bytes can hold");
    // The same for a JPEG: SOI and a baseline frame header (one 8-bit component), no scan.
    auto jpegHeader = [](std::uint16_t w, std::uint16_t h) {
        return std::vector<std::uint8_t>{0xFF, 0xD8, 0xFF, 0xC0, 0, 11, 8, std::uint8_t(h >> 8), std::uint8_t(h),
                                         std::uint8_t(w >> 8), std::uint8_t(w), 1, 1, 0x11, 0};
    };
    // Past stb_image's own limit (RGB: 18918 per side), which it reports as
    // "unknown image type": the loader reads the size from the header first.
    writeBytes(tmp / "vast.png", pngHeader(20000, 20000));
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("vast.png").string()), "images[0]",
                       "cannot decode 'vast.png': the PNG's 20000x20000 is outside 1..16384 pixels per side");
    writeBytes(tmp / "vast.jpg", jpegHeader(20000, 20));
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("vast.jpg").string()), "images[0]",
                       "the JPEG's 20000x20 is outside 1..16384 pixels per side");
    writeBytes(tmp / "big.jpg", jpegHeader(16384, 16384));
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("big.jpg").string()), "images[0]",
                       "the JPEG declares 16384x16384 pixels, more than its 15 bytes can hold");
    // ...while a real JPEG, flat grey so that it compresses as far as JPEG can, loads.
    {
        const int w = 512, h = 256;
        std::vector<std::uint8_t> grey(std::size_t(w * h * 3), 128), jpeg;
        auto append = [](void* ctx, void* data, int n) {
            auto* out = static_cast<std::vector<std::uint8_t>*>(ctx);
            out->insert(out->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + n);
        };
        ASSERT_NE(stbi_write_jpg_to_func(append, &jpeg, w, h, 3, grey.data(), 50), 0);
        writeBytes(tmp / "flat.jpg", jpeg);
        const vpl::Scene scene = vpl::loadGltfFile(textured("flat.jpg").string());
        ASSERT_EQ(scene.textures.size(), 1u);
        EXPECT_EQ(scene.textures[0].width, w);
        EXPECT_EQ(scene.textures[0].height, h);
        EXPECT_NEAR(scene.textures[0].rgba8[4 * (w * h / 2)], 128, 2);
    }
    // Formats stb_image could read but glTF does not allow are refused.
    // A 1x1 24-bit BMP: file header, BITMAPINFOHEADER, one padded row.
    std::vector<std::uint8_t> bmp = {'B', 'M'};
    for (std::uint32_t v : {58u, 0u, 54u, 40u, 1u, 1u}) putU32(bmp, v);
    bmp.insert(bmp.end(), {1, 0, 24, 0});  // planes, bits per pixel
    for (std::uint32_t v : {0u, 4u, 0u, 0u, 0u, 0u}) putU32(bmp, v);
    bmp.insert(bmp.end(), {0, 0, 255, 0});
    writeBytes(tmp / "one.bmp", bmp);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(textured("one.bmp").string()), "images[0]", "PNG or JPEG expected");
    // A data URI buffer whose payload does not match its byteLength.
    Mini d = Mini::triangle();
    d.finishBuffer("data:application/octet-stream;base64,AAAA");
    writeText(tmp / "datauri.gltf", d.doc.dump());
    EXPECT_INPUT_ERROR(vpl::loadGltfFile((tmp / "datauri.gltf").string()), "buffers[0].uri", "data URI holds 3 bytes");
}


}  // namespace
