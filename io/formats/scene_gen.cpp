// The project's own scenes, built from pipeline/procedural meshes and written
// through io/formats/glb_writer as Draco-compressed GLB, so that they exercise the same
// loader path as user scans. Units: metres, linear albedo; Y up.
//
// relic_room: a closed 4 x 3 x 4 m room, x and z in [-2, 2], y in [0, 3], built
//   from six separate inward-facing quads: floor, ceiling, back wall (z = -2)
//   and front wall (z = +2) white (0.725, 0.71, 0.68), left wall (x = -2) red
//   (0.63, 0.065, 0.05), right wall (x = +2) green (0.14, 0.45, 0.091): the
//   Cornell box's measured albedos, linear. The front wall is closed (it sits
//   0.2 m behind the camera, out of view) so that no light leaves the room:
//   every bounce stays inside, which keeps the indirect light a closed-form
//   check can reason about. A plinth (0.5 x 0.8 x 0.5 m box, (0.55, 0.5, 0.45))
//   stands at the centre of the floor, a 0.5 m hollow amphora (terracotta
//   (0.45, 0.2, 0.1), 48 segments) on top of it (base at y = 0.8). Camera
//   "Camera" at (0, 1.4, 1.8) looks at the vase's middle (0, 1.05, 0), yfov 50
//   degrees. No lights: the config adds them.
//
// relic_room_textured: relic_room with a texture on every path the renderer
//   has (io/formats/scene_textures.h): the floor tiled (an sRGB base-colour texture,
//   0.5 m tiles of cream and terracotta), the plinth fluted (a normal map), and
//   a pierced lattice screen 0.85 x 1.6 m (alpha MASK, double-sided) standing
//   left of and behind the plinth, corner (-1.3, 0, -0.95), turned a little
//   toward the camera: light through its holes draws the lattice on the back
//   wall. configs/ci-smoke.yaml renders it.
//
// two_rooms: two closed 3 x 2.5 x 3 m rooms side by side, x in [-3, 0] and
//   [0, 3], z in [-1.5, 1.5], y in [0, 2.5], parted by a 0.1 m thick white wall
//   (x in [-0.05, 0.05]) with a door 0.8 m wide and 2 m high centred on z = 0.
//   The left room's floor is saturated red (0.75, 0.03, 0.02), everything else
//   white (0.725, 0.71, 0.68): light bounced off the red floor has to pass the
//   door to tint the right room, a test of multi-bounce transport through an
//   opening. A white (0.8, 0.8, 0.8) amphora scaled 1.5x (0.75 m tall) stands
//   on the right room's floor at (1.5, 0, 0). Camera "Camera" at (2.85, 1.2,
//   1.4), in the right room's corner, aims at (1.0, 0.8, 0.15), between the
//   vase and the door, with yfov 60 degrees: the whole vase and the whole
//   door (and the red floor beyond it) are in frame at 4:3 and wider. No lights.
//
// colour_chart: the 24 patches of a ColorChecker Classic (pipeline/colour_chart:
//   X-Rite's post-2014 Lab values as linear sRGB albedo), 0.05 m squares on a
//   0.06 m pitch, 4 mm in front of a grey wall (0.5, z = 0, 1 x 0.8 m) on a
//   black card (0.03, 2 mm in front), above a grey floor (0.5, 1 x 0.8 m in
//   front of the wall) whose bounce is the chart's indirect light. One
//   directional light ("ChartLight") from the front and 45 degrees above gives
//   the chart's plane pi lx, so a patch's radiance is its albedo. Camera
//   "Camera" 0.9 m in front of the chart's centre, square on, yfov 22 degrees
//   (the chart and a margin of card at 3:2).
#include "io/formats/scene_gen.h"

#include "io/formats/glb_writer.h"
#include "io/formats/image_io.h"
#include "io/formats/scene_textures.h"
#include "pipeline/colour_chart.h"
#include "pipeline/error.h"
#include "pipeline/procedural.h"

#include <glm/gtc/quaternion.hpp>

#include <utility>

namespace vpl {
namespace {

constexpr glm::vec3 kCornellWhite(0.725f, 0.71f, 0.68f);
constexpr glm::vec3 kCornellRed(0.63f, 0.065f, 0.05f);
constexpr glm::vec3 kCornellGreen(0.14f, 0.45f, 0.091f);
constexpr int kVaseSegments = 48;
// Walls, floors and blocks are quantised on a shared 0.5 mm grid so that their
// edges (all on that grid) meet exactly after Draco: no hairline cracks for
// light to leak through. The vase keeps Draco's finer automatic grid.
constexpr float kArchitectureGridM = 0.0005f;

int addMaterial(GlbScene& s, std::string name, const glm::vec3& albedo) {
    GlbMaterial m;
    m.name = std::move(name);
    m.baseColorFactor = glm::vec4(albedo, 1.f);
    s.materials.push_back(std::move(m));
    return int(s.materials.size()) - 1;
}

// A mesh plus the node that places it; returns the node index.
int addMeshNode(GlbScene& s, std::string name, MeshData data, int material,
                const glm::vec3& translation = glm::vec3(0.f), const glm::vec3& scale = glm::vec3(1.f)) {
    s.meshes.push_back(GlbMesh{name, std::move(data), material, kArchitectureGridM});
    GlbNode node;
    node.name = std::move(name);
    node.mesh = int(s.meshes.size()) - 1;
    node.translation = translation;
    node.scale = scale;
    s.nodes.push_back(std::move(node));
    return int(s.nodes.size()) - 1;
}

// A camera at `eye` looking at `target` with +Y up: glTF cameras look down the
// node's -Z, which is what quatLookAt's right-handed convention produces.
void addCamera(GlbScene& s, const glm::vec3& eye, const glm::vec3& target, float yfovDeg) {
    GlbCamera cam;
    cam.name = "Camera";
    cam.yfovRad = glm::radians(yfovDeg);
    cam.znear = 0.05f;
    s.cameras.push_back(cam);
    GlbNode node;
    node.name = "Camera";
    node.translation = eye;
    node.rotation = glm::quatLookAtRH(glm::normalize(target - eye), glm::vec3(0.f, 1.f, 0.f));
    node.camera = int(s.cameras.size()) - 1;
    s.nodes.push_back(std::move(node));
}

MeshData amphora() {
    LatheOptions opt;
    opt.segments = kVaseSegments;
    opt.capStart = true;
    return makeLathe(amphoraProfile(), opt);
}

// A texture of `image` (PNG-encoded into the GLB) with the default sampler; returns its index.
int addTexture(GlbScene& s, std::string name, const ImageRgba8& image) {
    s.images.push_back(GlbImage{std::move(name), "image/png", encodePng(image)});
    GlbTexture t;
    t.image = int(s.images.size()) - 1;
    s.textures.push_back(t);
    return int(s.textures.size()) - 1;
}

GlbScene relicRoom(bool textured) {
    GlbScene s;
    s.generator = textured ? "vplpool scene_gen relic_room_textured" : "vplpool scene_gen relic_room";
    const int white = addMaterial(s, "CornellWhite", kCornellWhite);
    const int red = addMaterial(s, "CornellRed", kCornellRed);
    const int green = addMaterial(s, "CornellGreen", kCornellGreen);
    const int plinth = addMaterial(s, "Plinth", {0.55f, 0.5f, 0.45f});
    const int terracotta = addMaterial(s, "Terracotta", {0.45f, 0.2f, 0.1f});
    int floor = white;
    if (textured) {
        floor = addMaterial(s, "FloorTiles", glm::vec3(1.f));
        s.materials[std::size_t(floor)].baseColorTexture = addTexture(s, "FloorTiles", floorTilesTexture());
        s.materials[std::size_t(plinth)].normalTexture = addTexture(s, "PlinthFlutes", flutedNormalTexture());
    }

    const glm::vec3 lo(-2.f, 0.f, -2.f), hi(2.f, 3.f, 2.f);
    MeshData floorMesh = makeBoxFace(lo, hi, BoxFace::NegY, Facing::Inward);
    if (textured)
        for (glm::vec2& uv : floorMesh.uvs) uv *= 2.f;  // the 4 x 4 tiles twice over: 0.5 m tiles
    addMeshNode(s, "Floor", std::move(floorMesh), floor);
    addMeshNode(s, "Ceiling", makeBoxFace(lo, hi, BoxFace::PosY, Facing::Inward), white);
    addMeshNode(s, "BackWall", makeBoxFace(lo, hi, BoxFace::NegZ, Facing::Inward), white);
    addMeshNode(s, "FrontWall", makeBoxFace(lo, hi, BoxFace::PosZ, Facing::Inward), white);
    addMeshNode(s, "LeftWall", makeBoxFace(lo, hi, BoxFace::NegX, Facing::Inward), red);
    addMeshNode(s, "RightWall", makeBoxFace(lo, hi, BoxFace::PosX, Facing::Inward), green);
    const float plinthHeight = 0.8f;
    addMeshNode(s, "Plinth", makeBox({-0.25f, 0.f, -0.25f}, {0.25f, plinthHeight, 0.25f}), plinth);
    addMeshNode(s, "Vase", amphora(), terracotta, {0.f, plinthHeight, 0.f});
    s.meshes.back().positionGridM = 0.f;  // Draco's automatic grid: ~0.03 mm on a 0.5 m vase
    if (textured) {
        const int lattice = addMaterial(s, "LatticeScreen", glm::vec3(1.f));
        GlbMaterial& m = s.materials[std::size_t(lattice)];
        m.baseColorTexture = addTexture(s, "Lattice", latticeTexture());
        m.alphaMode = AlphaMode::Mask;
        m.doubleSided = true;
        addMeshNode(s, "Screen", makeQuad({-1.3f, 0.f, -0.95f}, {0.85f, 0.f, 0.25f}, {0.f, 1.6f, 0.f}), lattice);
    }
    addCamera(s, {0.f, 1.4f, 1.8f}, {0.f, plinthHeight + 0.25f, 0.f}, 50.f);
    return s;
}

GlbScene relicRoomPlain() { return relicRoom(false); }
GlbScene relicRoomTextured() { return relicRoom(true); }

GlbScene twoRooms() {
    GlbScene s;
    s.generator = "vplpool scene_gen two_rooms";
    const int white = addMaterial(s, "White", kCornellWhite);
    const int red = addMaterial(s, "SaturatedRed", {0.75f, 0.03f, 0.02f});
    const int relic = addMaterial(s, "RelicWhite", {0.8f, 0.8f, 0.8f});

    const float height = 2.5f, halfDepth = 1.5f, width = 3.f;
    const float halfWall = 0.05f, halfDoor = 0.4f, doorHeight = 2.f;

    // Each room: floor, ceiling and three outer walls, all facing in; the
    // shared side at x = 0 is the dividing wall below.
    auto roomShell = [&](float x0, float x1, bool redFloor, const std::string& prefix) {
        const glm::vec3 lo(x0, 0.f, -halfDepth), hi(x1, height, halfDepth);
        const BoxFace outer = x0 < 0.f ? BoxFace::NegX : BoxFace::PosX;
        MeshData shell;
        for (BoxFace f : {BoxFace::PosY, BoxFace::NegZ, BoxFace::PosZ, outer})
            appendMesh(shell, makeBoxFace(lo, hi, f, Facing::Inward));
        MeshData floor = makeBoxFace(lo, hi, BoxFace::NegY, Facing::Inward);
        if (redFloor) {
            addMeshNode(s, prefix + "Floor", std::move(floor), red);
        } else {
            appendMesh(shell, floor);
        }
        addMeshNode(s, prefix + "Shell", std::move(shell), white);
    };
    roomShell(-width, 0.f, true, "LeftRoom");
    roomShell(0.f, width, false, "RightRoom");

    // The dividing wall as three solid blocks (two piers and a lintel), keeping
    // only their faces that can be seen: both room sides, the door's jambs and
    // the lintel's underside.
    MeshData wall;
    const glm::vec3 pierA0(-halfWall, 0.f, -halfDepth), pierA1(halfWall, height, -halfDoor);
    const glm::vec3 pierB0(-halfWall, 0.f, halfDoor), pierB1(halfWall, height, halfDepth);
    const glm::vec3 lintel0(-halfWall, doorHeight, -halfDoor), lintel1(halfWall, height, halfDoor);
    for (BoxFace f : {BoxFace::NegX, BoxFace::PosX, BoxFace::PosZ}) appendMesh(wall, makeBoxFace(pierA0, pierA1, f));
    for (BoxFace f : {BoxFace::NegX, BoxFace::PosX, BoxFace::NegZ}) appendMesh(wall, makeBoxFace(pierB0, pierB1, f));
    for (BoxFace f : {BoxFace::NegX, BoxFace::PosX, BoxFace::NegY}) appendMesh(wall, makeBoxFace(lintel0, lintel1, f));
    addMeshNode(s, "DividingWall", std::move(wall), white);

    const float vaseScale = 1.5f;
    const glm::vec3 vaseBase(1.5f, 0.f, 0.f);
    addMeshNode(s, "Vase", amphora(), relic, vaseBase, glm::vec3(vaseScale));
    s.meshes.back().positionGridM = 0.f;  // Draco's automatic grid: ~0.03 mm on a 0.5 m vase
    addCamera(s, {2.85f, 1.2f, 1.4f}, {1.f, 0.8f, 0.15f}, 60.f);
    return s;
}

GlbScene colourChart() {
    GlbScene s;
    s.generator = "vplpool scene_gen colour_chart";
    const int grey = addMaterial(s, "Grey", glm::vec3(0.5f));
    const int card = addMaterial(s, "Card", glm::vec3(0.03f));
    addMeshNode(s, "Wall", makeQuad({-0.5f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {0.f, 0.8f, 0.f}), grey);
    addMeshNode(s, "Floor", makeQuad({-0.5f, 0.f, 0.8f}, {1.f, 0.f, 0.f}, {0.f, 0.f, -0.8f}), grey);
    const glm::vec2 cardHalf(0.5f * kChartColumns * kChartPitchM + 0.01f, 0.5f * kChartRows * kChartPitchM + 0.01f);
    addMeshNode(s, "Card",
                makeQuad({-cardHalf.x, kChartCentreY - cardHalf.y, 0.5f * kChartPatchZ}, {2.f * cardHalf.x, 0.f, 0.f},
                         {0.f, 2.f * cardHalf.y, 0.f}),
                card);
    const float h = 0.5f * kChartPatchSideM;
    for (int i = 0; i < 24; ++i) {
        const int m = addMaterial(s, colourCheckerPatches()[std::size_t(i)].name, patchAlbedo(i));
        addMeshNode(s, "Patch" + std::to_string(i + 1),
                    makeQuad(patchCentre(i) - glm::vec3(h, h, 0.f), {kChartPatchSideM, 0.f, 0.f},
                             {0.f, kChartPatchSideM, 0.f}),
                    m);
    }
    GlbLight light;
    light.name = "ChartLight";
    light.type = LightType::Directional;
    light.intensity = chartLightIntensityLx();
    s.lights.push_back(light);
    GlbNode lightNode;
    lightNode.name = "ChartLight";
    lightNode.rotation = glm::quatLookAtRH(chartLightDirection(), glm::vec3(0.f, 1.f, 0.f));
    lightNode.light = 0;
    s.nodes.push_back(std::move(lightNode));
    addCamera(s, {0.f, kChartCentreY, 0.9f}, {0.f, kChartCentreY, 0.f}, 22.f);
    return s;
}

using Generator = GlbScene (*)();
const std::vector<std::pair<std::string, Generator>>& generators() {
    static const std::vector<std::pair<std::string, Generator>> list = {
        {"relic_room", &relicRoomPlain},
        {"relic_room_textured", &relicRoomTextured},
        {"two_rooms", &twoRooms},
        {"colour_chart", &colourChart},
    };
    return list;
}

}  // namespace

std::vector<std::string> generatedSceneNames() {
    std::vector<std::string> names;
    for (const auto& [name, gen] : generators()) names.push_back(name);
    return names;
}

std::vector<std::uint8_t> generateSceneGlb(const std::string& name) {
    for (const auto& [known, gen] : generators())
        if (known == name) return writeGlb(gen());
    std::string list;
    for (const auto& [known, gen] : generators()) list += (list.empty() ? "" : ", ") + known;
    throw InputError(SourceLoc{"generated:" + name}, "unknown generated scene '" + name + "'; known: " + list);
}

}  // namespace vpl
