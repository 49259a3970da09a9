// Geometry the renderer must survive: degenerate triangles (repeated indices,
// collinear or coincident corners), zero, missing and non-finite normals,
// non-unit quaternions and mirroring (negative-scale) nodes. Each hard scene
// has a plain twin with the same surfaces described cleanly, and must give
// its image: degenerate triangles cover no pixel and no RSM texel (so the
// images are bit-identical), a flat face without usable normals is shaded
// with its own geometric normal, and the loader's node transforms give what
// the same transforms applied by hand give.
#include "hard_util.h"

#include "io/formats/glb_writer.h"
#include "io/formats/gltf_loader.h"

#include <glm/gtc/quaternion.hpp>

#include <limits>

using namespace vpl;
using namespace vplhard;

namespace {

class HardGeometry : public HardTest {};

Scene plainRoom() {
    Scene scene = closedRoom({-2, 0, -2}, {2, 3, 2}, glm::vec3(0.7f),
                             {{0.63f, 0.065f, 0.05f}, {0.14f, 0.45f, 0.091f}, glm::vec3(0.7f), glm::vec3(0.7f),
                              glm::vec3(0.7f), glm::vec3(0.7f)});
    addMesh(scene, makeBox({-0.75f, 0.f, -0.5f}, {0.25f, 1.f, 0.5f}), addMaterial(scene, glm::vec3(0.5f), "block"), "block");
    return scene;
}

Config roomConfig(RenderMode mode) {
    Config cfg = lookAtConfig({0.3f, 1.6f, 1.9f}, {-0.2f, 0.8f, 0});
    cfg.lights.push_back(spotLight({1.25f, 2.6f, 1.f}, {0, 0, 0}, 40.f, 20, 55));
    cfg.render.mode = mode;
    return cfg;
}

TEST_P(HardGeometry, DegenerateTrianglesChangeNothing) {
    const Scene plain = plainRoom();
    Scene hard = plain;
    for (auto& p : hard.primitives) {
        const auto n = std::uint32_t(p.positions.size());
        const glm::vec3 a = p.positions[0], b = p.positions[1];
        // Collinear corners and three coincident ones, with zero normals, all
        // on the surface's edge (a vertex outside would grow the scene's bounds).
        p.positions.insert(p.positions.end(), {(a + b) * 0.5f, a + (b - a) * 0.25f, b, b, b});
        p.normals.insert(p.normals.end(), 5, glm::vec3(0.f));
        p.uv0.insert(p.uv0.end(), 5, glm::vec2(0.f));
        p.indices.insert(p.indices.end(), {0, 0, 1, 1, 2, 2, 0, n, 1, 0, 1, n + 1, n + 2, n + 3, n + 4, n, n, n});
    }
    recomputeBounds(hard);
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Pooled}) {
        SCOPED_TRACE(toString(mode));
        const Config cfg = roomConfig(mode);
        const auto a = renderChecked(plain, cfg.render, resolveFrames(plain, cfg, 1));
        const auto b = renderChecked(hard, cfg.render, resolveFrames(hard, cfg, 1));
        EXPECT_TRUE(a[0].img.linearRgb == b[0].img.linearRgb) << "L1 " << relativeL1(b[0].img, a[0].img);
        EXPECT_TRUE(a[0].positions == b[0].positions);
        EXPECT_EQ(a[0].img.pool.totalFlux, b[0].img.pool.totalFlux);
    }
}

TEST_P(HardGeometry, FacesWithoutUsableNormalsUseTheirGeometricNormal) {
    const Scene plain = plainRoom();
    Scene hard = plain;
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    // Walls: zero, missing, NaN, infinite, tiny (squares underflow) and partly NaN
    // normals; the block: NaN.
    hard.primitives[0].normals.assign(hard.primitives[0].positions.size(), glm::vec3(0.f));
    hard.primitives[1].normals.clear();
    hard.primitives[2].normals.assign(hard.primitives[2].positions.size(), glm::vec3(nan));
    hard.primitives[3].normals.assign(hard.primitives[3].positions.size(), glm::vec3(inf, 0, -inf));
    hard.primitives[4].normals.assign(hard.primitives[4].positions.size(), glm::vec3(1e-30f, 0, 0));
    hard.primitives[5].normals[0] = glm::vec3(nan, 1, 0);
    hard.primitives[6].normals.assign(hard.primitives[6].positions.size(), glm::vec3(0, nan, 0));
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Pooled}) {
        SCOPED_TRACE(toString(mode));
        const Config cfg = roomConfig(mode);
        const auto a = renderChecked(plain, cfg.render, resolveFrames(plain, cfg, 1));
        const auto b = renderChecked(hard, cfg.render, resolveFrames(hard, cfg, 1));
        const double err = relativeL1(b[0].img, a[0].img);
        std::printf("%s: L1 to the plain room %.6f, VPL flux %.4f vs %.4f\n", toString(mode), err,
                    b[0].img.pool.totalFlux, a[0].img.pool.totalFlux);
        // Face normals from derivatives round differently from the stored ones:
        // measured 6e-5 (0.36 before the geometric-normal fallback).
        EXPECT_LT(err, 5e-4);
        EXPECT_NEAR(b[0].img.pool.totalFlux, a[0].img.pool.totalFlux, 1e-3 * a[0].img.pool.totalFlux);
    }
}

// An asymmetric L of two boxes.
MeshData lShape() {
    MeshData m = makeBox({0.3f, 0.f, -0.4f}, {1.1f, 0.6f, 0.2f});
    appendMesh(m, makeBox({0.3f, 0.6f, -0.4f}, {0.6f, 1.4f, -0.1f}));
    return m;
}

// The room, a mirrored L, a block turned by `blockTurn`, a spot on a node and a
// camera node. `hard`: the mirror and the turns are node transforms with
// non-unit quaternions; otherwise the L is mirrored by hand and quaternions are unit.
GlbScene nodeScene(bool hard) {
    GlbScene s;
    s.materials = {{"white", glm::vec4(0.7f, 0.7f, 0.7f, 1)}, {"red", glm::vec4(0.6f, 0.1f, 0.1f, 1)},
                   {"blue", glm::vec4(0.1f, 0.2f, 0.7f, 1)}};
    MeshData mirrored = lShape();
    if (!hard) transformMesh(mirrored, glm::scale(glm::mat4(1.f), glm::vec3(-1, 1, 1)));
    s.meshes = {{"room", makeBox({-2, 0, -2}, {2, 3, 2}, Facing::Inward), 0},
                {"l", hard ? lShape() : mirrored, 1},
                {"block", makeBox({-0.3f, 0.f, -0.3f}, {0.3f, 0.5f, 0.3f}), 2}};
    s.lights = {{"spot", LightType::Spot, glm::vec3(1.f), 40.f, 0.f, glm::radians(25.f), glm::radians(55.f)}};
    s.cameras = {{"cam", glm::radians(60.f)}};
    const float k = hard ? 3.f : 1.f;  // a non-unit quaternion means the same rotation, normalised
    const glm::quat blockTurn = glm::angleAxis(glm::radians(35.f), glm::vec3(0, 1, 0));
    const glm::quat spotDown = glm::angleAxis(glm::radians(-70.f), glm::vec3(1, 0, 0));
    const glm::vec3 eye(0.4f, 1.6f, 1.9f);
    const glm::quat camLook = glm::quatLookAtRH(glm::normalize(glm::vec3(-0.1f, 0.8f, 0) - eye), glm::vec3(0, 1, 0));
    GlbNode room{"room"};
    room.mesh = 0;
    GlbNode l{"l"};
    l.mesh = 1;
    if (hard) l.scale = glm::vec3(-1, 1, 1);
    GlbNode block{"block"};
    block.mesh = 2;
    block.translation = glm::vec3(1.f, 0, 0.9f);
    block.rotation = blockTurn * k;
    GlbNode spot{"spot"};
    spot.light = 0;
    spot.translation = glm::vec3(0.2f, 2.8f, 1.2f);
    spot.rotation = spotDown * (hard ? 0.25f : 1.f);
    GlbNode cam{"cam"};
    cam.camera = 0;
    cam.translation = eye;
    cam.rotation = camLook * k;
    s.nodes = {room, l, block, spot, cam};
    return s;
}

TEST_P(HardGeometry, MirroredNodesAndNonUnitQuaternionsMatchTheirPlainTwin) {
    GlbWriteOptions raw;
    raw.draco = false;  // bit-exact attributes, so the twins hold the same numbers
    const Scene plain = loadGlbFromMemory(writeGlb(nodeScene(false), raw), "plain.glb");
    const Scene hard = loadGlbFromMemory(writeGlb(nodeScene(true), raw), "hard.glb");
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Pooled}) {
        SCOPED_TRACE(toString(mode));
        Config cfg = lookAtConfig({}, {});
        cfg.camera = CameraSpec();  // the scene's camera
        cfg.gltfLights = true;
        cfg.render.mode = mode;
        const auto setupsPlain = resolveFrames(plain, cfg, 1), setupsHard = resolveFrames(hard, cfg, 1);
        ASSERT_EQ(setupsHard[0].lights.size(), 1u);
        EXPECT_NEAR(glm::length(setupsHard[0].lights[0].direction), 1.f, 1e-6f);
        EXPECT_LT(glm::length(setupsHard[0].lights[0].direction - setupsPlain[0].lights[0].direction), 1e-5f);
        const auto a = renderChecked(plain, cfg.render, setupsPlain);
        const auto b = renderChecked(hard, cfg.render, setupsHard);
        const double err = relativeL1(b[0].img, a[0].img);
        std::printf("%s: L1 to the plain twin %.6f\n", toString(mode), err);
        EXPECT_LT(err, 1e-4);  // measured 0
        // The mirrored L stands at x < 0 and is seen there.
        int red = 0;
        for (int i = 0; i < kSize * kSize; ++i)
            red += b[0].positions[std::size_t(i) * 4 + 3] != 0.f && b[0].positions[std::size_t(i) * 4] < -0.3f &&
                   b[0].positions[std::size_t(i) * 4 + 1] > 0.05f && b[0].positions[std::size_t(i) * 4 + 1] < 1.35f &&
                   std::abs(b[0].positions[std::size_t(i) * 4 + 2]) < 0.45f;
        EXPECT_GT(red, 50);
    }
}

VPL_HARD_BOTH_BACKENDS(HardGeometry);

}  // namespace
