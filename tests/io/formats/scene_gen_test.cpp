// The generated scenes and the GLB writer behind them. The generated scenes are
// checked the way an independent reader would see them: the GLB container by
// hand, the JSON with nlohmann, every Draco stream with draco::Decoder. The
// expected geometry comes from the layout documented in io/formats/scene_gen.cpp
// (rooms, plinth, vase bounds), with tolerances of a few Draco quantisation
// steps (14-bit positions over a 4-6 m room: ~0.4 mm).
#include "io/formats/glb_writer.h"
#include "io/formats/gltf_loader.h"
#include "io/formats/image_io.h"
#include "io/formats/scene_gen.h"
#include "io/formats/scene_textures.h"
#include "pipeline/colour_chart.h"
#include "pipeline/error.h"
#include "pipeline/procedural.h"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>

namespace {

using nlohmann::json;

struct ParsedGlb {
    json gltf;
    std::vector<std::uint8_t> bin;  // BIN chunk payload, padding included
};

std::uint32_t readU32(const std::vector<std::uint8_t>& b, std::size_t at) {
    return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
           std::uint32_t(b[at + 3]) << 24;
}

// Checks the container byte by byte (header, chunk lengths, padding) and
// returns its two chunks. Fails the current test on any violation.
ParsedGlb parseGlb(const std::vector<std::uint8_t>& glb) {
    ParsedGlb out;
    EXPECT_GE(glb.size(), 20u);
    if (glb.size() < 20) return out;
    EXPECT_EQ(readU32(glb, 0), 0x46546C67u) << "magic 'glTF'";
    EXPECT_EQ(readU32(glb, 4), 2u) << "version";
    EXPECT_EQ(readU32(glb, 8), glb.size()) << "header length";
    const std::uint32_t jsonLen = readU32(glb, 12);
    EXPECT_EQ(readU32(glb, 16), 0x4E4F534Au) << "first chunk is JSON";
    EXPECT_EQ(jsonLen % 4, 0u);
    EXPECT_LE(20u + jsonLen, glb.size());
    if (20u + jsonLen > glb.size()) return out;
    const std::string text(glb.begin() + 20, glb.begin() + 20 + jsonLen);
    out.gltf = json::parse(text);  // throws (fails the test) on bad JSON
    // Padding after the JSON is spaces (the parse above already proves the rest).
    const std::size_t lastBrace = text.find_last_of('}');
    for (std::size_t i = lastBrace + 1; i < text.size(); ++i) EXPECT_EQ(text[i], ' ');
    std::size_t at = 20 + jsonLen;
    if (at < glb.size()) {
        EXPECT_GE(glb.size() - at, 8u);
        const std::uint32_t binLen = readU32(glb, at);
        EXPECT_EQ(readU32(glb, at + 4), 0x004E4942u) << "second chunk is BIN";
        EXPECT_EQ(binLen % 4, 0u);
        EXPECT_EQ(at + 8 + binLen, glb.size()) << "BIN chunk runs to the end";
        out.bin.assign(glb.begin() + at + 8, glb.begin() + at + 8 + binLen);
        const std::size_t declared = out.gltf.at("buffers").at(0).at("byteLength").get<std::size_t>();
        EXPECT_LE(declared, out.bin.size());
        EXPECT_LT(out.bin.size() - declared, 4u);
        for (std::size_t i = declared; i < out.bin.size(); ++i) EXPECT_EQ(out.bin[i], 0u) << "BIN padding";
    }
    return out;
}

// The bytes of bufferView `view`, range-checked against the BIN chunk.
std::vector<std::uint8_t> viewBytes(const ParsedGlb& g, int view) {
    const json& v = g.gltf.at("bufferViews").at(view);
    const std::size_t off = v.value("byteOffset", std::size_t(0));
    const std::size_t len = v.at("byteLength").get<std::size_t>();
    EXPECT_EQ(v.at("buffer").get<int>(), 0);
    EXPECT_LE(off + len, g.bin.size());
    if (off + len > g.bin.size()) return {};
    return {g.bin.begin() + off, g.bin.begin() + off + len};
}

glm::vec3 vec3Of(const json& a) { return {a.at(0).get<float>(), a.at(1).get<float>(), a.at(2).get<float>()}; }

// One mesh's single primitive, decoded from its Draco stream.
struct DecodedMesh {
    std::string name;
    int material = -1;
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uvs;
    std::size_t triangles = 0;
    vpl::Bounds bounds;
};

// Decodes every primitive of `g` through KHR_draco_mesh_compression and checks
// that the accessors describe what came out (counts, POSITION min/max).
std::vector<DecodedMesh> decodeAll(const ParsedGlb& g) {
    std::vector<DecodedMesh> out;
    const json& accessors = g.gltf.at("accessors");
    for (const json& mesh : g.gltf.at("meshes")) {
        EXPECT_EQ(mesh.at("primitives").size(), 1u);
        const json& prim = mesh.at("primitives").at(0);
        DecodedMesh d;
        d.name = mesh.value("name", "");
        d.material = prim.value("material", -1);
        EXPECT_EQ(prim.value("mode", 4), 4) << d.name;
        const json& ext = prim.at("extensions").at("KHR_draco_mesh_compression");
        const std::vector<std::uint8_t> stream = viewBytes(g, ext.at("bufferView").get<int>());
        draco::DecoderBuffer buffer;
        buffer.Init(reinterpret_cast<const char*>(stream.data()), stream.size());
        draco::Decoder decoder;
        auto decodedOr = decoder.DecodeMeshFromBuffer(&buffer);
        EXPECT_TRUE(decodedOr.ok()) << d.name << ": " << decodedOr.status().error_msg_string();
        if (!decodedOr.ok()) continue;
        std::unique_ptr<draco::Mesh> dm = std::move(decodedOr).value();
        d.triangles = dm->num_faces();

        // glTF accessors: counts of the decoded data, no bufferView.
        const json& idx = accessors.at(prim.at("indices").get<int>());
        EXPECT_FALSE(idx.contains("bufferView")) << d.name;
        EXPECT_EQ(idx.at("count").get<std::size_t>(), 3 * d.triangles) << d.name;
        EXPECT_EQ(idx.at("type"), "SCALAR");
        const json& attrs = prim.at("attributes");
        EXPECT_EQ(attrs.size(), ext.at("attributes").size()) << d.name << ": same semantics in both";
        for (const auto& [semantic, uid] : ext.at("attributes").items()) {
            const draco::PointAttribute* att = dm->GetAttributeByUniqueId(uid.get<std::uint32_t>());
            EXPECT_NE(att, nullptr) << d.name << " " << semantic;
            if (!att) continue;
            const json& acc = accessors.at(attrs.at(semantic).get<int>());
            EXPECT_FALSE(acc.contains("bufferView")) << d.name << " " << semantic;
            EXPECT_EQ(acc.at("componentType").get<int>(), 5126);
            EXPECT_EQ(acc.at("count").get<std::size_t>(), dm->num_points()) << d.name << " " << semantic;
            const int comps = semantic == "TEXCOORD_0" ? 2 : 3;
            EXPECT_EQ(att->num_components(), comps) << d.name << " " << semantic;
            EXPECT_EQ(acc.at("type"), comps == 2 ? "VEC2" : "VEC3");
            for (draco::PointIndex p(0); p < dm->num_points(); ++p) {
                float v[3] = {0, 0, 0};
                att->ConvertValue<float>(att->mapped_index(p), std::int8_t(comps), v);
                if (semantic == "POSITION") d.positions.push_back({v[0], v[1], v[2]});
                else if (semantic == "NORMAL") d.normals.push_back({v[0], v[1], v[2]});
                else if (semantic == "TEXCOORD_0") d.uvs.push_back({v[0], v[1]});
            }
            if (semantic == "POSITION") {
                for (const auto& p : d.positions) d.bounds.extend(p);
                EXPECT_EQ(vec3Of(acc.at("min")), d.bounds.min) << d.name;
                EXPECT_EQ(vec3Of(acc.at("max")), d.bounds.max) << d.name;
            }
        }
        EXPECT_EQ(d.normals.size(), d.positions.size()) << d.name;
        EXPECT_EQ(d.uvs.size(), d.positions.size()) << d.name;
        out.push_back(std::move(d));
    }
    return out;
}

const json& nodeNamed(const json& gltf, const std::string& name) {
    for (const json& n : gltf.at("nodes"))
        if (n.value("name", "") == name) return n;
    throw std::runtime_error("no node named " + name);
}

glm::vec3 nodeTranslation(const json& n) { return n.contains("translation") ? vec3Of(n["translation"]) : glm::vec3(0); }
glm::vec3 nodeScale(const json& n) { return n.contains("scale") ? vec3Of(n["scale"]) : glm::vec3(1); }
glm::quat nodeRotation(const json& n) {
    if (!n.contains("rotation")) return glm::quat(1, 0, 0, 0);
    const json& r = n["rotation"];
    return glm::quat(r.at(3).get<float>(), r.at(0).get<float>(), r.at(1).get<float>(), r.at(2).get<float>());
}

void expectBoundsNear(const vpl::Bounds& got, const glm::vec3& lo, const glm::vec3& hi, float tol,
                      const std::string& what) {
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(got.min[a], lo[a], tol) << what << " min[" << a << "]";
        EXPECT_NEAR(got.max[a], hi[a], tol) << what << " max[" << a << "]";
    }
}

// Where each mesh of a generated scene must sit in its local frame, and how
// many triangles it has (Draco keeps every non-degenerate face).
struct ExpectedMesh {
    glm::vec3 lo, hi;
    std::size_t triangles;
};

std::size_t vaseTriangles() {
    vpl::LatheOptions opt;
    opt.segments = 48;
    return vpl::makeLathe(vpl::amphoraProfile(), opt).triangleCount();
}

std::map<std::string, ExpectedMesh> expectedRelicRoom() {
    const std::size_t vase = vaseTriangles();
    return {
        {"Floor", {{-2, 0, -2}, {2, 0, 2}, 2}},
        {"Ceiling", {{-2, 3, -2}, {2, 3, 2}, 2}},
        {"BackWall", {{-2, 0, -2}, {2, 3, -2}, 2}},
        {"FrontWall", {{-2, 0, 2}, {2, 3, 2}, 2}},
        {"LeftWall", {{-2, 0, -2}, {-2, 3, 2}, 2}},
        {"RightWall", {{2, 0, -2}, {2, 3, 2}, 2}},
        {"Plinth", {{-0.25f, 0, -0.25f}, {0.25f, 0.8f, 0.25f}, 12}},
        // Local frame; the node lifts it onto the plinth.
        {"Vase", {{-0.15f, 0, -0.15f}, {0.15f, 0.5f, 0.15f}, vase}},
    };
}

std::map<std::string, ExpectedMesh> expectedTwoRooms() {
    return {
        {"LeftRoomFloor", {{-3, 0, -1.5f}, {0, 0, 1.5f}, 2}},
        {"LeftRoomShell", {{-3, 0, -1.5f}, {0, 2.5f, 1.5f}, 8}},
        {"RightRoomShell", {{0, 0, -1.5f}, {3, 2.5f, 1.5f}, 10}},
        {"DividingWall", {{-0.05f, 0, -1.5f}, {0.05f, 2.5f, 1.5f}, 18}},
        {"Vase", {{-0.15f, 0, -0.15f}, {0.15f, 0.5f, 0.15f}, vaseTriangles()}},
    };
}

// The generated data, lathe polygon included: belly radius is 0.15 at
// vertices, so the N-gon's flat sides stay within it.
constexpr float kPosTol = 1e-3f;

void checkGeneratedScene(const std::string& name, const std::map<std::string, ExpectedMesh>& expected) {
    SCOPED_TRACE(name);
    const std::vector<std::uint8_t> glb = vpl::generateSceneGlb(name);
    const ParsedGlb g = parseGlb(glb);
    ASSERT_TRUE(g.gltf.is_object());
    EXPECT_EQ(g.gltf.at("asset").at("version"), "2.0");
    const auto used = g.gltf.at("extensionsUsed").get<std::vector<std::string>>();
    const auto required = g.gltf.at("extensionsRequired").get<std::vector<std::string>>();
    EXPECT_EQ(used, std::vector<std::string>{"KHR_draco_mesh_compression"}) << "no lights in generated scenes";
    EXPECT_EQ(required, std::vector<std::string>{"KHR_draco_mesh_compression"});
    EXPECT_FALSE(g.gltf.contains("extensions"));

    const std::vector<DecodedMesh> meshes = decodeAll(g);
    ASSERT_EQ(meshes.size(), expected.size());
    for (const DecodedMesh& m : meshes) {
        SCOPED_TRACE(m.name);
        auto it = expected.find(m.name);
        ASSERT_NE(it, expected.end()) << "unexpected mesh " << m.name;
        EXPECT_EQ(m.triangles, it->second.triangles);
        // Architecture is quantised on a 0.5 mm grid its corners lie on: they
        // come back exact to float rounding. The vase is on Draco's own grid.
        const float tol = m.name == "Vase" ? kPosTol : 2e-6f;
        expectBoundsNear(m.bounds, it->second.lo, it->second.hi, tol, m.name);
        if (m.name != "Vase") {
            for (const auto& p : m.positions)
                for (int a = 0; a < 3; ++a) {
                    const float steps = p[a] / 0.0005f;
                    EXPECT_NEAR(steps, std::round(steps), 0.01f) << "coordinate " << p[a] << " off the grid";
                }
        }
        // At least as many points as the mesh has distinct corners, and no
        // wild growth from seams (Draco may split or merge along attribute seams).
        EXPECT_GE(m.positions.size(), std::size_t(3));
        EXPECT_LE(m.positions.size(), 3 * m.triangles);
        for (const auto& n : m.normals) EXPECT_NEAR(glm::length(n), 1.f, 0.01f);
        EXPECT_GE(m.material, 0);
        EXPECT_LT(m.material, int(g.gltf.at("materials").size()));
    }
}

TEST(SceneGen, NamesListBothScenes) {
    const auto names = vpl::generatedSceneNames();
    EXPECT_NE(std::find(names.begin(), names.end(), "relic_room"), names.end());
    EXPECT_NE(std::find(names.begin(), names.end(), "two_rooms"), names.end());
}

TEST(SceneGen, UnknownNameIsAnInputErrorListingKnownNames) {
    try {
        vpl::generateSceneGlb("cathedral");
        FAIL() << "no error for an unknown name";
    } catch (const vpl::InputError& e) {
        EXPECT_EQ(e.where().file, "generated:cathedral");
        EXPECT_NE(e.message().find("relic_room"), std::string::npos) << e.message();
        EXPECT_NE(e.message().find("two_rooms"), std::string::npos) << e.message();
    }
}

TEST(SceneGen, RelicRoomDecodesToItsLayout) { checkGeneratedScene("relic_room", expectedRelicRoom()); }

TEST(SceneGen, TwoRoomsDecodesToItsLayout) { checkGeneratedScene("two_rooms", expectedTwoRooms()); }

TEST(SceneGen, EveryNameGivesAValidDracoGlb) {
    for (const std::string& name : vpl::generatedSceneNames()) {
        SCOPED_TRACE(name);
        const ParsedGlb g = parseGlb(vpl::generateSceneGlb(name));
        ASSERT_TRUE(g.gltf.contains("meshes"));
        for (const json& mesh : g.gltf["meshes"])
            for (const json& prim : mesh.at("primitives"))
                EXPECT_TRUE(prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression"))
                    << mesh.value("name", "");
        EXPECT_NO_THROW(nodeNamed(g.gltf, "Camera"));
    }
}

TEST(SceneGen, RelicRoomMaterialsAreCornellAlbedos) {
    const ParsedGlb g = parseGlb(vpl::generateSceneGlb("relic_room"));
    std::map<std::string, glm::vec3> albedoOfMesh;
    for (const json& mesh : g.gltf.at("meshes")) {
        const int mat = mesh.at("primitives").at(0).at("material").get<int>();
        const json& pbr = g.gltf.at("materials").at(mat).at("pbrMetallicRoughness");
        albedoOfMesh[mesh.at("name")] = vec3Of(pbr.at("baseColorFactor"));
        EXPECT_EQ(pbr.at("metallicFactor").get<float>(), 0.f);
        EXPECT_EQ(pbr.at("roughnessFactor").get<float>(), 1.f);
    }
    // Exact: the JSON carries the floats' shortest decimal form.
    EXPECT_EQ(albedoOfMesh["Floor"], glm::vec3(0.725f, 0.71f, 0.68f));
    EXPECT_EQ(albedoOfMesh["Ceiling"], glm::vec3(0.725f, 0.71f, 0.68f));
    EXPECT_EQ(albedoOfMesh["BackWall"], glm::vec3(0.725f, 0.71f, 0.68f));
    EXPECT_EQ(albedoOfMesh["LeftWall"], glm::vec3(0.63f, 0.065f, 0.05f));
    EXPECT_EQ(albedoOfMesh["RightWall"], glm::vec3(0.14f, 0.45f, 0.091f));
    EXPECT_EQ(albedoOfMesh["Plinth"], glm::vec3(0.55f, 0.5f, 0.45f));
    EXPECT_EQ(albedoOfMesh["Vase"], glm::vec3(0.45f, 0.2f, 0.1f));
    // The vase stands on the plinth.
    EXPECT_EQ(nodeTranslation(nodeNamed(g.gltf, "Vase")), glm::vec3(0, 0.8f, 0));
}

// glTF cameras look down the node's -Z: rotating -Z must give the direction
// from the eye to the vase, and +Y must stay up (no roll).
void expectCameraAims(const json& gltf, const glm::vec3& eye, const glm::vec3& target, float yfovDeg) {
    const json& cam = nodeNamed(gltf, "Camera");
    EXPECT_EQ(nodeTranslation(cam), eye);
    const glm::quat q = nodeRotation(cam);
    EXPECT_NEAR(glm::length(q), 1.f, 1e-5f);
    const glm::vec3 forward = q * glm::vec3(0, 0, -1);
    const glm::vec3 want = glm::normalize(target - eye);
    EXPECT_GT(glm::dot(forward, want), 0.99999f);
    const glm::vec3 up = q * glm::vec3(0, 1, 0);
    const glm::vec3 right = q * glm::vec3(1, 0, 0);
    // Up lies in the vertical plane through forward, tilted only by the pitch.
    EXPECT_NEAR(up.y, std::sqrt(1.f - forward.y * forward.y), 1e-5f);
    EXPECT_NEAR(right.y, 0.f, 1e-5f) << "camera is rolled";
    const json& c = gltf.at("cameras").at(cam.at("camera").get<int>());
    EXPECT_EQ(c.at("type"), "perspective");
    EXPECT_NEAR(c.at("perspective").at("yfov").get<float>(), glm::radians(yfovDeg), 1e-6f);
}

// Every point lies inside the "Camera" node's frustum at a 4:3 aspect, so the
// framing also holds for wider outputs (16:9), which only add width.
void expectInView(const json& gltf, float yfovDeg, const std::vector<glm::vec3>& points) {
    const json& cam = nodeNamed(gltf, "Camera");
    const glm::quat viewFromWorldRot = glm::inverse(nodeRotation(cam));
    const float tanHalfY = std::tan(glm::radians(yfovDeg) / 2.f), tanHalfX = tanHalfY * 4.f / 3.f;
    for (const glm::vec3& p : points) {
        const glm::vec3 v = viewFromWorldRot * (p - nodeTranslation(cam));
        ASSERT_LT(v.z, 0.f) << "behind the camera: " << p.x << " " << p.y << " " << p.z;
        EXPECT_LT(std::abs(v.x / v.z), tanHalfX) << p.x << " " << p.y << " " << p.z;
        EXPECT_LT(std::abs(v.y / v.z), tanHalfY) << p.x << " " << p.y << " " << p.z;
    }
}

TEST(SceneGen, CamerasLookAtTheVase) {
    {
        const ParsedGlb g = parseGlb(vpl::generateSceneGlb("relic_room"));
        expectCameraAims(g.gltf, {0, 1.4f, 1.8f}, {0, 1.05f, 0}, 50.f);
        expectInView(g.gltf, 50.f, {{0, 1.3f, 0}, {0.15f, 1.04f, 0}, {-0.15f, 1.04f, 0}, {0, 0.8f, 0.25f}});
    }
    {
        const ParsedGlb g = parseGlb(vpl::generateSceneGlb("two_rooms"));
        const json& vase = nodeNamed(g.gltf, "Vase");
        EXPECT_EQ(nodeTranslation(vase), glm::vec3(1.5f, 0, 0));
        EXPECT_EQ(nodeScale(vase), glm::vec3(1.5f));
        expectCameraAims(g.gltf, {2.85f, 1.2f, 1.4f}, {1.f, 0.8f, 0.15f}, 60.f);
        // The whole door and the whole vase.
        expectInView(g.gltf, 60.f,
                     {{0, 0, -0.4f}, {0, 0, 0.4f}, {0, 2, -0.4f}, {0, 2, 0.4f},
                      {1.5f, 0.75f, 0}, {1.5f, 0, 0.225f}, {1.725f, 0.3f, 0}, {1.275f, 0.3f, 0}});
    }
}

TEST(SceneGen, TwoRoomsDoorIsOpen) {
    // No dividing-wall triangle may cover the door (|z| < 0.4, y < 2): a ray
    // through the door's centre at mid-height passes between the rooms.
    const ParsedGlb g = parseGlb(vpl::generateSceneGlb("two_rooms"));
    for (const DecodedMesh& m : decodeAll(g)) {
        if (m.name != "DividingWall") continue;
        for (const auto& p : m.positions) {
            const bool inDoor = std::abs(p.z) < 0.4f - kPosTol && p.y < 2.f - kPosTol;
            EXPECT_FALSE(inDoor) << "vertex (" << p.x << ", " << p.y << ", " << p.z << ") in the door";
        }
    }
    // The left floor is the saturated red.
    for (const json& mesh : g.gltf.at("meshes")) {
        if (mesh.at("name") != "LeftRoomFloor") continue;
        const int mat = mesh.at("primitives").at(0).at("material").get<int>();
        const glm::vec3 c = vec3Of(g.gltf.at("materials").at(mat).at("pbrMetallicRoughness").at("baseColorFactor"));
        EXPECT_GT(c.x, 10.f * c.y);
        EXPECT_GT(c.x, 10.f * c.z);
    }
}

TEST(SceneGen, Deterministic) {
    for (const std::string& name : vpl::generatedSceneNames())
        EXPECT_EQ(vpl::generateSceneGlb(name), vpl::generateSceneGlb(name)) << name;
}

// The project's own loader reads the generated scenes (the path every run
// takes): counts and world bounds as documented in io/formats/scene_gen.cpp.
TEST(SceneGen, LoaderReadsRelicRoom) {
    const vpl::Scene scene = vpl::loadGlbFromMemory(vpl::generateSceneGlb("relic_room"), "generated:relic_room");
    EXPECT_EQ(scene.materials.size(), 5u);
    EXPECT_EQ(scene.meshCount, 8);
    EXPECT_EQ(scene.primitives.size(), 8u);
    EXPECT_EQ(scene.triangleCount(), 6 * 2 + 12 + vaseTriangles());
    EXPECT_EQ(scene.cameras.size(), 1u);
    EXPECT_TRUE(scene.lights.empty());
    expectBoundsNear(scene.bounds, {-2, 0, -2}, {2, 3, 2}, 1e-5f, "scene");
    bool sawVase = false;
    for (const vpl::Primitive& p : scene.primitives) {
        EXPECT_EQ(p.normals.size(), p.positions.size()) << p.name;
        EXPECT_EQ(p.uv0.size(), p.positions.size()) << p.name;
        ASSERT_GE(p.material, 0) << p.name;
        if (scene.materials[p.material].name != "Terracotta") continue;
        sawVase = true;
        // World space: the vase stands on the 0.8 m plinth.
        expectBoundsNear(p.bounds, {-0.15f, 0.8f, -0.15f}, {0.15f, 1.3f, 0.15f}, kPosTol, "vase");
    }
    EXPECT_TRUE(sawVase);
}

TEST(SceneGen, LoaderReadsTwoRooms) {
    const vpl::Scene scene = vpl::loadGlbFromMemory(vpl::generateSceneGlb("two_rooms"), "generated:two_rooms");
    EXPECT_EQ(scene.materials.size(), 3u);
    EXPECT_EQ(scene.primitives.size(), 5u);
    EXPECT_EQ(scene.cameras.size(), 1u);
    EXPECT_TRUE(scene.lights.empty());
    expectBoundsNear(scene.bounds, {-3, 0, -1.5f}, {3, 2.5f, 1.5f}, 1e-5f, "scene");
    for (const vpl::Primitive& p : scene.primitives) {
        ASSERT_GE(p.material, 0) << p.name;
        if (scene.materials[p.material].name != "RelicWhite") continue;
        // Scaled 1.5x about its base at (1.5, 0, 0).
        expectBoundsNear(p.bounds, {1.275f, 0.f, -0.225f}, {1.725f, 0.75f, 0.225f}, 2 * kPosTol, "vase");
    }
}

// A writer-level scene: a lathe and a box, one material, a child node, a spot
// light and a camera.
vpl::GlbScene smallScene() {
    vpl::GlbScene s;
    s.materials.push_back({"Clay", {0.5f, 0.4f, 0.3f, 1.f}});
    vpl::LatheOptions opt;
    opt.segments = 16;
    s.meshes.push_back({"Vase", vpl::makeLathe(vpl::amphoraProfile(), opt), 0});
    s.meshes.push_back({"Box", vpl::makeBox({-1, 0, -1}, {1, 0.5f, 1}), -1});
    vpl::GlbLight spot;
    spot.name = "Spot";
    spot.type = vpl::LightType::Spot;
    spot.intensity = 120.f;
    spot.innerConeRad = 0.2f;
    spot.outerConeRad = 0.4f;
    s.lights.push_back(spot);
    s.cameras.push_back({"Cam", 0.9f});
    vpl::GlbNode root;
    root.name = "Root";
    root.children = {1, 2};
    root.translation = {1, 2, 3};
    s.nodes.push_back(root);
    vpl::GlbNode vase;
    vase.name = "VaseNode";
    vase.mesh = 0;
    vase.scale = glm::vec3(2.f);
    s.nodes.push_back(vase);
    vpl::GlbNode light;
    light.name = "LightNode";
    light.light = 0;
    light.rotation = glm::angleAxis(0.5f, glm::vec3(1, 0, 0));
    s.nodes.push_back(light);
    vpl::GlbNode box;
    box.mesh = 1;
    box.camera = 0;
    s.nodes.push_back(box);
    return s;
}

template <typename T>
std::vector<T> asArray(const std::vector<std::uint8_t>& bytes) {
    std::vector<T> out(bytes.size() / sizeof(T));
    std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
    return out;
}

TEST(SceneGenGlbWriter, UncompressedGivesTheDataBackExactly) {
    const vpl::GlbScene s = smallScene();
    vpl::GlbWriteOptions opt;
    opt.draco = false;
    const ParsedGlb g = parseGlb(vpl::writeGlb(s, opt));
    EXPECT_FALSE(g.gltf.contains("extensionsRequired"));
    EXPECT_EQ(g.gltf.at("extensionsUsed"), json::array({"KHR_lights_punctual"}));
    for (const json& v : g.gltf.at("bufferViews")) EXPECT_EQ(v.value("byteOffset", 0) % 4, 0);
    const json& accessors = g.gltf.at("accessors");
    ASSERT_EQ(g.gltf.at("meshes").size(), s.meshes.size());
    for (std::size_t m = 0; m < s.meshes.size(); ++m) {
        SCOPED_TRACE(s.meshes[m].name);
        const vpl::MeshData& want = s.meshes[m].data;
        const json& prim = g.gltf["meshes"][m]["primitives"][0];
        EXPECT_FALSE(prim.contains("extensions"));
        auto data = [&](const json& acc) { return viewBytes(g, acc.at("bufferView").get<int>()); };
        const json& pos = accessors.at(prim["attributes"]["POSITION"].get<int>());
        EXPECT_EQ(pos.at("count").get<std::size_t>(), want.positions.size());
        EXPECT_EQ(asArray<glm::vec3>(data(pos)), want.positions);
        EXPECT_EQ(asArray<glm::vec3>(data(accessors.at(prim["attributes"]["NORMAL"].get<int>()))), want.normals);
        EXPECT_EQ(asArray<glm::vec2>(data(accessors.at(prim["attributes"]["TEXCOORD_0"].get<int>()))), want.uvs);
        const json& idx = accessors.at(prim.at("indices").get<int>());
        EXPECT_EQ(idx.at("componentType").get<int>(), 5125);
        EXPECT_EQ(asArray<std::uint32_t>(data(idx)), want.indices);
        vpl::Bounds b;
        for (const auto& p : want.positions) b.extend(p);
        EXPECT_EQ(vec3Of(pos.at("min")), b.min);
        EXPECT_EQ(vec3Of(pos.at("max")), b.max);
    }
    // Material -1 writes no material; the first mesh names material 0.
    EXPECT_EQ(g.gltf["meshes"][0]["primitives"][0].at("material"), 0);
    EXPECT_FALSE(g.gltf["meshes"][1]["primitives"][0].contains("material"));
}

TEST(SceneGenGlbWriter, NodesLightsAndCamerasAreWritten) {
    const vpl::GlbScene s = smallScene();
    const ParsedGlb g = parseGlb(vpl::writeGlb(s));
    const json& gltf = g.gltf;
    EXPECT_EQ(gltf.at("scene"), 0);
    // Roots default to the nodes nobody lists as a child.
    EXPECT_EQ(gltf.at("scenes").at(0).at("nodes"), json::array({0, 3}));
    const json& root = gltf.at("nodes").at(0);
    EXPECT_EQ(root.at("children"), json::array({1, 2}));
    EXPECT_EQ(nodeTranslation(root), glm::vec3(1, 2, 3));
    EXPECT_EQ(nodeScale(gltf["nodes"][1]), glm::vec3(2));
    const glm::quat q = nodeRotation(gltf["nodes"][2]);
    EXPECT_NEAR(glm::angle(q), 0.5f, 1e-6f);
    EXPECT_EQ(gltf["nodes"][2]["extensions"]["KHR_lights_punctual"]["light"], 0);
    const json& light = gltf.at("extensions").at("KHR_lights_punctual").at("lights").at(0);
    EXPECT_EQ(light.at("type"), "spot");
    EXPECT_EQ(light.at("intensity").get<float>(), 120.f);
    EXPECT_EQ(light.at("spot").at("innerConeAngle").get<float>(), 0.2f);
    EXPECT_EQ(light.at("spot").at("outerConeAngle").get<float>(), 0.4f);
    EXPECT_FALSE(light.contains("range"));
    EXPECT_EQ(gltf["nodes"][3]["camera"], 0);
    EXPECT_EQ(gltf.at("cameras").at(0).at("perspective").at("yfov").get<float>(), 0.9f);
    auto used = gltf.at("extensionsUsed").get<std::vector<std::string>>();
    std::sort(used.begin(), used.end());
    EXPECT_EQ(used, (std::vector<std::string>{"KHR_draco_mesh_compression", "KHR_lights_punctual"}));
    EXPECT_EQ(gltf.at("extensionsRequired"), json::array({"KHR_draco_mesh_compression"}));
}

TEST(SceneGenGlbWriter, DracoStaysWithinQuantisationOfTheInput) {
    // Every decoded point must be one of the input vertices moved by at most a
    // few quantisation steps in each attribute (14-bit positions over 0.3 m,
    // 10-bit octahedral normals, 12-bit uvs).
    const vpl::GlbScene s = smallScene();
    const ParsedGlb g = parseGlb(vpl::writeGlb(s));
    const std::vector<DecodedMesh> decoded = decodeAll(g);
    ASSERT_EQ(decoded.size(), s.meshes.size());
    for (std::size_t m = 0; m < decoded.size(); ++m) {
        SCOPED_TRACE(s.meshes[m].name);
        const vpl::MeshData& want = s.meshes[m].data;
        const DecodedMesh& got = decoded[m];
        EXPECT_EQ(got.triangles, want.triangleCount());
        for (std::size_t i = 0; i < got.positions.size(); ++i) {
            bool found = false;
            for (std::size_t j = 0; j < want.positions.size() && !found; ++j)
                found = glm::length(got.positions[i] - want.positions[j]) < 1e-3f &&
                        glm::dot(got.normals[i], want.normals[j]) > 0.999f &&
                        glm::length(got.uvs[i] - want.uvs[j]) < 1e-3f;
            EXPECT_TRUE(found) << "decoded point " << i << " matches no input vertex";
        }
    }
}

// writeGlb refuses `s` with an InputError at JSON path `path`.
void expectBad(const vpl::GlbScene& s, const std::string& path) {
    try {
        vpl::writeGlb(s);
        ADD_FAILURE() << "accepted a scene bad at " << path;
    } catch (const vpl::InputError& e) {
        EXPECT_EQ(e.where().jsonPath, path) << e.what();
    }
}

TEST(SceneGenGlbWriter, RejectsInconsistentDescriptions) {
    {
        vpl::GlbScene s = smallScene();
        s.meshes[1].data.indices[5] = 999;
        expectBad(s, "meshes[1].indices[5]");
    }
    {
        vpl::GlbScene s = smallScene();
        s.meshes[0].material = 3;
        expectBad(s, "meshes[0].material");
    }
    {
        vpl::GlbScene s = smallScene();
        s.meshes[0].data.normals.pop_back();
        expectBad(s, "meshes[0].normals");
    }
    {
        vpl::GlbScene s = smallScene();
        s.nodes[3].children = {1};  // node 1 already belongs to node 0
        expectBad(s, "nodes[3].children[0]");
    }
    {
        vpl::GlbScene s = smallScene();
        s.nodes[1].children = {0};  // 0 -> 1 -> 0
        expectBad(s, "nodes[0]");
    }
    {
        vpl::GlbScene s = smallScene();
        s.nodes[2].light = 1;
        expectBad(s, "nodes[2].light");
    }
}

// Images, textures and samplers, and the materials that use them, read back
// by the project's loader: the same pixels, the sampler settings, the mask.
TEST(SceneGenGlbWriter, TexturesAndAlphaMasksRoundTripThroughTheLoader) {
    vpl::GlbScene s = smallScene();
    const vpl::ImageRgba8 tiles = vpl::floorTilesTexture(32), lattice = vpl::latticeTexture(16);
    s.images.push_back({"Tiles", "image/png", vpl::encodePng(tiles)});
    s.images.push_back({"Lattice", "image/png", vpl::encodePng(lattice)});
    vpl::GlbTexture clamped;
    clamped.image = 0;
    clamped.wrapS = clamped.wrapT = 33071;
    vpl::GlbTexture repeat;
    repeat.image = 1;
    s.textures = {clamped, repeat, repeat};
    s.textures[2].image = 0;  // same sampler as texture 1: one sampler for both
    s.materials[0].baseColorTexture = 0;
    s.materials[0].normalTexture = 2;
    s.materials[0].normalScale = 0.5f;
    s.materials[0].alphaMode = vpl::AlphaMode::Mask;
    s.materials[0].alphaCutoff = 0.25f;
    s.materials[0].doubleSided = true;
    const std::vector<std::uint8_t> glb = vpl::writeGlb(s);
    const ParsedGlb g = parseGlb(glb);
    EXPECT_EQ(g.gltf.at("samplers").size(), 2u);
    EXPECT_EQ(g.gltf.at("textures")[2].at("sampler"), g.gltf.at("textures")[1].at("sampler"));
    const vpl::Scene scene = vpl::loadGlbFromMemory(glb, "textured.glb");
    const vpl::Material& m = scene.materials.at(0);
    EXPECT_EQ(m.alphaMode, vpl::AlphaMode::Mask);
    EXPECT_FLOAT_EQ(m.alphaCutoff, 0.25f);
    EXPECT_TRUE(m.doubleSided);
    EXPECT_FLOAT_EQ(m.normalTexture.scale, 0.5f);
    ASSERT_TRUE(m.baseColorTexture.valid());
    ASSERT_TRUE(m.normalTexture.valid());
    const vpl::Texture& base = scene.textures.at(std::size_t(m.baseColorTexture.texture));
    EXPECT_EQ(base.width, 32);
    EXPECT_EQ(base.rgba8, tiles.rgba);
    EXPECT_EQ(base.wrapS, 33071);
    const vpl::Texture& normal = scene.textures.at(std::size_t(m.normalTexture.texture));
    EXPECT_EQ(normal.rgba8, tiles.rgba);
    EXPECT_EQ(normal.wrapS, 10497);
}

TEST(SceneGenGlbWriter, RejectsBadTextureReferences) {
    vpl::GlbScene s = smallScene();
    s.images.push_back({"I", "image/png", vpl::encodePng(vpl::latticeTexture(8))});
    s.textures.push_back(vpl::GlbTexture{});
    s.textures[0].image = 0;
    {
        vpl::GlbScene b = s;
        b.textures[0].image = 1;
        expectBad(b, "textures[0].source");
    }
    {
        vpl::GlbScene b = s;
        b.materials[0].baseColorTexture = 1;
        expectBad(b, "materials[0].pbrMetallicRoughness.baseColorTexture.index");
    }
    {
        vpl::GlbScene b = s;
        b.materials[0].normalTexture = -2;
        expectBad(b, "materials[0].normalTexture.index");
    }
    {
        vpl::GlbScene b = s;
        b.images[0].bytes.clear();
        expectBad(b, "images[0]");
    }
    {
        vpl::GlbScene b = s;
        b.images[0].mimeType = "image/webp";
        expectBad(b, "images[0].mimeType");
    }
}

// The textured relic room as the loader reads it: every texture path in use.
TEST(SceneGen, LoaderReadsTheTexturedRelicRoom) {
    const vpl::Scene scene =
        vpl::loadGlbFromMemory(vpl::generateSceneGlb("relic_room_textured"), "generated:relic_room_textured");
    EXPECT_EQ(scene.textures.size(), 3u);
    std::map<std::string, const vpl::Material*> byName;
    for (const vpl::Material& m : scene.materials) byName[m.name] = &m;
    ASSERT_TRUE(byName.count("FloorTiles") && byName.count("Plinth") && byName.count("LatticeScreen"));
    const vpl::Material& floor = *byName["FloorTiles"];
    ASSERT_TRUE(floor.baseColorTexture.valid());
    EXPECT_EQ(scene.textures[std::size_t(floor.baseColorTexture.texture)].rgba8, vpl::floorTilesTexture().rgba);
    const vpl::Material& plinth = *byName["Plinth"];
    ASSERT_TRUE(plinth.normalTexture.valid());
    EXPECT_EQ(scene.textures[std::size_t(plinth.normalTexture.texture)].rgba8, vpl::flutedNormalTexture().rgba);
    const vpl::Material& screen = *byName["LatticeScreen"];
    EXPECT_EQ(screen.alphaMode, vpl::AlphaMode::Mask);
    EXPECT_TRUE(screen.doubleSided);
    // Holes and bars both: the mask cuts something out and leaves something.
    const auto& lattice = scene.textures[std::size_t(screen.baseColorTexture.texture)].rgba8;
    std::size_t holes = 0;
    for (std::size_t i = 3; i < lattice.size(); i += 4) holes += lattice[i] == 0;
    EXPECT_GT(holes, lattice.size() / 4 / 5);
    EXPECT_LT(holes, lattice.size() / 4 * 4 / 5);
    // The normal-mapped plinth gets tangents; the floor's tiles repeat twice.
    for (const vpl::Primitive& p : scene.primitives) {
        const std::string& mat = scene.materials[std::size_t(p.material)].name;
        if (mat == "Plinth") {
            EXPECT_EQ(p.tangents.size(), p.positions.size());
        }
        if (mat == "FloorTiles") {
            float maxU = 0;
            for (const glm::vec2& uv : p.uv0) maxU = std::max(maxU, uv.x);
            EXPECT_NEAR(maxU, 2.f, 1e-3f);
        }
    }
}

}  // namespace

// The colour chart carries its own light: one directional light whose
// illuminance on the chart's plane is pi lx (pipeline/colour_chart.h), and the
// 24 patches' albedos come through Draco and the loader as given.
TEST(SceneGen, LoaderReadsTheColourChartWithItsLight) {
    const vpl::Scene scene = vpl::loadGlbFromMemory(vpl::generateSceneGlb("colour_chart"), "generated:colour_chart");
    EXPECT_EQ(scene.primitives.size(), 27u);
    EXPECT_EQ(scene.materials.size(), 26u);
    ASSERT_EQ(scene.lights.size(), 1u);
    EXPECT_EQ(scene.lights[0].type, vpl::LightType::Directional);
    EXPECT_NEAR(scene.lights[0].intensity * std::cos(glm::radians(45.f)), vpl::kChartIlluminanceLx, 1e-5f);
    ASSERT_EQ(scene.cameras.size(), 1u);
    int patches = 0;
    for (const vpl::Primitive& p : scene.primitives) {
        ASSERT_GE(p.material, 0) << p.name;
        for (int i = 0; i < 24; ++i) {
            if (scene.materials[p.material].name != vpl::colourCheckerPatches()[std::size_t(i)].name) continue;
            ++patches;
            const glm::vec3 a = glm::vec3(scene.materials[p.material].baseColorFactor);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], vpl::patchAlbedo(i)[c], 1e-6f) << p.name;
            const glm::vec3 centre = 0.5f * (p.bounds.min + p.bounds.max);
            EXPECT_NEAR(glm::distance(centre, vpl::patchCentre(i)), 0.f, 1e-3f) << p.name;
        }
    }
    EXPECT_EQ(patches, 24);
}
