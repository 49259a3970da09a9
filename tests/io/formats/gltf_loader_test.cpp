// The glTF loader against (a) every shared third-party scene, whose counts the
// scenes README documents, and (b) files built in code, one feature each.
// Broken files: gltf_loader_errors_test.cpp; URI policy: gltf_loader_uris_test.cpp.
#include "gltf_test_files.h"
#include "pipeline/motion.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

using namespace gltftest;

namespace {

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
TEST(GltfLoader, AnimationsMoveTheTrucksWheels) {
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
    // Its two wheel nodes turn (pipeline/motion.h): their primitives move, the body's do not, and no
    // warning says otherwise.
    const std::vector<bool> moved = vpl::primitivesMoved(s);
    std::set<int> movedNodes;
    for (std::size_t i = 0; i < moved.size(); ++i)
        if (moved[i]) movedNodes.insert(s.primitives[i].node);
    EXPECT_EQ(movedNodes.size(), 2u);
    EXPECT_LT(std::count(moved.begin(), moved.end(), true), std::ptrdiff_t(moved.size()));
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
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
        if (w.find("rest") != std::string::npos) ++staticWarnings;
    }
    EXPECT_EQ(weightWarnings, 1);
    EXPECT_EQ(staticWarnings, 0) << "the animated mesh moves: nothing is drawn at rest";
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

// What a file holds that is not drawn as its author made it is said, once per
// kind, at the first place it occurs; a file without any of it says nothing.
TEST(GltfLoader, WhatIsNotDrawnAsAuthoredIsWarnedOncePerKind) {
    auto tmp = vpltest::freshTempDir("gltf");
    const auto withNormals = [] {
        Mini t = Mini::triangle();
        t.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = t.addPositions({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
        return t;
    };
    Mini plain = withNormals();
    plain.doc["materials"] = {{{"name", "plain"}, {"pbrMetallicRoughness", {{"metallicFactor", 0}}}}};
    plain.doc["extensionsUsed"] = {"KHR_xmp_json_ld"};  // metadata: nothing to draw
    plain.doc["meshes"][0]["primitives"][0]["material"] = 0;
    const vpl::Scene quiet = vpl::loadGltfFile(plain.writeGltf(tmp, "plain").string());
    EXPECT_TRUE(quiet.warnings.empty()) << quiet.warnings.front();

    Mini m = withNormals();
    const std::vector<glm::vec4> colours = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}};
    const int colour = m.addAccessor(colours.data(), colours.size() * 16, 5126, 3, "VEC4");
    m.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = colour;
    m.doc["meshes"][0]["primitives"][0]["material"] = 1;
    m.doc["materials"] = {{{"name", "glass"}, {"alphaMode", "BLEND"}},
                          {{"name", "velvet"},
                           {"alphaMode", "BLEND"},
                           {"extensions", {{"KHR_materials_sheen", {{"sheenColorFactor", {1, 0, 0}}}},
                                           {"KHR_materials_unlit", Json::object()}}}}};
    m.doc["nodes"][0]["extensions"] = {{"EXT_mesh_gpu_instancing", {{"attributes", Json::object()}}}};
    m.doc["extensionsUsed"] = {"KHR_materials_sheen", "KHR_materials_unlit", "EXT_mesh_gpu_instancing",
                               "KHR_animation_pointer"};
    const vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp, "authored").string());
    const auto warned = [&](const std::string& start, const std::string& what) {
        int n = 0;
        for (const auto& w : s.warnings) n += w.rfind(start, 0) == 0 && w.find(what) != std::string::npos;
        return n;
    };
    EXPECT_EQ(warned("materials[0] and 1 more: ", "alphaMode BLEND is drawn as a see-through layer"), 1);
    EXPECT_EQ(warned("materials[1].extensions.KHR_materials_sheen: ", "is not rendered"), 1);
    EXPECT_EQ(warned("nodes[0].extensions.EXT_mesh_gpu_instancing gives no TRANSLATION", "drawn once, at the node"), 1);
    // KHR_materials_unlit is rendered: no warning names it.
    for (const auto& w : s.warnings) EXPECT_EQ(w.find("KHR_materials_unlit"), std::string::npos) << w;
    // glass gives no metallicFactor: glTF's default, 1, is a metal, drawn diffuse; velvet is unlit.
    EXPECT_EQ(warned("materials[0].pbrMetallicRoughness.metallicFactor: ", "drawn as a diffuse surface"), 1);
    EXPECT_EQ(warned("extensionsUsed: ", "KHR_animation_pointer is not drawn"), 1);
    EXPECT_EQ(s.warnings.size(), 5u);
}

// EXT_mesh_gpu_instancing: the mesh drawn once per instance, each instance's
// translation, rotation (float or normalised short) and scale applied in the
// node's space under the node's own transform; attributes whose counts differ
// are refused at their path.
TEST(GltfLoader, InstancesDrawTheMeshAtEachInstanceTransform) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();  // (0,0,0) (1,0,0) (0,1,0)
    m.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = m.addPositions({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    const std::vector<glm::vec3> t = {{0, 0, 0}, {10, 0, 0}, {0, 0, -4}};
    const std::vector<glm::vec3> sc = {{1, 1, 1}, {2, 2, 2}, {1, 1, 1}};
    // Instance 2 turns a quarter turn about +z: (1,0,0) -> (0,1,0). As normalised shorts.
    const float h = std::sqrt(0.5f);
    const std::vector<std::int16_t> rot = {0, 0, 0, 32767, 0, 0, 0, 32767, 0, 0, std::int16_t(h * 32767), std::int16_t(h * 32767)};
    const int ta = m.addPositions(t), sa = m.addPositions(sc);
    const int ra = m.addAccessor(rot.data(), rot.size() * 2, 5122, 3, "VEC4");
    m.doc["accessors"][std::size_t(ra)]["normalized"] = true;
    m.doc["nodes"] = {{{"mesh", 0}, {"translation", {0, 5, 0}},
                       {"extensions", {{"EXT_mesh_gpu_instancing",
                                        {{"attributes", {{"TRANSLATION", ta}, {"ROTATION", ra}, {"SCALE", sa}}}}}}}}};
    m.doc["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
    m.doc["extensionsRequired"] = {"EXT_mesh_gpu_instancing"};
    const vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp, "instanced").string());
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    ASSERT_EQ(s.primitives.size(), 3u);
    EXPECT_EQ(s.triangleCount(), 3u);
    const auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-4f; };
    EXPECT_TRUE(near(s.primitives[0].positions[1], {1, 5, 0}));
    EXPECT_TRUE(near(s.primitives[1].positions[1], {12, 5, 0})) << "scaled by 2, then moved by 10";
    EXPECT_TRUE(near(s.primitives[2].positions[1], {0, 6, -4})) << "turned a quarter about +z";
    EXPECT_TRUE(near(s.primitives[2].normals[0], {0, 0, 1}));
    EXPECT_NE(s.primitives[1].name.find("instance 1"), std::string::npos) << s.primitives[1].name;
    EXPECT_TRUE(near(s.bounds.max, {12, 7, 0}));

    const std::vector<glm::vec3> two = {{0, 0, 0}, {1, 1, 1}};
    m.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["SCALE"] = m.addPositions(two);
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "counts").string()),
                       "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.SCALE", "must agree");
    m.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["SCALE"] = 99;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "index").string()),
                       "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.SCALE", "accessor index");
    // More instances than primitives may be drawn: refused before they are made.
    const std::vector<glm::vec3> many((std::size_t(1) << 20) + 1, glm::vec3(0.f));
    m.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {{"TRANSLATION", m.addPositions(many)}};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "many").string()), "nodes[0].extensions.EXT_mesh_gpu_instancing",
                       "1048577 instances");
}

// KHR_materials_pbrSpecularGlossiness, required as older exporters write it: loaded,
// its diffuse colour the base colour, and warned as drawn in part.
TEST(GltfLoader, SpecularGlossinessIsDrawnAsItsDiffuseColourWithAWarning) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    m.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = m.addPositions({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    m.doc["meshes"][0]["primitives"][0]["material"] = 0;
    m.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}}},
                           {"extensions",
                            {{"KHR_materials_pbrSpecularGlossiness",
                              {{"diffuseFactor", {0.2, 0.4, 0.6, 1}}, {"specularFactor", {1, 1, 1}}, {"glossinessFactor", 0.5}}}}}}};
    m.doc["extensionsUsed"] = {"KHR_materials_pbrSpecularGlossiness"};
    m.doc["extensionsRequired"] = {"KHR_materials_pbrSpecularGlossiness"};
    const vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp, "specgloss").string());
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].baseColorFactor, glm::vec4(0.2f, 0.4f, 0.6f, 1.f));
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_EQ(s.warnings[0].rfind("materials[0].extensions.KHR_materials_pbrSpecularGlossiness: ", 0), 0u) << s.warnings[0];
    EXPECT_NE(s.warnings[0].find("specular and glossiness are not rendered"), std::string::npos) << s.warnings[0];

    m.doc["materials"][0]["extensions"]["KHR_materials_pbrSpecularGlossiness"]["diffuseTexture"] = {{"index", 7}};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "badtexture").string()),
                       "materials[0].extensions.KHR_materials_pbrSpecularGlossiness.diffuseTexture.index", "out of range");
}

// A skin: JOINTS_0 (unsigned byte) and WEIGHTS_0 (float) read, the mesh placed by
// its joints at rest (its node's own transform ignored), the bind-space vertices
// kept for the animation; a joint index past the skin's joints is refused at its path.
TEST(GltfLoader, SkinsPlaceTheirMeshesByTheirJoints) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    m.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = m.addPositions({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    const std::uint8_t joints[] = {0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    const std::vector<glm::vec4> weights = {{1, 0, 0, 0}, {1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}};
    const int ja = m.addAccessor(joints, sizeof joints, 5121, 3, "VEC4");
    const int wa = m.addAccessor(weights.data(), weights.size() * 16, 5126, 3, "VEC4");
    m.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = ja;
    m.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = wa;
    const std::vector<glm::mat4> inverseBind = {glm::mat4(1.f), glm::mat4(1.f)};
    const int ib = m.addAccessor(inverseBind.data(), inverseBind.size() * 64, 5126, 2, "MAT4");
    m.doc["nodes"] = {{{"mesh", 0}, {"skin", 0}, {"translation", {100, 0, 0}}},
                      {{"translation", {0, 0, 5}}},
                      {{"translation", {0, 2, 5}}}};
    m.doc["scenes"][0]["nodes"] = {0, 1, 2};
    m.doc["skins"] = {{{"joints", {1, 2}}, {"inverseBindMatrices", ib}}};
    const vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp, "skinned").string());
    for (const auto& w : s.warnings) EXPECT_EQ(w.find("skin"), std::string::npos) << w;
    ASSERT_EQ(s.skins.size(), 1u);
    ASSERT_EQ(s.primitives.size(), 1u);
    const vpl::Primitive& p = s.primitives[0];
    EXPECT_EQ(p.skin, 0);
    EXPECT_EQ(p.influences, 4);
    EXPECT_EQ(p.bindPositions[1], glm::vec3(1, 0, 0));
    const auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-5f; };
    EXPECT_TRUE(near(p.positions[0], {0, 0, 5})) << "joint 0 moves it by +5 z";
    EXPECT_TRUE(near(p.positions[1], {1, 2, 5})) << "joint 1 by (0, 2, 5)";
    EXPECT_TRUE(near(p.positions[2], {0, 2, 5})) << "half of each";
    EXPECT_GE(s.bounds.max.z, 5.f);
    EXPECT_NE(vpl::describeScene(s).find("skins: 1 (1 primitive(s) skinned)"), std::string::npos);

    const std::uint8_t bad[] = {0, 0, 0, 0, 3, 0, 0, 0, 1, 0, 0, 0};
    m.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = m.addAccessor(bad, sizeof bad, 5121, 3, "VEC4");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "badjoint").string()),
                       "meshes[0].primitives[0].attributes.JOINTS_0", "names joint 3");
    m.doc["skins"][0]["joints"] = {1, 7};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "badnode").string()), "skins[0].joints[1]", "node index");
}

// COLOR_0 as linear RGBA, whichever of glTF's types holds it: float RGB (alpha 1),
// normalised unsigned byte RGBA; through node transforms unchanged; a type glTF
// does not allow is refused at its path.
TEST(GltfLoader, VertexColoursAreReadAsLinearRgba) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini rgb = Mini::triangle();
    const std::vector<glm::vec3> floats = {{1, 0, 0}, {0, 0.5f, 0}, {0.25f, 0.25f, 2}};
    rgb.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = rgb.addPositions(floats);
    rgb.doc["nodes"][0]["translation"] = {0, 0, 5};
    const vpl::Scene a = vpl::loadGltfFile(rgb.writeGltf(tmp, "rgb").string());
    ASSERT_EQ(a.primitives.size(), 1u);
    ASSERT_EQ(a.primitives[0].colors.size(), 3u);
    EXPECT_EQ(a.primitives[0].colors[0], glm::vec4(1, 0, 0, 1));
    EXPECT_EQ(a.primitives[0].colors[1], glm::vec4(0, 0.5f, 0, 1));
    EXPECT_EQ(a.primitives[0].colors[2], glm::vec4(0.25f, 0.25f, 1, 1)) << "clamped to [0, 1] as base colour is";
    for (const auto& w : a.warnings) EXPECT_EQ(w.find("COLOR_0"), std::string::npos) << w;
    EXPECT_NE(vpl::describeScene(a).find("vertex colours (COLOR_0): 1 of the primitives drawn"), std::string::npos);

    Mini bytes = Mini::triangle();
    const std::uint8_t rgba[] = {255, 0, 0, 255, 0, 255, 0, 128, 51, 102, 153, 0};
    const int acc = bytes.addAccessor(rgba, sizeof rgba, 5121, 3, "VEC4");
    bytes.doc["accessors"][std::size_t(acc)]["normalized"] = true;
    bytes.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = acc;
    const vpl::Scene b = vpl::loadGltfFile(bytes.writeGltf(tmp, "bytes").string());
    ASSERT_EQ(b.primitives[0].colors.size(), 3u);
    EXPECT_EQ(b.primitives[0].colors[1], glm::vec4(0, 1, 0, 128.f / 255.f));
    EXPECT_NEAR(b.primitives[0].colors[2].z, 0.6f, 1e-6f);
    EXPECT_EQ(b.primitives[0].colors[2].w, 0.f);

    bytes.doc["accessors"][std::size_t(acc)]["normalized"] = false;
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(bytes.writeGltf(tmp, "plain_bytes").string()),
                       "meshes[0].primitives[0].attributes.COLOR_0", "expected VEC4 of FLOAT");
}

// Morph targets: the weights at rest (the node's over the mesh's) shape the
// baked mesh, displacements go through the node's transform with it, a
// `weights` channel drives them; counts that disagree are refused at their path.
TEST(GltfLoader, MorphTargetsShapeTheMeshAndTheirChannelsDriveThem) {
    auto tmp = vpltest::freshTempDir("gltf");
    Mini m = Mini::triangle();
    auto& prim = m.doc["meshes"][0]["primitives"][0];
    prim["targets"] = {{{"POSITION", m.addPositions({{0, 0, 1}, {0, 0, 1}, {0, 0, 0}})}},
                       {{"POSITION", m.addPositions({{0, 0, 0}, {0, 2, 0}, {0, 0, 0}})}}};
    m.doc["meshes"][0]["weights"] = {0.5, 0};
    m.doc["nodes"][0]["scale"] = {2, 2, 2};
    const std::vector<float> times = {0, 1}, weights = {0, 0, 1, 0.5f};
    const int t = m.addAccessor(times.data(), 8, 5126, 2, "SCALAR");
    const int w = m.addAccessor(weights.data(), 16, 5126, 4, "SCALAR");
    m.doc["animations"] = {{{"samplers", {{{"input", t}, {"output", w}}}},
                            {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}}};
    const vpl::Scene s = vpl::loadGltfFile(m.writeGltf(tmp, "morph").string());
    for (const auto& warning : s.warnings) EXPECT_EQ(warning.find("morph"), std::string::npos) << warning;
    ASSERT_EQ(s.primitives.size(), 1u);
    const vpl::Primitive& p = s.primitives[0];
    ASSERT_EQ(p.morphTargets.size(), 2u);
    EXPECT_EQ(p.morphWeights, (std::vector<float>{0.5f, 0.f}));
    EXPECT_EQ(p.bindPositions[1], glm::vec3(2, 0, 0)) << "the bind shape is baked at the node";
    EXPECT_EQ(p.morphTargets[0].positions[0], glm::vec3(0, 0, 2)) << "and so are the displacements";
    EXPECT_EQ(p.positions[0], glm::vec3(0, 0, 1)) << "the mesh's weights at rest: half of target 0";
    EXPECT_GE(s.bounds.max.z, 2.f) << "the bounds hold the animation's poses (target 0 at weight 1)";
    const auto driven = vpl::primitiveMorphWeights(s, 0.5f);
    ASSERT_EQ(driven.size(), 1u);
    EXPECT_EQ(driven[0], (std::vector<float>{0.5f, 0.25f}));
    const std::string described = vpl::describeScene(s);
    EXPECT_NE(described.find("1 channel(s) (1 of morph weights)"), std::string::npos) << described;
    EXPECT_NE(described.find("morph targets: 1 primitive(s)"), std::string::npos) << described;

    m.doc["nodes"][0]["weights"] = {0, 1};
    const vpl::Scene own = vpl::loadGltfFile(m.writeGltf(tmp, "nodeweights").string());
    EXPECT_EQ(own.primitives[0].positions[1], glm::vec3(2, 4, 0)) << "the node's weights win over the mesh's";

    m.doc["nodes"][0]["weights"] = {0, 1, 0};
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "badweights").string()), "nodes[0].weights",
                       "3 weights for 2 morph targets");
    m.doc["nodes"][0].erase("weights");
    m.doc["animations"][0]["samplers"][0]["output"] = m.addAccessor(weights.data(), 12, 5126, 3, "SCALAR");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "badoutput").string()), "animations[0].samplers[0].output",
                       "3 weights for 2 keys of 2 morph targets");
    m.doc.erase("animations");
    prim["targets"][1]["POSITION"] = m.addPositions({{0, 0, 0}, {0, 2, 0}});
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp, "badtarget").string()),
                       "meshes[0].primitives[0].targets[1].POSITION", "has 2 elements but POSITION has 3");
}
