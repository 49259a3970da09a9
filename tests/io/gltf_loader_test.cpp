// The glTF loader against (a) every shared third-party scene, whose counts the
// scenes README documents, and (b) broken files built in a temp dir, one defect
// each, checking that the InputError names the file and the JSON path.
#include "io/glb_writer.h"
#include "io/gltf_loader.h"
#include "io/scene_gen.h"
#include "pipeline/error.h"
#include "pipeline/procedural.h"
#include "test_util.h"

#include <sys/resource.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb/stb_image_write.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <tuple>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr float kPi = 3.14159265358979f;

std::vector<std::uint8_t> readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

void writeText(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// A PNG written by hand (one stored deflate block), so tests can make bit
// depths and channel counts that no encoder at hand writes: 16-bit grey here.
std::vector<std::uint8_t> pngGrey16(int w, int h, const std::vector<std::uint16_t>& pixels) {
    auto crc32 = [](const std::uint8_t* d, std::size_t n) {
        std::uint32_t c = 0xFFFFFFFFu;
        for (std::size_t i = 0; i < n; ++i) {
            c ^= d[i];
            for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
        }
        return ~c;
    };
    auto be32 = [](std::vector<std::uint8_t>& b, std::uint32_t v) {
        for (int i = 3; i >= 0; --i) b.push_back(std::uint8_t(v >> (8 * i)));
    };
    std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    auto chunk = [&](const char* type, const std::vector<std::uint8_t>& data) {
        be32(out, std::uint32_t(data.size()));
        std::vector<std::uint8_t> body(type, type + 4);
        body.insert(body.end(), data.begin(), data.end());
        out.insert(out.end(), body.begin(), body.end());
        be32(out, crc32(body.data(), body.size()));
    };
    std::vector<std::uint8_t> ihdr;
    be32(ihdr, std::uint32_t(w));
    be32(ihdr, std::uint32_t(h));
    ihdr.insert(ihdr.end(), {16, 0, 0, 0, 0});  // 16-bit, greyscale
    chunk("IHDR", ihdr);
    std::vector<std::uint8_t> raw;
    for (int y = 0; y < h; ++y) {
        raw.push_back(0);  // filter: none
        for (int x = 0; x < w; ++x) {
            std::uint16_t v = pixels[std::size_t(y * w + x)];
            raw.push_back(std::uint8_t(v >> 8));
            raw.push_back(std::uint8_t(v));
        }
    }
    std::vector<std::uint8_t> z = {0x78, 0x01, 0x01, std::uint8_t(raw.size()), std::uint8_t(raw.size() >> 8),
                                   std::uint8_t(~raw.size()), std::uint8_t(~raw.size() >> 8)};
    z.insert(z.end(), raw.begin(), raw.end());
    std::uint32_t a = 1, b = 0;
    for (std::uint8_t c : raw) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    be32(z, b << 16 | a);
    chunk("IDAT", z);
    chunk("IEND", {});
    return out;
}

std::uint32_t u32(const std::uint8_t* p) { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
void putU32(std::vector<std::uint8_t>& b, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t(v >> (8 * i)));
}

// A GLB split into its JSON and BIN chunk, and put back together.
struct Glb {
    Json json;
    std::vector<std::uint8_t> bin;

    static Glb parse(const std::vector<std::uint8_t>& b) {
        Glb g;
        std::uint32_t jsonLen = u32(&b[12]);
        g.json = Json::parse(b.begin() + 20, b.begin() + 20 + jsonLen);
        std::size_t off = 20 + jsonLen;
        if (off + 8 <= b.size()) g.bin.assign(b.begin() + std::ptrdiff_t(off + 8), b.begin() + std::ptrdiff_t(off + 8 + u32(&b[off])));
        return g;
    }
    std::vector<std::uint8_t> bytes() const {
        std::string text = json.dump();
        while (text.size() % 4) text += ' ';
        std::vector<std::uint8_t> b = bin;
        while (b.size() % 4) b.push_back(0);
        std::vector<std::uint8_t> out;
        putU32(out, 0x46546C67);
        putU32(out, 2);
        putU32(out, std::uint32_t(12 + 8 + text.size() + (b.empty() ? 0 : 8 + b.size())));
        putU32(out, std::uint32_t(text.size()));
        putU32(out, 0x4E4F534A);
        out.insert(out.end(), text.begin(), text.end());
        if (!b.empty()) {
            putU32(out, std::uint32_t(b.size()));
            putU32(out, 0x004E4942);
            out.insert(out.end(), b.begin(), b.end());
        }
        return out;
    }
};

// A tiny glTF built in code: one mesh of triangles in buffer 0.
struct Mini {
    Json doc;
    std::vector<std::uint8_t> bin;

    Mini() {
        doc = {{"asset", {{"version", "2.0"}}},
               {"scenes", {{{"nodes", {0}}}}},
               {"scene", 0},
               {"nodes", {{{"mesh", 0}}}},
               {"buffers", Json::array()},
               {"bufferViews", Json::array()},
               {"accessors", Json::array()},
               {"meshes", Json::array()}};
    }
    int addView(const void* data, std::size_t size) {
        while (bin.size() % 4) bin.push_back(0);
        std::size_t offset = bin.size();
        bin.insert(bin.end(), static_cast<const std::uint8_t*>(data), static_cast<const std::uint8_t*>(data) + size);
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
        return int(doc["bufferViews"].size() - 1);
    }
    int addAccessor(const void* data, std::size_t size, int componentType, std::size_t count, const char* type) {
        int view = addView(data, size);
        doc["accessors"].push_back({{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}});
        return int(doc["accessors"].size() - 1);
    }
    int addPositions(const std::vector<glm::vec3>& p) {
        return addAccessor(p.data(), p.size() * 12, 5126, p.size(), "VEC3");
    }
    int addIndices(const std::vector<std::uint16_t>& i) {
        return addAccessor(i.data(), i.size() * 2, 5123, i.size(), "SCALAR");
    }
    Json& addPrimitive(Json attributes, int indices = -1, int mode = 4) {
        if (doc["meshes"].empty()) doc["meshes"].push_back({{"primitives", Json::array()}});
        Json prim = {{"attributes", attributes}, {"mode", mode}};
        if (indices >= 0) prim["indices"] = indices;
        doc["meshes"][0]["primitives"].push_back(prim);
        return doc["meshes"][0]["primitives"].back();
    }
    // One counter-clockwise triangle facing +Z.
    static Mini triangle() {
        Mini m;
        int pos = m.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
        int idx = m.addIndices({0, 1, 2});
        m.addPrimitive({{"POSITION", pos}}, idx);
        return m;
    }
    void finishBuffer(const std::string& uri) {
        while (bin.size() % 4) bin.push_back(0);
        doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
        if (!uri.empty()) doc["buffers"][0]["uri"] = uri;
    }
    // name.gltf + name.bin in dir.
    fs::path writeGltf(const fs::path& dir, const std::string& name = "scene") {
        finishBuffer(name + ".bin");
        writeBytes(dir / (name + ".bin"), bin);
        writeText(dir / (name + ".gltf"), doc.dump(1));
        return dir / (name + ".gltf");
    }
    std::vector<std::uint8_t> glb() {
        finishBuffer("");
        Glb g{doc, bin};
        return g.bytes();
    }
};

// Runs fn, expects an InputError, returns it (or fails the test).
std::optional<vpl::InputError> errorOf(const std::function<void()>& fn) {
    try {
        fn();
    } catch (const vpl::InputError& e) {
        return e;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
        return std::nullopt;
    }
    ADD_FAILURE() << "expected InputError, but loading succeeded";
    return std::nullopt;
}

#define EXPECT_INPUT_ERROR(expr, pathPrefix, messagePart)                                           \
    do {                                                                                            \
        auto err_ = errorOf([&] { (void)(expr); });                                                 \
        if (err_) {                                                                                 \
            EXPECT_EQ(err_->where().jsonPath.rfind(pathPrefix, 0), 0u)                              \
                << "jsonPath '" << err_->where().jsonPath << "' should start with '" << pathPrefix \
                << "'; message: " << err_->what();                                                  \
            EXPECT_NE(std::string(err_->what()).find(messagePart), std::string::npos)              \
                << "message lacks '" << messagePart << "': " << err_->what();                      \
            EXPECT_FALSE(err_->where().file.empty());                                               \
        }                                                                                           \
    } while (0)

// ---------------------------------------------------------------------------
// Shared scenes

struct Expectation {
    std::size_t minTriangles, maxTriangles;
};

// Triangle counts drawn (per node instance). Draco drops degenerate triangles
// at encode time and reorders vertices, so Draco files get a range. The
// instanced files (engine, truck) draw more triangles than their meshes hold.
const std::map<std::string, Expectation>& expectations() {
    static const std::map<std::string, Expectation> e = {
        {"03_animated_cube.gltf", {12, 12}},
        {"CesiumMilkTruck.gltf", {3624, 3624}},  // 2,856 in meshes; the wheel mesh is drawn twice
        {"CesiumMilkTruck_draco.glb", {3500, 3624}},
        {"CornellBox.glb", {32, 32}},
        {"CornellBox_spot.glb", {32, 32}},
        {"CornellBox_spot_draco.glb", {30, 32}},
        {"2CylinderEngine.gltf", {100000, 115000}},  // 65,311 in meshes, instanced by 82 nodes
        {"Box_Draco.glb", {12, 12}},
        {"BoxMetaDraco.gltf", {12, 12}},
        {"sphere_lights.gltf", {224, 224}},
        {"bun_zipper.glb", {69451, 69451}},
        {"bun_zipper_draco.glb", {68000, 69451}},
        {"bunny_npm.glb", {3674, 3674}},
        {"bunny_npm_draco.glb", {3600, 3674}},
        {"BustManWreath.glb", {31514, 31514}},
        {"BustManWreath_draco.glb", {31000, 31514}},
    };
    return e;
}

void expectSaneScene(const vpl::Scene& s, const std::string& name) {
    EXPECT_FALSE(s.primitives.empty()) << name;
    EXPECT_FALSE(s.bounds.empty()) << name;
    for (const auto& p : s.primitives) {
        const std::size_t n = p.positions.size();
        ASSERT_EQ(p.normals.size(), n) << name << " " << p.name;
        ASSERT_TRUE(p.tangents.empty() || p.tangents.size() == n) << name << " " << p.name;
        ASSERT_TRUE(p.uv0.empty() || p.uv0.size() == n) << name << " " << p.name;
        ASSERT_EQ(p.indices.size() % 3, 0u) << name << " " << p.name;
        for (std::uint32_t i : p.indices) ASSERT_LT(i, n) << name << " " << p.name;
        for (std::size_t i = 0; i < n; ++i) {
            ASSERT_TRUE(std::isfinite(p.positions[i].x) && std::isfinite(p.positions[i].y) && std::isfinite(p.positions[i].z));
            ASSERT_NEAR(glm::length(p.normals[i]), 1.f, 1e-3f) << name << " " << p.name << " vertex " << i;
        }
        for (const auto& t : p.tangents) {
            ASSERT_NEAR(glm::length(glm::vec3(t)), 1.f, 1e-3f) << name;
            ASSERT_TRUE(t.w == 1.f || t.w == -1.f) << name;
        }
    }
}

TEST(GltfLoader, LoadsEverySharedScene) {
    VPL_REQUIRE_SCENES(dir);
    int files = 0;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        std::string ext = entry.path().extension().string();
        if (ext != ".gltf" && ext != ".glb") continue;
        std::string name = entry.path().filename().string();
        SCOPED_TRACE(entry.path().string());
        ++files;
        // Every one loads, lights_sphere too (its accessor min/max are wrong; the
        // loader reads the data): tests/shared_scenes.h states it for all tests.
        const vpl::Scene s = vpl::loadGltfFile(entry.path().string());
        expectSaneScene(s, name);
        EXPECT_EQ(s.sourcePath, entry.path().string());
        auto it = expectations().find(name);
        if (it == expectations().end()) {
            ADD_FAILURE() << "no expectation for " << name << " (" << s.triangleCount() << " triangles)";
            continue;
        }
        EXPECT_GE(s.triangleCount(), it->second.minTriangles) << name;
        EXPECT_LE(s.triangleCount(), it->second.maxTriangles) << name;
        EXPECT_FALSE(vpl::describeScene(s).empty());
    }
    EXPECT_GE(files, int(expectations().size()));
}

// The README's added light: one spot, intensity 23.2 cd, outer cone about 90 degrees, pointing down.
TEST(GltfLoader, CornellSpotLight) {
    VPL_REQUIRE_SCENES(dir);
    for (const char* file : {"CornellBox_spot.glb", "CornellBox_spot_draco.glb"}) {
        SCOPED_TRACE(file);
        vpl::Scene s = vpl::loadGltfFile(dir + "/cornell_box/" + file);
        ASSERT_EQ(s.lights.size(), 1u);
        const vpl::Light& l = s.lights[0];
        EXPECT_EQ(l.type, vpl::LightType::Spot);
        EXPECT_NEAR(l.intensity, 23.2f, 1e-4f);
        EXPECT_NEAR(l.outerConeRad, kPi / 2, 0.01f);
        EXPECT_NEAR(l.innerConeRad, 0.f, 1e-6f);
        EXPECT_NEAR(l.color.y, 0.706f, 1e-3f);
        ASSERT_GE(l.node, 0);
        EXPECT_EQ(s.nodes[std::size_t(l.node)].light, 0);
        // Emission is emissiveFactor x KHR_materials_emissive_strength 17.
        bool foundEmitter = false;
        for (const auto& m : s.materials)
            if (m.name == "light") {
                foundEmitter = true;
                EXPECT_NEAR(m.emissiveFactor.x, 17.f, 1e-4f);
                EXPECT_NEAR(m.emissiveFactor.z, 17.f * 0.23529411f, 1e-3f);
            }
        EXPECT_TRUE(foundEmitter);
        ASSERT_EQ(s.cameras.size(), 1u);
        EXPECT_NEAR(s.cameras[0].yfovRad, 0.686f, 1e-3f);
        std::string d = vpl::describeScene(s);
        EXPECT_NE(d.find("23.2 cd"), std::string::npos) << d;
        EXPECT_NE(d.find("spot"), std::string::npos) << d;
    }
    vpl::Scene noSpot = vpl::loadGltfFile(dir + "/cornell_box/CornellBox.glb");
    EXPECT_TRUE(noSpot.lights.empty());
}

// Draco quantises positions (14 bits by default), so bounds agree to a small
// fraction of the object's size, not exactly.
TEST(GltfLoader, DracoAndPlainVariantsHaveMatchingBounds) {
    VPL_REQUIRE_SCENES(dir);
    const std::pair<const char*, const char*> pairs[] = {
        {"cornell_box/CornellBox_spot.glb", "cornell_box/CornellBox_spot_draco.glb"},
        {"stanford_bunny/bun_zipper.glb", "stanford_bunny/bun_zipper_draco.glb"},
        {"stanford_bunny/bunny_npm.glb", "stanford_bunny/bunny_npm_draco.glb"},
        {"cesium_milk_truck/CesiumMilkTruck.gltf", "cesium_milk_truck/CesiumMilkTruck_draco.glb"},
        {"statue_bust_man_wreath/BustManWreath.glb", "statue_bust_man_wreath/BustManWreath_draco.glb"},
    };
    for (const auto& [plain, draco] : pairs) {
        SCOPED_TRACE(draco);
        vpl::Scene a = vpl::loadGltfFile(dir + "/" + plain);
        vpl::Scene b = vpl::loadGltfFile(dir + "/" + draco);
        float tol = 2e-3f * glm::length(a.bounds.size());
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(a.bounds.min[k], b.bounds.min[k], tol) << "min " << k;
            EXPECT_NEAR(a.bounds.max[k], b.bounds.max[k], tol) << "max " << k;
        }
        EXPECT_EQ(a.primitives.size(), b.primitives.size());
        EXPECT_EQ(a.lights.size(), b.lights.size());
        EXPECT_EQ(a.materials.size(), b.materials.size());
    }
}

// The scan has a normal map and no TANGENT: tangents must be generated. It is
// the heaviest shared scan (31k triangles, a 2048^2 PNG); `vplpool bench`
// prints how long it takes to load.
TEST(GltfLoader, StatueGetsTangents) {
    VPL_REQUIRE_SCENES(dir);
    vpl::Scene s = vpl::loadGltfFile(dir + "/statue_bust_man_wreath/BustManWreath.glb");
    ASSERT_EQ(s.primitives.size(), 1u);
    const auto& p = s.primitives[0];
    ASSERT_EQ(s.materials.size(), 1u);
    ASSERT_TRUE(s.materials[0].normalTexture.valid());
    const auto& tex = s.textures[std::size_t(s.materials[0].normalTexture.texture)];
    EXPECT_EQ(tex.width, 2048);
    EXPECT_EQ(tex.height, 2048);
    EXPECT_EQ(tex.rgba8.size(), 2048u * 2048u * 4u);
    ASSERT_EQ(p.tangents.size(), p.positions.size());
    for (std::size_t i = 0; i < p.tangents.size(); ++i)
        ASSERT_NEAR(glm::dot(glm::vec3(p.tangents[i]), p.normals[i]), 0.f, 1e-3f);
    ASSERT_EQ(p.uv0.size(), p.positions.size());
    // The occlusion map is not drawn, so it is not decoded either.
    EXPECT_EQ(s.textures.size(), 1u);
}

TEST(GltfLoader, LightsSphereLightsAndDefaults) {
    VPL_REQUIRE_SCENES(dir);
    vpl::Scene s = vpl::loadGltfFile(dir + "/lights_sphere/sphere_lights.gltf");
    ASSERT_EQ(s.lights.size(), 4u);
    std::map<std::string, const vpl::Light*> byName;
    for (const auto& l : s.lights) byName[l.name] = &l;
    ASSERT_TRUE(byName.count("Blue Lightsaber"));
    EXPECT_EQ(byName["Blue Lightsaber"]->type, vpl::LightType::Spot);
    EXPECT_NEAR(byName["Blue Lightsaber"]->innerConeRad, 0.2f, 1e-6f);
    EXPECT_NEAR(byName["Blue Lightsaber"]->outerConeRad, 0.8f, 1e-6f);
    EXPECT_NEAR(byName["Blue Lightsaber"]->range, 100.f, 1e-6f);
    ASSERT_TRUE(byName.count("Arc Reactor"));
    EXPECT_EQ(byName["Arc Reactor"]->type, vpl::LightType::Directional);
    EXPECT_EQ(byName["Arc Reactor"]->intensity, 1.f);  // absent: default 1
    EXPECT_EQ(byName["Arc Reactor"]->range, 0.f);      // range means nothing for directional lights
    int spotsWithDefaults = 0;
    for (const auto& l : s.lights)
        if (l.type == vpl::LightType::Spot && l.innerConeRad == 0.f && std::abs(l.outerConeRad - kPi / 4) < 1e-6f)
            ++spotsWithDefaults;
    EXPECT_EQ(spotsWithDefaults, 1);  // the empty "spot": {} object
    // Given tangents are kept (the material has a normal map).
    ASSERT_EQ(s.primitives.size(), 1u);
    EXPECT_EQ(s.primitives[0].tangents.size(), s.primitives[0].positions.size());
    EXPECT_EQ(s.textures.size(), 2u);
}

// Animated wheels: animations are read, and one warning says geometry stays at rest.
TEST(GltfLoader, AnimationsAndStaticGeometryWarning) {
    VPL_REQUIRE_SCENES(dir);
    vpl::Scene s = vpl::loadGltfFile(dir + "/cesium_milk_truck/CesiumMilkTruck.gltf");
    ASSERT_EQ(s.animations.size(), 1u);
    EXPECT_EQ(s.animations[0].channels.size(), 2u);
    EXPECT_GT(s.animations[0].durationSec, 0.f);
    for (const auto& ch : s.animations[0].channels) {
        EXPECT_EQ(ch.path, vpl::AnimationPath::Rotation);
        const auto& sampler = s.animations[0].samplers[std::size_t(ch.sampler)];
        EXPECT_EQ(sampler.values.size(), sampler.timesSec.size());
    }
    int staticWarnings = 0;
    for (const auto& w : s.warnings)
        if (w.find("rest pose") != std::string::npos) ++staticWarnings;
    EXPECT_EQ(staticWarnings, 1);
    // Both glTF textures use the same image and sampler: one decoded texture.
    EXPECT_EQ(s.textures.size(), 1u);
}

TEST(GltfLoader, DescribeSceneReport) {
    VPL_REQUIRE_SCENES(dir);
    vpl::Scene s = vpl::loadGltfFile(dir + "/cornell_box/CornellBox_spot_draco.glb");
    std::string d = vpl::describeScene(s);
    for (const char* part : {"file:", "nodes: 19", "triangles: 32", "materials: 4", "'red'", "lights: 1", "cd",
                             "outer 89.9", "cameras: 1", "KHR_draco_mesh_compression", "bounds", "size", "warnings: 0"})
        EXPECT_NE(d.find(part), std::string::npos) << "missing '" << part << "' in:\n" << d;
}

TEST(GltfLoader, LoadsGlbFromMemory) {
    VPL_REQUIRE_SCENES(dir);
    auto bytes = readBytes(dir + "/draco_box/Box_Draco.glb");
    vpl::Scene s = vpl::loadGlbFromMemory(bytes, "memory:box");
    EXPECT_EQ(s.sourcePath, "memory:box");
    EXPECT_EQ(s.triangleCount(), 12u);
    EXPECT_NEAR(s.bounds.size().x, 1.f, 1e-3f);
}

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

// ---------------------------------------------------------------------------
// Conversions, built to have a known answer

TEST(GltfLoader, StripsFansAndNonIndexedBecomeTriangleLists) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m;
    // A planar zig-zag whose strip order is counter-clockwise from +Z.
    int pos = m.addPositions({{0, 1, 0}, {0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {2, 1, 0}, {2, 0, 0}});
    m.addPrimitive({{"POSITION", pos}}, -1, 5);  // TRIANGLE_STRIP, non-indexed
    int fanPos = m.addPositions({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
    int fanIdx = m.addIndices({0, 1, 2, 3});
    m.addPrimitive({{"POSITION", fanPos}}, fanIdx, 6);  // TRIANGLE_FAN
    m.addPrimitive({{"POSITION", fanPos}}, -1, 0);      // POINTS: skipped
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    ASSERT_EQ(s.primitives.size(), 2u);
    EXPECT_EQ(s.primitives[0].indices.size(), 12u);
    EXPECT_EQ(s.primitives[1].indices.size(), 6u);
    for (const auto& p : s.primitives)
        for (std::size_t t = 0; t < p.indices.size(); t += 3) {
            glm::vec3 a = p.positions[p.indices[t]], b = p.positions[p.indices[t + 1]], c = p.positions[p.indices[t + 2]];
            EXPECT_GT(glm::cross(b - a, c - a).z, 0.f) << p.name << " triangle " << t / 3;
        }
    // Generated normals face the winding: +Z.
    for (const auto& p : s.primitives)
        for (const auto& n : p.normals) EXPECT_NEAR(n.z, 1.f, 1e-5f);
    bool pointsWarned = false;
    for (const auto& w : s.warnings)
        if (w.find("meshes[0].primitives[2]") != std::string::npos && w.find("POINTS") != std::string::npos) pointsWarned = true;
    EXPECT_TRUE(pointsWarned);
}

// A node with scale -1 in X mirrors the triangle: positions move, the winding
// is flipped so it still faces outward, and the normal stays geometrically right.
TEST(GltfLoader, MirroringNodeFlipsWinding) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    std::vector<glm::vec3> normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    int nrm = m.addPositions(normals);
    m.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = nrm;
    m.doc["nodes"] = {{{"children", {1}}, {"translation", {10, 0, 0}}}, {{"mesh", 0}, {"scale", {-1, 1, 1}}}};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    ASSERT_EQ(s.primitives.size(), 1u);
    const auto& p = s.primitives[0];
    EXPECT_EQ(p.node, 1);
    EXPECT_NEAR(p.positions[1].x, 9.f, 1e-6f);
    EXPECT_EQ(p.indices, (std::vector<std::uint32_t>{0, 2, 1}));
    glm::vec3 a = p.positions[p.indices[0]], b = p.positions[p.indices[1]], c = p.positions[p.indices[2]];
    glm::vec3 face = glm::normalize(glm::cross(b - a, c - a));
    EXPECT_NEAR(glm::dot(face, p.normals[0]), 1.f, 1e-5f);
    EXPECT_NEAR(p.normals[0].z, 1.f, 1e-6f);
    EXPECT_EQ(s.rootNodes, std::vector<int>{0});
    EXPECT_EQ(s.nodes[1].parent, 0);
}

TEST(GltfLoader, BadNormalsAreRegeneratedWithAWarning) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    int nrm = m.addPositions({{0, 0, 0}, {0, 0, 1}, {std::numeric_limits<float>::infinity(), 0, 0}});
    m.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = nrm;
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    ASSERT_EQ(s.primitives.size(), 1u);
    for (const auto& n : s.primitives[0].normals) EXPECT_NEAR(n.z, 1.f, 1e-6f);
    ASSERT_FALSE(s.warnings.empty());
    EXPECT_NE(s.warnings[0].find("meshes[0].primitives[0]"), std::string::npos) << s.warnings[0];
}

// KHR_texture_transform as T * R * S, checked on the extension's own example:
// the lower-left quadrant rotated 90 degrees maps uv (1,0) to (0, 0.5).
TEST(GltfLoader, MaterialsAndTextureTransform) {
    VPL_REQUIRE_SCENES(dir);
    auto tmp = vpltest::freshTempDir("gltf");
    fs::copy_file(dir + "/lights_sphere/sphere_Texture1_BaseColor.png", tmp / "base.png");
    Mini m = Mini::triangle();
    std::vector<glm::vec2> uv = {{0, 0}, {1, 0}, {0, 1}};
    int uvAcc = m.addAccessor(uv.data(), uv.size() * 8, 5126, 3, "VEC2");
    m.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = uvAcc;
    m.doc["meshes"][0]["primitives"][0]["material"] = 0;
    m.doc["images"] = {{{"uri", "base.png"}}};
    m.doc["samplers"] = {{{"wrapS", 33071}, {"magFilter", 9728}}};
    m.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    m.doc["extensionsUsed"] = {"KHR_texture_transform", "KHR_materials_unlit", "KHR_materials_emissive_strength"};
    m.doc["materials"] = {{{"name", "m"},
                           {"pbrMetallicRoughness",
                            {{"baseColorFactor", {0.5, 0.25, 1, 1}},
                             {"baseColorTexture",
                              {{"index", 0},
                               {"extensions",
                                {{"KHR_texture_transform",
                                  {{"offset", {0, 1}}, {"rotation", 1.57079632679}, {"scale", {0.5, 0.5}}, {"texCoord", 1}}}}}}}}},
                           {"emissiveFactor", {1, 0.5, 0}},
                           {"emissiveTexture", {{"index", 0}}},
                           {"normalTexture", {{"index", 0}, {"scale", 0.7}}},
                           {"alphaMode", "MASK"},
                           {"alphaCutoff", 0.3},
                           {"doubleSided", true},
                           {"extensions", {{"KHR_materials_unlit", Json::object()},
                                           {"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}}};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    ASSERT_EQ(s.materials.size(), 1u);
    const auto& mat = s.materials[0];
    EXPECT_EQ(mat.baseColorFactor, glm::vec4(0.5f, 0.25f, 1, 1));
    EXPECT_EQ(mat.emissiveFactor, glm::vec3(4, 2, 0));
    EXPECT_TRUE(mat.unlit);
    EXPECT_TRUE(mat.doubleSided);
    EXPECT_EQ(mat.alphaMode, vpl::AlphaMode::Mask);
    EXPECT_NEAR(mat.alphaCutoff, 0.3f, 1e-6f);
    EXPECT_NEAR(mat.normalTexture.scale, 0.7f, 1e-6f);
    ASSERT_TRUE(mat.baseColorTexture.valid());
    EXPECT_EQ(mat.baseColorTexture.texCoord, 1);
    glm::vec3 r = mat.baseColorTexture.uvFromTexCoord * glm::vec3(1, 0, 1);
    EXPECT_NEAR(r.x, 0.f, 1e-6f);
    EXPECT_NEAR(r.y, 0.5f, 1e-6f);
    glm::vec3 o = mat.baseColorTexture.uvFromTexCoord * glm::vec3(0, 0, 1);
    EXPECT_NEAR(o.y, 1.f, 1e-6f);
    // All three slots share one image and sampler: one texture.
    ASSERT_EQ(s.textures.size(), 1u);
    const auto& tex = s.textures[0];
    EXPECT_EQ(tex.rgba8.size(), std::size_t(tex.width) * std::size_t(tex.height) * 4);
    EXPECT_EQ(tex.wrapS, 33071);
    EXPECT_EQ(tex.wrapT, 10497);
    EXPECT_EQ(tex.magFilter, 9728);
    EXPECT_EQ(tex.minFilter, 9987);
    // The normal map asks for tangents, generated from TEXCOORD_0.
    EXPECT_EQ(s.primitives[0].tangents.size(), 3u);
}

// 16-bit single-channel images become RGBA8: grey copied to RGB, alpha opaque.
TEST(GltfLoader, SixteenBitGreyImageBecomesRgba8) {
    auto tmp = vpltest::freshTempDir("gltf");
    writeBytes(tmp / "g16.png", pngGrey16(2, 1, {0xFFFF, 0x8000}));
    Mini m = Mini::triangle();
    m.doc["meshes"][0]["primitives"][0]["material"] = 0;
    m.doc["images"] = {{{"uri", "g16.png"}}};
    m.doc["textures"] = {{{"source", 0}}};
    m.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].width, 2);
    EXPECT_EQ(s.textures[0].height, 1);
    EXPECT_EQ(s.textures[0].rgba8, (std::vector<std::uint8_t>{255, 255, 255, 255, 128, 128, 128, 255}));
}

TEST(GltfLoader, SceneWithoutScenesUsesParentlessNodes) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    m.doc.erase("scenes");
    m.doc.erase("scene");
    m.doc["nodes"] = {{{"mesh", 0}}, {{"mesh", 0}, {"translation", {0, 0, 5}}, {"children", {2}}}, {{"mesh", 0}}};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    EXPECT_EQ(s.rootNodes, (std::vector<int>{0, 1}));
    EXPECT_EQ(s.primitives.size(), 3u);
    EXPECT_EQ(s.meshCount, 1);
    EXPECT_NEAR(s.bounds.max.z, 5.f, 1e-6f);
}

// Sparse accessors are supported: the base data with substituted elements.
TEST(GltfLoader, SparseAccessor) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    std::vector<std::uint8_t> which = {1};
    glm::vec3 moved(3, 0, 0);
    int iv = m.addView(which.data(), 1);
    int vv = m.addView(&moved, 12);
    m.doc["accessors"][0]["sparse"] = {{"count", 1},
                                       {"indices", {{"bufferView", iv}, {"componentType", 5121}}},
                                       {"values", {{"bufferView", vv}}}};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    EXPECT_NEAR(s.primitives[0].positions[1].x, 3.f, 1e-6f);
    EXPECT_NEAR(s.bounds.max.x, 3.f, 1e-6f);
}

TEST(GltfLoader, AnimationSamplersFromBuiltFile) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    std::vector<float> times = {0, 1, 2.5f};
    std::vector<glm::vec3> moves = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    std::vector<std::int16_t> rot = {0, 0, 0, 32767, 0, 0, 32767, 0, 0, 0, 0, 32767};  // normalized shorts
    std::vector<glm::vec3> spline(9, glm::vec3(1));  // (in-tangent, value, out-tangent) x 3 keys
    spline[4] = glm::vec3(2, 3, 4);
    int t = m.addAccessor(times.data(), 12, 5126, 3, "SCALAR");
    int v = m.addAccessor(moves.data(), 36, 5126, 3, "VEC3");
    int c = m.addAccessor(spline.data(), spline.size() * 12, 5126, 9, "VEC3");
    int r = m.addAccessor(rot.data(), rot.size() * 2, 5122, 3, "VEC4");
    m.doc["accessors"][std::size_t(r)]["normalized"] = true;
    m.doc["animations"] = {{{"name", "go"},
                            {"samplers", {{{"input", t}, {"output", v}},
                                          {{"input", t}, {"output", r}, {"interpolation", "STEP"}},
                                          {{"input", t}, {"output", c}, {"interpolation", "CUBICSPLINE"}}}},
                            {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                          {{"sampler", 1}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                                          {{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}},
                                          {{"sampler", 2}, {"target", {{"node", 0}, {"path", "scale"}}}}}}}};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    ASSERT_EQ(s.animations.size(), 1u);
    const auto& a = s.animations[0];
    EXPECT_EQ(a.name, "go");
    EXPECT_FLOAT_EQ(a.durationSec, 2.5f);
    ASSERT_EQ(a.channels.size(), 3u);
    EXPECT_EQ(a.channels[2].path, vpl::AnimationPath::Scale);
    EXPECT_EQ(a.samplers[2].interpolation, vpl::Interpolation::CubicSpline);
    ASSERT_EQ(a.samplers[2].values.size(), 9u);
    EXPECT_EQ(a.samplers[2].values[4], glm::vec4(2, 3, 4, 0));
    EXPECT_EQ(a.samplers[1].interpolation, vpl::Interpolation::Step);
    EXPECT_NEAR(a.samplers[1].values[0].w, 1.f, 1e-6f);
    EXPECT_NEAR(a.samplers[1].values[1].z, 1.f, 1e-6f);
    EXPECT_EQ(a.samplers[0].values[2], glm::vec4(2, 0, 0, 0));
    int weightWarnings = 0, staticWarnings = 0;
    for (const auto& w : s.warnings) {
        if (w.find("weights") != std::string::npos) ++weightWarnings;
        if (w.find("rest pose") != std::string::npos) ++staticWarnings;
    }
    EXPECT_EQ(weightWarnings, 1);
    EXPECT_EQ(staticWarnings, 1);
    // Decreasing key times are refused with the sampler's path.
    std::vector<float> bad = {0, 2, 1};
    std::memcpy(m.bin.data() + std::size_t(m.doc["bufferViews"][std::size_t(m.doc["accessors"][std::size_t(t)]["bufferView"])]["byteOffset"]), bad.data(), 12);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "animations[0].samplers[0].input", "decrease");
}

TEST(GltfLoader, CamerasFromBuiltFile) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    m.doc["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.05}}}},
                        {{"type", "orthographic"}, {"orthographic", {{"xmag", 2}, {"ymag", 3}, {"znear", 0}, {"zfar", 10}}}}};
    m.doc["nodes"] = {{{"mesh", 0}, {"children", {1, 2}}}, {{"camera", 0}}, {{"camera", 1}}};
    vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp).string());
    ASSERT_EQ(s.cameras.size(), 2u);
    EXPECT_TRUE(s.cameras[0].perspective);
    EXPECT_EQ(s.cameras[0].zfar, 0.f);  // absent: infinite
    EXPECT_EQ(s.cameras[0].aspect, 0.f);
    EXPECT_NEAR(s.cameras[0].yfovRad, 0.5f, 1e-6f);
    EXPECT_EQ(s.cameras[0].node, 1);
    EXPECT_FALSE(s.cameras[1].perspective);
    EXPECT_EQ(s.cameras[1].ymag, 3.f);
    EXPECT_EQ(s.nodes[2].camera, 1);
    m.doc["cameras"][0]["perspective"].erase("yfov");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp).string()), "cameras[0].perspective.yfov", "required");
}

TEST(GltfLoader, GlbBuiltInMemoryRoundTrips) {
    Mini m = Mini::triangle();
    vpl::Scene s = vpl::loadGlbFromMemory(m.glb(), "mini.glb");
    EXPECT_EQ(s.triangleCount(), 1u);
    EXPECT_EQ(s.primitives[0].normals[0], glm::vec3(0, 0, 1));
}

// Some exporters pad the JSON chunk with NULs instead of spaces; accept that.
TEST(GltfLoader, GlbJsonChunkPaddedWithNuls) {
    Mini m = Mini::triangle();
    m.finishBuffer("");
    std::string text = m.doc.dump();
    text += std::string(8 - text.size() % 4, '\0');
    std::vector<std::uint8_t> out;
    putU32(out, 0x46546C67);
    putU32(out, 2);
    putU32(out, std::uint32_t(20 + text.size() + 8 + m.bin.size()));
    putU32(out, std::uint32_t(text.size()));
    putU32(out, 0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    putU32(out, std::uint32_t(m.bin.size()));
    putU32(out, 0x004E4942);
    out.insert(out.end(), m.bin.begin(), m.bin.end());
    vpl::Scene s = vpl::loadGlbFromMemory(out, "nul-padded.glb");
    EXPECT_EQ(s.triangleCount(), 1u);
}


// ---------------------------------------------------------------------------
// Broken files derived from the project's own scenes, so that every kind of
// defect is covered without the shared scenes: relic_room (a Draco GLB with
// eight meshes and a camera) and a plain GLB of a box (float accessors, uint32
// indices) with a light.

const std::vector<std::uint8_t>& relicRoom() {
    static const std::vector<std::uint8_t> bytes = vpl::generateSceneGlb("relic_room");
    return bytes;
}

const std::vector<std::uint8_t>& plainBox() {
    static const std::vector<std::uint8_t> bytes = [] {
        vpl::GlbScene s;
        s.meshes.push_back(vpl::GlbMesh{"box", vpl::makeBox(glm::vec3(-1.f), glm::vec3(1.f)), -1});
        vpl::GlbLight light;
        light.name = "Lamp";
        s.lights.push_back(light);
        vpl::GlbNode box, lamp;
        box.mesh = 0;
        lamp.light = 0;
        lamp.translation = glm::vec3(0.f, 3.f, 0.f);
        s.nodes = {box, lamp};
        vpl::GlbWriteOptions options;
        options.draco = false;
        return vpl::writeGlb(s, options);
    }();
    return bytes;
}

// A GLB whose JSON chunk is `text` verbatim, with the given BIN payload.
std::vector<std::uint8_t> glbWithJsonText(std::string text, const std::vector<std::uint8_t>& bin) {
    while (text.size() % 4) text += ' ';
    std::vector<std::uint8_t> out;
    putU32(out, 0x46546C67);
    putU32(out, 2);
    putU32(out, std::uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
    putU32(out, std::uint32_t(text.size()));
    putU32(out, 0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    if (!bin.empty()) {
        putU32(out, std::uint32_t(bin.size()));
        putU32(out, 0x004E4942);
        out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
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
    g.json["extensionsUsed"].push_back("EXT_meshopt_compression");
    g.json["extensionsRequired"].push_back("EXT_meshopt_compression");
    const std::string at = "extensionsRequired[" + std::to_string(g.json["extensionsRequired"].size() - 1) + "]";
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(g.bytes(), "ext.glb"), at, "'EXT_meshopt_compression' is not supported");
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

// The .gltf JSON path from memory gives the same answers as from a file.
TEST(GltfLoader, GltfJsonFromMemory) {
    Mini m = Mini::triangle();
    m.finishBuffer("");
    std::string b64;
    {
        static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        const auto& b = m.bin;
        for (std::size_t i = 0; i < b.size(); i += 3) {
            std::uint32_t v = std::uint32_t(b[i]) << 16 | (i + 1 < b.size() ? std::uint32_t(b[i + 1]) << 8 : 0) |
                              (i + 2 < b.size() ? b[i + 2] : 0);
            b64 += abc[v >> 18 & 63];
            b64 += abc[v >> 12 & 63];
            b64 += i + 1 < b.size() ? abc[v >> 6 & 63] : '=';
            b64 += i + 2 < b.size() ? abc[v & 63] : '=';
        }
    }
    m.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + b64;
    std::string text = m.doc.dump(2);
    vpl::Scene s = vpl::loadGltfFromMemory(std::vector<std::uint8_t>(text.begin(), text.end()), "mem.gltf");
    EXPECT_EQ(s.sourcePath, "mem.gltf");
    EXPECT_EQ(s.triangleCount(), 1u);
    // GLB bytes are recognised by their magic.
    EXPECT_EQ(vpl::loadGltfFromMemory(plainBox(), "box.gltf").triangleCount(), 12u);
}

}  // namespace

// ---------------------------------------------------------------------------
// Which files URIs may reach (io/uri_policy.h): vplpool renders collections it
// did not make, so a URI must not read files outside the scene's folder.

namespace {

// A triangle whose buffer is `uri`, its bytes written to `binPath` (when given);
// the .gltf sits in dir/scene/.
fs::path triangleWithBufferUri(const fs::path& dir, const std::string& uri, const fs::path& binPath) {
    Mini m = Mini::triangle();
    m.finishBuffer(uri);
    fs::create_directories(dir / "scene");
    if (!binPath.empty()) {
        fs::create_directories(binPath.parent_path());
        writeBytes(binPath, m.bin);
    }
    writeText(dir / "scene" / "s.gltf", m.doc.dump(1));
    return dir / "scene" / "s.gltf";
}

}  // namespace

TEST(GltfLoaderUris, UrisLeadingOutsideTheScenesFolderAreRefusedWithoutTellingWhatIsThere) {
    const auto tmp = vpltest::freshTempDir("gltf");
    // The file outside exists and has the right size: only the policy stands in the way.
    const fs::path outside = tmp / "secret.bin";
    for (const std::string& uri : std::vector<std::string>{"../secret.bin", "%2E%2E/secret.bin", "sub/../../secret.bin", (tmp / "secret.bin").string(),
                                  "file://" + (tmp / "secret.bin").string(), "https://example.com/secret.bin"}) {
        const auto path = triangleWithBufferUri(tmp, uri, outside);
        auto err = errorOf([&] { vpl::loadGltfFile(path.string()); });
        ASSERT_TRUE(err) << uri;
        EXPECT_EQ(err->where().jsonPath, "buffers[0].uri") << uri;
        const std::string msg = err->what();
        EXPECT_NE(msg.find("'" + uri + "'"), std::string::npos) << msg;
        // Nothing about the file: neither its size nor whether it exists.
        EXPECT_EQ(msg.find(std::to_string(fs::file_size(outside))), std::string::npos) << msg;
        EXPECT_EQ(msg.find("not found"), std::string::npos) << msg;
    }
    // A symbolic link inside the folder that leads out is followed, and refused.
    const auto linked = triangleWithBufferUri(tmp, "link.bin", outside);
    fs::create_symlink(outside, tmp / "scene" / "link.bin");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(linked.string()), "buffers[0].uri", "leads outside");
    // Images alike.
    Mini m = Mini::triangle();
    m.doc["images"] = {{{"uri", "../secret.png"}}};
    writeText(tmp / "secret.png", "not an image");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp / "scene", "img").string()), "images[0].uri", "leads outside");
    // A NUL decoded from %00 would end the path where the C library stops reading it.
    const auto nul = triangleWithBufferUri(tmp, "s.bin%00../../secret.bin", {});
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(nul.string()), "buffers[0].uri", "control character");
}

TEST(GltfLoaderUris, SubfoldersAndAllowedFoldersLoadAndEveryFileReadIsListed) {
    const auto tmp = vpltest::freshTempDir("gltf");
    const auto sub = triangleWithBufferUri(tmp, "data/tri%20angle.bin", tmp / "scene" / "data" / "tri angle.bin");
    const vpl::Scene s = vpl::loadGltfFile(sub.string());
    EXPECT_EQ(s.triangleCount(), 1u);
    ASSERT_EQ(s.sourceFiles.size(), 2u);
    EXPECT_EQ(s.sourceFiles[0], fs::canonical(sub).string());
    EXPECT_EQ(s.sourceFiles[1], fs::canonical(tmp / "scene" / "data" / "tri angle.bin").string());
    // A folder the user allows (--allow-folder) may be reached, with its subfolders.
    const auto shared = triangleWithBufferUri(tmp, "../shared/x/tri.bin", tmp / "shared" / "x" / "tri.bin");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(shared.string()), "buffers[0].uri", "--allow-folder");
    const vpl::Scene allowed = vpl::loadGltfFile(shared.string(), vpl::UriPolicy{{(tmp / "shared").string()}});
    EXPECT_EQ(allowed.triangleCount(), 1u);
    ASSERT_EQ(allowed.sourceFiles.size(), 2u);
    EXPECT_EQ(allowed.sourceFiles[1], fs::canonical(tmp / "shared" / "x" / "tri.bin").string());
    // A folder whose name merely starts like the allowed one is another folder.
    const auto lookalike = triangleWithBufferUri(tmp, "../shared2/tri.bin", tmp / "shared2" / "tri.bin");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(lookalike.string(), vpl::UriPolicy{{(tmp / "shared").string()}}),
                       "buffers[0].uri", "leads outside");
    // Data URIs are inside the scene file; a GLB's BIN chunk too: nothing else is read.
    const vpl::Scene glb = vpl::loadGlbFromMemory(Mini::triangle().glb(), "mem.glb");
    EXPECT_TRUE(glb.sourceFiles.empty());
}
