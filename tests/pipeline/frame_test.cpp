// Frame resolution on hand-built scenes: cameras (look-at, automatic, glTF by
// name, orthographic, animated), lights (glTF nodes, overrides, config paths,
// the automatic key light) and the errors that name the config's location.
#include "pipeline/frame.h"
#include "pipeline/studio_rig.h"

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace vpl {
namespace {

constexpr float kPi = 3.14159265358979f;

glm::vec3 ndcOf(const FrameCamera& cam, const glm::vec3& world) {
    glm::vec4 clip = cam.clipFromView * cam.viewFromWorld * glm::vec4(world, 1.f);
    return glm::vec3(clip) / clip.w;
}

bool insideNdc(const glm::vec3& ndc) {
    return std::fabs(ndc.x) <= 1.f && std::fabs(ndc.y) <= 1.f && std::fabs(ndc.z) <= 1.f;
}

// A 2 m box away from the origin, so an implementation that ignores the bounds'
// centre (or uses the origin) fails.
Scene boxScene() {
    Scene scene;
    scene.sourcePath = "test.glb";
    scene.bounds.extend(glm::vec3(2.f, 0.f, -4.f));
    scene.bounds.extend(glm::vec3(4.f, 2.f, -2.f));
    return scene;
}

SourceLoc configLoc(int line, int column) { return SourceLoc{"test.yaml", line, column, {}}; }

int addNode(Scene& scene, const std::string& name, glm::vec3 translation, glm::quat rotation = {1, 0, 0, 0}) {
    Node n;
    n.name = name;
    n.translation = translation;
    n.rotation = rotation;
    scene.nodes.push_back(n);
    scene.rootNodes.push_back(int(scene.nodes.size()) - 1);
    return int(scene.nodes.size()) - 1;
}

void addCamera(Scene& scene, const std::string& name, int node, bool perspective = true) {
    Camera c;
    c.name = name;
    c.node = node;
    c.perspective = perspective;
    c.yfovRad = 0.6f;
    c.znear = 0.1f;
    c.zfar = 0.f;  // infinite: a finite far must come from the bounds
    c.xmag = 3.f;
    c.ymag = 2.f;
    scene.nodes[std::size_t(node)].camera = int(scene.cameras.size());
    scene.cameras.push_back(c);
}

void addSpot(Scene& scene, const std::string& name, int node, float intensity) {
    Light l;
    l.name = name;
    l.type = LightType::Spot;
    l.intensity = intensity;
    l.innerConeRad = 0.2f;
    l.outerConeRad = 0.5f;
    l.node = node;
    scene.nodes[std::size_t(node)].light = int(scene.lights.size());
    scene.lights.push_back(l);
}

TEST(Frame, LookAtMatrices) {
    Scene scene = boxScene();
    Config config;
    config.camera.kind = CameraSpec::Kind::LookAt;
    config.camera.position = {3.f, 1.f, 6.f};
    config.camera.target = {3.f, 1.f, -3.f};
    config.camera.yfovRad = 0.7f;
    config.width = 200;
    config.height = 100;
    FrameSetup f = resolveFrame(scene, config, 0);
    EXPECT_EQ(f.camera.position, config.camera.position);
    // The target is straight ahead: view space (0, 0, -9), image centre.
    glm::vec4 v = f.camera.viewFromWorld * glm::vec4(config.camera.target, 1.f);
    EXPECT_NEAR(glm::distance(glm::vec3(v), glm::vec3(0, 0, -9)), 0.f, 1e-4f);
    glm::vec3 centre = ndcOf(f.camera, scene.bounds.center());
    EXPECT_NEAR(centre.x, 0.f, 1e-5f);
    EXPECT_NEAR(centre.y, 0.f, 1e-5f);
    // +X world is image right and +Y is image up for this un-rotated camera.
    EXPECT_GT(ndcOf(f.camera, {3.5f, 1.f, -3.f}).x, 0.f);
    EXPECT_GT(ndcOf(f.camera, {3.f, 1.5f, -3.f}).y, 0.f);
    // Output aspect 2:1 gives the standard GL perspective matrix.
    glm::mat4 expected = glm::perspective(0.7f, 2.f, f.camera.znear, f.camera.zfar);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(f.camera.clipFromView[c][r], expected[c][r], 1e-6f);
    // The planes enclose the bounds: every corner has depth inside -1..1.
    for (int i = 0; i < 8; ++i) {
        glm::vec3 corner((i & 1) ? 4.f : 2.f, (i & 2) ? 2.f : 0.f, (i & 4) ? -2.f : -4.f);
        float z = ndcOf(f.camera, corner).z;
        EXPECT_GT(z, -1.f);
        EXPECT_LT(z, 1.f);
    }
    EXPECT_TRUE(f.camera.perspective);
}

TEST(Frame, LookAtHonoursNearFarAndRefusesTargetAtPosition) {
    Scene scene = boxScene();
    Config config;
    config.camera.kind = CameraSpec::Kind::LookAt;
    config.camera.position = {0.f, 0.f, 5.f};
    config.camera.target = {0.f, 0.f, 0.f};
    config.camera.znear = 0.5f;
    config.camera.zfar = 50.f;
    FrameSetup f = resolveFrame(scene, config, 0);
    EXPECT_FLOAT_EQ(f.camera.znear, 0.5f);
    EXPECT_FLOAT_EQ(f.camera.zfar, 50.f);

    config.camera.target = config.camera.position;
    config.camera.where = configLoc(3, 5);
    try {
        resolveFrame(scene, config, 0);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 3);
        EXPECT_EQ(e.where().column, 5);
    }
}

// An up vector parallel to the view direction falls back to another axis instead of NaN.
TEST(Frame, LookAtStraightDownIsFinite) {
    Scene scene = boxScene();
    Config config;
    config.camera.kind = CameraSpec::Kind::LookAt;
    config.camera.position = {3.f, 10.f, -3.f};
    config.camera.target = {3.f, 0.f, -3.f};
    FrameSetup f = resolveFrame(scene, config, 0);
    glm::vec3 c = ndcOf(f.camera, {3.f, 1.f, -3.f});
    EXPECT_NEAR(c.x, 0.f, 1e-5f);
    EXPECT_NEAR(c.y, 0.f, 1e-5f);
}

TEST(Frame, AutoCameraFramesBounds) {
    for (auto [w, h] : {std::pair{256, 256}, std::pair{320, 180}, std::pair{100, 300}}) {
        Scene scene = boxScene();
        Config config;
        config.width = w;
        config.height = h;
        FrameSetup f = resolveFrame(scene, config, 0);
        glm::vec3 centre = ndcOf(f.camera, scene.bounds.center());
        EXPECT_NEAR(centre.x, 0.f, 1e-5f) << w << "x" << h;
        EXPECT_NEAR(centre.y, 0.f, 1e-5f) << w << "x" << h;
        // Front and above: the camera is at +Z and +Y of the centre.
        EXPECT_GT(f.camera.position.z, scene.bounds.center().z);
        EXPECT_GT(f.camera.position.y, scene.bounds.center().y);
        for (int i = 0; i < 8; ++i) {
            glm::vec3 corner((i & 1) ? 4.f : 2.f, (i & 2) ? 2.f : 0.f, (i & 4) ? -2.f : -4.f);
            EXPECT_TRUE(insideNdc(ndcOf(f.camera, corner))) << "corner " << i << " at " << w << "x" << h;
        }
    }
}

TEST(Frame, AutoCameraUsesFirstGltfCamera) {
    Scene scene = boxScene();
    addCamera(scene, "First", addNode(scene, "cam1", {3.f, 1.f, 8.f}));
    addCamera(scene, "Second", addNode(scene, "cam2", {-9.f, 0.f, 0.f}));
    Config config;
    FrameSetup f = resolveFrame(scene, config, 0);
    EXPECT_EQ(f.camera.position, glm::vec3(3.f, 1.f, 8.f));
}

TEST(Frame, GltfCameraByName) {
    Scene scene = boxScene();
    addCamera(scene, "Other", addNode(scene, "other", {100.f, 0.f, 0.f}));
    // Turned 90 degrees about +Y: glTF cameras look down their -Z, which is now world -X.
    int node = addNode(scene, "camnode", {10.f, 1.f, -3.f}, glm::angleAxis(kPi / 2.f, glm::vec3(0, 1, 0)));
    addCamera(scene, "Main", node);
    Config config;
    config.camera.kind = CameraSpec::Kind::Gltf;
    config.camera.gltfName = "Main";
    config.width = 300;
    config.height = 150;
    FrameSetup f = resolveFrame(scene, config, 0);
    EXPECT_NEAR(glm::distance(f.camera.position, glm::vec3(10.f, 1.f, -3.f)), 0.f, 1e-5f);
    glm::vec3 c = ndcOf(f.camera, scene.bounds.center());
    EXPECT_NEAR(c.x, 0.f, 1e-5f);
    EXPECT_NEAR(c.y, 0.f, 1e-5f);
    // The glTF yfov with the output's aspect (not the camera's).
    glm::mat4 expected = glm::perspective(0.6f, 2.f, f.camera.znear, f.camera.zfar);
    EXPECT_NEAR(f.camera.clipFromView[0][0], expected[0][0], 1e-6f);
    EXPECT_NEAR(f.camera.clipFromView[1][1], expected[1][1], 1e-6f);
    EXPECT_FLOAT_EQ(f.camera.znear, 0.1f);
    // Infinite glTF zfar: a finite far past the farthest corner (sqrt(8^2+1^2+1^2) ~ 8.12 away).
    EXPECT_GT(f.camera.zfar, 8.12f);
    EXPECT_LT(f.camera.zfar, 20.f);
}

TEST(Frame, GltfCameraMissingNameIsInputErrorAtSpec) {
    Scene scene = boxScene();
    addCamera(scene, "Main", addNode(scene, "camnode", {0.f, 0.f, 5.f}));
    Config config;
    config.camera.kind = CameraSpec::Kind::Gltf;
    config.camera.gltfName = "Nope";
    config.camera.where = configLoc(4, 9);
    try {
        validateConfigAgainstScene(scene, config);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, "test.yaml");
        EXPECT_EQ(e.where().line, 4);
        EXPECT_EQ(e.where().column, 9);
        EXPECT_NE(e.message().find("'Main'"), std::string::npos) << e.message();
    }
}

TEST(Frame, OrthographicGltfCamera) {
    Scene scene = boxScene();
    addCamera(scene, "Ortho", addNode(scene, "o", {3.f, 1.f, 10.f}), false);
    Config config;
    config.camera.kind = CameraSpec::Kind::Gltf;
    config.camera.gltfName = "Ortho";
    config.width = 400;
    config.height = 200;
    FrameSetup f = resolveFrame(scene, config, 0);
    EXPECT_FALSE(f.camera.perspective);
    // ymag 2 kept, xmag widened to 4 for the 2:1 output: (3+4, 1+2) is the top-right corner.
    glm::vec3 corner = ndcOf(f.camera, {7.f, 3.f, -3.f});
    EXPECT_NEAR(corner.x, 1.f, 1e-5f);
    EXPECT_NEAR(corner.y, 1.f, 1e-5f);
}

TEST(Frame, AnimatedCameraNodeMoves) {
    Scene scene = boxScene();
    int node = addNode(scene, "camnode", {0.f, 1.f, 5.f});
    addCamera(scene, "Cam", node);
    Animation a;
    a.samplers.push_back(AnimationSampler{Interpolation::Linear, {0.f, 2.f},
                                          {glm::vec4(0, 1, 5, 0), glm::vec4(4, 1, 5, 0)}});
    a.channels.push_back(AnimationChannel{0, node, AnimationPath::Translation});
    scene.animations.push_back(a);
    Config config;
    config.frames.fps = 10.f;
    EXPECT_NEAR(glm::distance(resolveFrame(scene, config, 10).camera.position, glm::vec3(2, 1, 5)), 0.f, 1e-5f);
    FrameSetup f = resolveFrame(scene, config, 40);  // t = 4 s, clamped to the last key
    EXPECT_FLOAT_EQ(f.timeSec, 4.f);
    EXPECT_NEAR(glm::distance(f.camera.position, glm::vec3(4, 1, 5)), 0.f, 1e-5f);
}

// The light hangs below an animated parent and is rotated to point down.
TEST(Frame, AnimatedLightNodeMovesItsLight) {
    Scene scene = boxScene();
    int parent = addNode(scene, "rig", {0.f, 0.f, 0.f});
    int node = addNode(scene, "lightnode", {0.f, 3.f, 0.f}, glm::angleAxis(-kPi / 2.f, glm::vec3(1, 0, 0)));
    scene.rootNodes.pop_back();
    scene.nodes[std::size_t(node)].parent = parent;
    scene.nodes[std::size_t(parent)].children.push_back(node);
    addSpot(scene, "Spot", node, 30.f);
    Animation a;
    a.samplers.push_back(AnimationSampler{Interpolation::Linear, {0.f, 1.f},
                                          {glm::vec4(0, 0, 0, 0), glm::vec4(2, 0, 0, 0)}});
    a.channels.push_back(AnimationChannel{0, parent, AnimationPath::Translation});
    scene.animations.push_back(a);
    Config config;
    config.frames.fps = 24.f;

    FrameSetup f0 = resolveFrame(scene, config, 0);
    FrameSetup f12 = resolveFrame(scene, config, 12);
    ASSERT_EQ(f0.lights.size(), 1u);
    EXPECT_EQ(f0.lights[0].name, "Spot");
    EXPECT_EQ(f0.lights[0].type, LightType::Spot);
    EXPECT_FLOAT_EQ(f0.lights[0].intensity, 30.f);
    EXPECT_NEAR(glm::distance(f0.lights[0].position, glm::vec3(0, 3, 0)), 0.f, 1e-5f);
    EXPECT_NEAR(glm::distance(f12.lights[0].position, glm::vec3(1, 3, 0)), 0.f, 1e-5f);
    // -Z rotated -90 degrees about X points down.
    EXPECT_NEAR(glm::distance(f12.lights[0].direction, glm::vec3(0, -1, 0)), 0.f, 1e-5f);
}

TEST(Frame, LightOverrideAndPath) {
    Scene scene = boxScene();
    addSpot(scene, "Spot", addNode(scene, "s", {0.f, 3.f, 0.f}), 30.f);
    addSpot(scene, "Fill", addNode(scene, "f", {1.f, 3.f, 0.f}), 5.f);

    LightSpec over;
    over.name = "Spot";
    over.overridesGltf = true;
    over.intensity = 40.f;
    over.target = glm::vec3(3.f, 0.f, -3.f);
    over.path.position.interpolation = Interpolation::Linear;
    over.path.position.timesSec = {0.f, 1.f};
    over.path.position.values = {glm::vec3(0, 3, 0), glm::vec3(6, 3, 0)};
    over.path.intensity.timesSec = {0.f, 1.f};
    over.path.intensity.values = {40.f, 80.f};

    LightSpec added;
    added.name = "key";
    added.type = LightType::Point;
    added.position = glm::vec3(0.f, 5.f, 0.f);
    added.color = glm::vec3(1.f, 0.5f, 0.25f);
    added.intensity = 12.f;

    Config config;
    config.frames.fps = 2.f;
    config.lights = {over, added};
    FrameSetup f = resolveFrame(scene, config, 1);  // t = 0.5 s
    ASSERT_EQ(f.lights.size(), 3u);
    const FrameLight& spot = f.lights[0];
    EXPECT_EQ(spot.name, "Spot");
    EXPECT_NEAR(glm::distance(spot.position, glm::vec3(3, 3, 0)), 0.f, 1e-5f);
    EXPECT_FLOAT_EQ(spot.intensity, 60.f);
    // Aimed at the static target from the path's position.
    EXPECT_NEAR(glm::distance(spot.direction, glm::normalize(glm::vec3(0, -3, -3))), 0.f, 1e-5f);
    EXPECT_FLOAT_EQ(spot.outerConeRad, 0.5f);  // unset fields keep the glTF's
    EXPECT_EQ(f.lights[1].name, "Fill");
    EXPECT_FLOAT_EQ(f.lights[1].intensity, 5.f);
    EXPECT_EQ(f.lights[2].name, "key");
    EXPECT_EQ(f.lights[2].type, LightType::Point);
    EXPECT_EQ(f.lights[2].color, glm::vec3(1.f, 0.5f, 0.25f));
    EXPECT_FLOAT_EQ(f.lights[2].intensity, 12.f);

    // gltf_lights: false drops the glTF lights that are not overridden.
    config.gltfLights = false;
    f = resolveFrame(scene, config, 1);
    ASSERT_EQ(f.lights.size(), 2u);
    EXPECT_EQ(f.lights[0].name, "Spot");
    EXPECT_EQ(f.lights[1].name, "key");
}

TEST(Frame, PathTargetAndDirectionTracks) {
    Scene scene = boxScene();
    LightSpec spot;
    spot.name = "sweep";
    spot.type = LightType::Spot;
    spot.path.position.interpolation = Interpolation::CatmullRom;
    spot.path.position.timesSec = {0.f, 1.f, 2.f};
    spot.path.position.values = {glm::vec3(-2, 3, 1), glm::vec3(0, 3.5f, 1), glm::vec3(2, 3, 1)};
    spot.path.target.timesSec = {0.f};
    spot.path.target.values = {glm::vec3(0, 1, 0)};
    spot.path.color.timesSec = {0.f, 2.f};
    spot.path.color.values = {glm::vec3(1, 0, 0), glm::vec3(0, 0, 1)};
    Config config;
    config.frames.fps = 1.f;
    config.lights = {spot};
    for (int frame : {0, 1, 2}) {
        FrameLight l = resolveFrame(scene, config, frame).lights.at(0);
        glm::vec3 expectedPos = spot.path.position.values[std::size_t(frame)];
        EXPECT_NEAR(glm::distance(l.position, expectedPos), 0.f, 1e-5f);
        EXPECT_NEAR(glm::length(l.direction), 1.f, 1e-6f);
        EXPECT_NEAR(glm::distance(l.direction, glm::normalize(glm::vec3(0, 1, 0) - expectedPos)), 0.f, 1e-5f);
    }
    EXPECT_NEAR(glm::distance(resolveFrame(scene, config, 1).lights[0].color, glm::vec3(0.5f, 0, 0.5f)), 0.f, 1e-6f);

    // A direction track replaces aiming; it is normalized.
    spot.path.target = {};
    spot.path.direction.timesSec = {0.f};
    spot.path.direction.values = {glm::vec3(0, -2, 0)};
    config.lights = {spot};
    EXPECT_EQ(resolveFrame(scene, config, 0).lights[0].direction, glm::vec3(0, -1, 0));
}

TEST(Frame, MissingLightNameIsInputErrorAtSpec) {
    Scene scene = boxScene();
    addSpot(scene, "Spot", addNode(scene, "s", {0.f, 3.f, 0.f}), 30.f);
    LightSpec over;
    over.name = "Spott";
    over.overridesGltf = true;
    over.where = configLoc(7, 11);
    Config config;
    config.lights = {over};
    try {
        validateConfigAgainstScene(scene, config);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 7);
        EXPECT_EQ(e.where().column, 11);
        EXPECT_NE(e.message().find("'Spot'"), std::string::npos) << e.message();
    }
}

TEST(Frame, NewLightWithoutTypeIsInputError) {
    Scene scene = boxScene();
    LightSpec spec;
    spec.name = "untyped";
    spec.where = configLoc(2, 3);
    Config config;
    config.lights = {spec};
    EXPECT_THROW(resolveFrame(scene, config, 0), InputError);
}

// A path that passes through its static target at t=1 only: validation resolves
// every frame, so the error comes before rendering, at the spec's location.
TEST(Frame, ValidateCatchesPathThroughTarget) {
    Scene scene = boxScene();
    LightSpec spot;
    spot.name = "bad";
    spot.type = LightType::Spot;
    spot.target = glm::vec3(0.f);
    spot.path.position.timesSec = {0.f, 2.f};
    spot.path.position.values = {glm::vec3(-1, 0, 0), glm::vec3(1, 0, 0)};
    spot.where = configLoc(9, 5);
    Config config;
    config.frames = {0, 2, 1.f};
    config.lights = {spot};
    EXPECT_NO_THROW(resolveFrame(scene, config, 0));
    try {
        validateConfigAgainstScene(scene, config);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 9);
        EXPECT_NE(e.message().find("t=1"), std::string::npos) << e.message();
    }
}

// The longest ranges take seconds to check, so Ctrl-C is heard meanwhile: a
// stop asked for part way ends the check there, with the rest unchecked (the
// bad light at the last frame is never reached).
TEST(Frame, ValidateStopsWhenAStopIsRequested) {
    Scene scene = boxScene();
    LightSpec spot;
    spot.name = "bad";
    spot.type = LightType::Spot;
    spot.target = glm::vec3(0.f);
    spot.path.position.timesSec = {0.f, 1000.f};
    spot.path.position.values = {glm::vec3(-1, 0, 0), glm::vec3(0, 0, 0)};  // on its target at the last frame
    Config config;
    config.frames = {0, 1000000, 1000.f};
    config.lights = {spot};
    int asked = 0;
    EXPECT_FALSE(validateConfigAgainstScene(scene, config, [&] { return ++asked > 2; }));
    EXPECT_EQ(asked, 3);
    // Without a stop the whole range is checked.
    EXPECT_THROW(validateConfigAgainstScene(scene, config, [] { return false; }), InputError);
    config.frames = {0, 100, 1000.f};
    EXPECT_TRUE(validateConfigAgainstScene(scene, config, [] { return false; }));
}

TEST(Frame, OverrideConeBeyondGltfOuterIsInputError) {
    Scene scene = boxScene();
    addSpot(scene, "Spot", addNode(scene, "s", {0.f, 3.f, 0.f}), 30.f);  // outer 0.5 rad
    LightSpec over;
    over.name = "Spot";
    over.overridesGltf = true;
    over.innerConeRad = 0.7f;
    Config config;
    config.lights = {over};
    EXPECT_THROW(validateConfigAgainstScene(scene, config), InputError);
}

// The studio rig (pipeline/studio_rig.h) lights a frame that has no light:
// key, fill and rim, each aimed at the bounds' centre from twice the radius,
// its cone covering the bounding sphere, at the illuminance its role gives.
TEST(Frame, TheStudioRigLightsAFrameWithoutLights) {
    Scene scene = boxScene();
    Config config;
    FrameSetup f = resolveFrame(scene, config, 0);
    // The three spots, then the dim uniform environment's directional lights.
    ASSERT_EQ(f.lights.size(), 3u + std::size_t(kStudioEnvironmentLights));
    const glm::vec3 centre = scene.bounds.center();
    const float lux[3] = {kStudioKeyLux, kStudioFillLux, kStudioRimLux};
    const char* names[3] = {"auto_key", "auto_fill", "auto_rim"};
    for (int i = 0; i < 3; ++i) {
        const FrameLight& l = f.lights[std::size_t(i)];
        EXPECT_EQ(l.name, names[i]);
        EXPECT_EQ(l.type, LightType::Spot);
        EXPECT_NEAR(glm::distance(l.direction, glm::normalize(centre - l.position)), 0.f, 1e-5f) << names[i];
        const float d = glm::distance(l.position, centre);
        EXPECT_NEAR(d, 2.f * scene.bounds.radius(), 1e-4f * d) << names[i];
        EXPECT_NEAR(l.intensity / (d * d), lux[i], 1e-3f) << names[i];
        EXPECT_GE(l.outerConeRad, std::asin(scene.bounds.radius() / d)) << names[i];
        EXPECT_LE(l.innerConeRad, l.outerConeRad) << names[i];
    }
    // The automatic camera looks along -Z from +Z: the key above, in front and to
    // the right; the fill in front and to the left, lower; the rim above and behind.
    const FrameLight &key = f.lights[0], &fill = f.lights[1], &rim = f.lights[2];
    EXPECT_GT(key.position.y, scene.bounds.max.y);
    EXPECT_GT(key.position.z, centre.z);
    EXPECT_GT(key.position.x, centre.x);
    EXPECT_GT(fill.position.z, centre.z);
    EXPECT_LT(fill.position.x, centre.x);
    EXPECT_LT(fill.position.y, key.position.y);
    EXPECT_LT(rim.position.z, centre.z);
    EXPECT_GT(rim.position.y, centre.y + scene.bounds.radius());
    // Pi lux from the key: a surface facing it shows radiance equal to its albedo.
    EXPECT_NEAR(kStudioKeyLux, 3.14159265f, 1e-6f);
    EXPECT_LT(kStudioFillLux, kStudioKeyLux);
    // The environment: uniform kStudioEnvironmentRadiance, the same radiance the
    // reference integrates; its lights carry its whole power (4 pi L of
    // irradiance, summed over the lights), whatever their count.
    ASSERT_TRUE(f.environment);
    EXPECT_EQ(f.environment, studioEnvironment());
    EXPECT_EQ(f.environment->uniformRadiance(), glm::vec3(kStudioEnvironmentRadiance));
    glm::vec3 power(0.f);
    for (std::size_t i = 3; i < f.lights.size(); ++i) {
        const FrameLight& l = f.lights[i];
        EXPECT_TRUE(l.environment && !l.studio && l.type == LightType::Directional) << l.name;
        power += l.intensity * l.color;
    }
    EXPECT_NEAR(power.y, 4.f * 3.14159265f * kStudioEnvironmentRadiance, 1e-4f);
    EXPECT_NEAR(power.x, power.z, 1e-6f);
    config.render.environmentLights = 20;  // chosen: every environment's count, the rig's too
    EXPECT_EQ(resolveFrame(scene, config, 0).lights.size(), 23u);
}

// lights: studio asks for the rig over the file's own lights (gltf_lights decides
// whether those stay) and the config's none.
TEST(Frame, LightsStudioAddsTheRigAfterTheFilesLights) {
    Scene scene = boxScene();
    Light sun;
    sun.name = "Sun";
    sun.type = LightType::Directional;
    sun.intensity = 2.f;
    scene.lights.push_back(sun);
    Config config;
    config.studioLights = true;
    const FrameSetup f = resolveFrame(scene, config, 0);
    const std::size_t rig = 3u + std::size_t(kStudioEnvironmentLights);
    ASSERT_EQ(f.lights.size(), 1u + rig);
    EXPECT_EQ(f.lights[0].name, "Sun");
    EXPECT_EQ(f.lights[1].name, "auto_key");
    EXPECT_EQ(f.lights[3].name, "auto_rim");
    EXPECT_EQ(f.lights[4].name, "env_0");
    config.gltfLights = false;
    EXPECT_EQ(resolveFrame(scene, config, 0).lights.size(), rig);
    config.studioLights = false;
    config.gltfLights = true;
    const FrameSetup alone = resolveFrame(scene, config, 0);
    EXPECT_EQ(alone.lights.size(), 1u);  // the file's light alone: no rig, no environment
    EXPECT_FALSE(alone.environment);
    // A scene's own environment replaces the rig's: lights: studio adds the spots alone.
    scene.environment = std::make_shared<const Environment>(Environment::uniform(glm::vec3(0.5f)));
    config.studioLights = true;
    const FrameSetup own = resolveFrame(scene, config, 0);
    EXPECT_EQ(own.environment, scene.environment);
    EXPECT_EQ(own.lights.size(), 4u + std::size_t(kDefaultEnvironmentLights));
}

// The automatic camera frames the bounding sphere at any aspect ratio: its
// silhouette spans kAutoFrameFill of the narrower side, centred, a margin of
// (1 - kAutoFrameFill) / 2 at each edge of that side.
TEST(Frame, TheAutomaticCameraFramesTheBoundingSphereWithAMargin) {
    Scene scene = boxScene();
    const glm::vec3 centre = scene.bounds.center();
    const float radius = scene.bounds.radius();
    for (auto [w, h] : {std::pair{256, 256}, std::pair{512, 256}, std::pair{128, 384}}) {
        Config config;
        config.width = w;
        config.height = h;
        const FrameSetup f = resolveFrame(scene, config, 0);
        const glm::vec3 eye = f.camera.position;
        const float d = glm::length(centre - eye);
        // The silhouette's angular radius, and its extent on the image plane in NDC of each side.
        const float tanAlpha = std::tan(std::asin(radius / d));
        const float tanHalfY = 1.f / f.camera.clipFromView[1][1], tanHalfX = 1.f / f.camera.clipFromView[0][0];
        const float extentY = tanAlpha / tanHalfY, extentX = tanAlpha / tanHalfX;
        EXPECT_NEAR(std::max(extentX, extentY), kAutoFrameFill, 1e-4f) << w << "x" << h;
        // The centre projects to the frame's centre.
        const glm::vec4 c = f.camera.clipFromView * f.camera.viewFromWorld * glm::vec4(centre, 1.f);
        EXPECT_NEAR(c.x / c.w, 0.f, 1e-5f);
        EXPECT_NEAR(c.y / c.w, 0.f, 1e-5f);
    }
}

// The automatic key follows the camera's view: a camera looking along +Z (from
// the scene's -Z side, as the Khronos Duck's does) gets its key on its own side,
// above and to its right, as the automatic camera (looking along -Z) has it;
// the exact offset of the automatic camera's key is kept for it.
TEST(Frame, AutomaticKeyLightStandsOnTheCamerasSide) {
    Scene scene = boxScene();
    const glm::vec3 centre = scene.bounds.center();
    Config fromBehind;
    fromBehind.camera.kind = CameraSpec::Kind::LookAt;
    fromBehind.camera.position = centre + glm::vec3(0.f, 1.f, -6.f) * scene.bounds.radius();
    fromBehind.camera.target = centre;
    const FrameSetup f = resolveFrame(scene, fromBehind, 0);
    ASSERT_EQ(f.lights.size(), 3u + std::size_t(kStudioEnvironmentLights));
    const FrameLight& l = f.lights[0];
    EXPECT_LT(l.position.z, centre.z) << "on the camera's side, not behind the object";
    EXPECT_GT(f.lights[2].position.z, centre.z) << "the rim behind the object, seen from this camera";
    EXPECT_GT(l.position.y, scene.bounds.max.y);
    EXPECT_LT(l.position.x, centre.x) << "to the camera's right, which is -X looking along +Z";
    EXPECT_NEAR(glm::distance(l.direction, glm::normalize(centre - l.position)), 0.f, 1e-5f);
    // The automatic camera's key: the offset (0.35, 1, 0.8) at twice the radius, exactly.
    const FrameLight key = resolveFrame(scene, Config{}, 0).lights.at(0);
    EXPECT_EQ(key.position, centre + glm::normalize(glm::vec3(0.35f, 1.f, 0.8f)) * (2.f * scene.bounds.radius()));
    // Seen from above, straight down, the key stays where it always was.
    Config above = fromBehind;
    above.camera.position = centre + glm::vec3(0.f, 6.f, 0.f) * scene.bounds.radius();
    above.camera.up = {0.f, 0.f, -1.f};
    above.camera.upGiven = true;
    EXPECT_EQ(resolveFrame(scene, above, 0).lights.at(0).position, key.position);
}

// A camera inside the bounds (a room): the automatic light comes from just
// above the camera and looks where it looks, so it lights what the camera
// sees instead of the outside of the walls.
TEST(Frame, AutomaticKeyLightInsideARoomRidesWithTheCamera) {
    Scene scene = boxScene();
    Config config;
    config.camera.kind = CameraSpec::Kind::LookAt;
    config.camera.position = scene.bounds.center() + glm::vec3(0.f, 0.f, 0.3f) * scene.bounds.size();
    config.camera.target = scene.bounds.center();
    FrameSetup f = resolveFrame(scene, config, 0);
    ASSERT_EQ(f.lights.size(), 1u + std::size_t(kStudioEnvironmentLights));  // the key, then the environment's
    const FrameLight& l = f.lights[0];
    EXPECT_EQ(l.name, "auto_key");
    EXPECT_LT(glm::distance(l.position, f.camera.position), 0.1f * scene.bounds.radius());
    EXPECT_GT(l.position.y, f.camera.position.y);
    EXPECT_NEAR(glm::distance(l.direction, glm::normalize(config.camera.target - config.camera.position)), 0.f, 1e-4f);
    const float d = glm::distance(l.position, scene.bounds.center());
    EXPECT_NEAR(l.intensity / (d * d), 3.14159265f, 1e-3f);
}

// A turntable: the object turns under a still camera and still lights, which is
// rendered as the camera and every light revolving together the other way.
Config turntableConfig(int frames) {
    Config config;
    config.frames = FrameRange{0, frames - 1, 24.f};
    config.turntable.enabled = true;
    config.turntable.periodFrames = frames;  // one revolution over the range
    return config;
}

// The object-space view: where the camera and a light stand relative to the
// object once the object's turn is undone (rotated back by the angle).
glm::vec3 inObjectFrame(const glm::vec3& p, const glm::vec3& pivot, float objectAngle) {
    return pivot + glm::vec3(glm::rotate(glm::mat4(1.f), objectAngle, glm::vec3(0, 1, 0)) * glm::vec4(p - pivot, 0.f));
}

TEST(Turntable, CameraAndLightsRevolveTogetherAboutTheBoundsCentre) {
    Scene scene = boxScene();
    addSpot(scene, "Spot", addNode(scene, "s", {3.f, 5.f, 1.f}, glm::angleAxis(-kPi / 2.f, glm::vec3(1, 0, 0))), 30.f);
    const Config config = turntableConfig(8);
    const glm::vec3 pivot = scene.bounds.center();
    const FrameSetup f0 = resolveFrame(scene, config, 0);
    for (int frame = 1; frame < 8; ++frame) {
        const FrameSetup f = resolveFrame(scene, config, frame);
        const float objectAngle = 2.f * kPi * float(frame) / 8.f;  // counter-clockwise about +Y
        // Undoing the object's turn brings camera and light back to where they stood at frame 0.
        EXPECT_NEAR(glm::distance(inObjectFrame(f.camera.position, pivot, objectAngle), f0.camera.position), 0.f, 1e-4f)
            << frame;
        ASSERT_EQ(f.lights.size(), 1u);
        EXPECT_NEAR(glm::distance(inObjectFrame(f.lights[0].position, pivot, objectAngle), f0.lights[0].position), 0.f,
                    1e-4f)
            << frame;
        // Height and distance from the axis stay; the light's aim turns with it and stays unit.
        EXPECT_NEAR(f.camera.position.y, f0.camera.position.y, 1e-4f);
        EXPECT_NEAR(glm::length(f.lights[0].direction), 1.f, 1e-5f);
        // The object's centre stays at the image centre, and the light still sees the
        // centre under the same angle: the studio moves as one.
        const glm::vec3 c = ndcOf(f.camera, pivot);
        EXPECT_NEAR(c.x, 0.f, 1e-4f);
        EXPECT_NEAR(c.y, 0.f, 1e-4f);
        EXPECT_NEAR(glm::dot(f.lights[0].direction, glm::normalize(pivot - f.lights[0].position)),
                    glm::dot(f0.lights[0].direction, glm::normalize(pivot - f0.lights[0].position)), 1e-5f);
    }
    // Seen from above (+Y), the camera goes round clockwise while the object turns counter-clockwise.
    const FrameSetup f2 = resolveFrame(scene, config, 2);  // a quarter turn
    const glm::vec3 a = f0.camera.position - pivot, b = f2.camera.position - pivot;
    EXPECT_LT(glm::cross(a, b).y, 0.f);
}

TEST(Turntable, OnePeriodLaterTheFrameRepeatsExactly) {
    Scene scene = boxScene();
    Config config = turntableConfig(12);
    config.turntable.startRad = 0.3f;
    const FrameSetup a = resolveFrame(scene, config, 3), b = resolveFrame(scene, config, 15);
    EXPECT_EQ(a.camera.position, b.camera.position);
    EXPECT_EQ(a.camera.viewFromWorld, b.camera.viewFromWorld);
    ASSERT_EQ(a.lights.size(), 3u + std::size_t(kStudioEnvironmentLights));  // the studio rig and its environment
    ASSERT_EQ(b.lights.size(), a.lights.size());
    for (std::size_t i = 0; i < a.lights.size(); ++i) {
        EXPECT_EQ(a.lights[i].position, b.lights[i].position) << a.lights[i].name;
        EXPECT_EQ(a.lights[i].direction, b.lights[i].direction) << a.lights[i].name;
    }
    // Frame 0 stands at start_deg: the same as no turntable with the object turned by it.
    EXPECT_NEAR(config.turntable.angleRad(0), 0.3, 1e-7);
    EXPECT_NEAR(config.turntable.angleRad(6), 0.3 + 3.14159265358979, 1e-6);
    EXPECT_NEAR(config.turntable.angleRad(-6), 0.3 + 3.14159265358979, 1e-6);
}

TEST(Turntable, DepthPlanesFollowTheCameraRoundALongObject) {
    // 20 m long and thin: the far plane chosen for the front view would clip the
    // object seen end-on, so planes are chosen where the camera is at each frame.
    Scene scene;
    scene.bounds.extend(glm::vec3(-10.f, 0.f, -0.5f));
    scene.bounds.extend(glm::vec3(10.f, 1.f, 0.5f));
    Config config = turntableConfig(16);
    config.camera.kind = CameraSpec::Kind::LookAt;
    config.camera.position = {0.f, 1.f, 12.f};
    config.camera.target = {0.f, 0.5f, 0.f};
    for (int frame = 0; frame < 16; ++frame) {
        const FrameSetup f = resolveFrame(scene, config, frame);
        for (int i = 0; i < 8; ++i) {
            const glm::vec3 corner((i & 1) ? 10.f : -10.f, (i & 2) ? 1.f : 0.f, (i & 4) ? 0.5f : -0.5f);
            const float depth = -(f.camera.viewFromWorld * glm::vec4(corner, 1.f)).z;
            EXPECT_LE(depth, f.camera.zfar) << "frame " << frame << " corner " << i;
        }
    }
}

TEST(Turntable, AxisAndPivotAreTheConfigs) {
    Scene scene = boxScene();
    Config config = turntableConfig(4);
    config.turntable.axis = {1.f, 0.f, 0.f};
    config.turntable.pivot = glm::vec3(0.f);
    const FrameSetup f0 = resolveFrame(scene, config, 0), f1 = resolveFrame(scene, config, 1);
    // About X through the origin: x and the distance from the axis stay.
    EXPECT_NEAR(f1.camera.position.x, f0.camera.position.x, 1e-4f);
    EXPECT_NEAR(glm::length(glm::vec2(f1.camera.position.y, f1.camera.position.z)),
                glm::length(glm::vec2(f0.camera.position.y, f0.camera.position.z)), 1e-4f);
    EXPECT_GT(glm::distance(f1.camera.position, f0.camera.position), 1.f);
}


// camera.path: a push-in from (0, 1, 5) to (4, 1, 5) over one second with the
// field of view narrowing from 1.0 to 0.5 rad, at 4 fps, looking at a static
// target; the values hold after the last key.
Config cameraPathConfig() {
    Config config;
    config.frames = FrameRange{0, 6, 4.f};
    config.camera.kind = CameraSpec::Kind::LookAt;
    config.camera.target = {2.f, 1.f, -3.f};
    CameraPath& path = config.camera.path;
    path.where = configLoc(7, 3);
    path.position.timesSec = {0.f, 1.f};
    path.position.values = {glm::vec3(0, 1, 5), glm::vec3(4, 1, 5)};
    path.yfovRad.timesSec = {0.f, 1.f};
    path.yfovRad.values = {1.0f, 0.5f};
    return config;
}

float yfovOf(const FrameCamera& cam) { return 2.f * std::atan(1.f / cam.clipFromView[1][1]); }

TEST(CameraPath, MovesBetweenKeysAndHoldsAfterTheLast) {
    const Scene scene = boxScene();
    const Config config = cameraPathConfig();
    const FrameSetup half = resolveFrame(scene, config, 2);  // t = 0.5 s
    EXPECT_NEAR(glm::distance(half.camera.position, glm::vec3(2, 1, 5)), 0.f, 1e-5f);
    EXPECT_NEAR(yfovOf(half.camera), 0.75f, 1e-5f);
    // Still looking at the static target.
    const glm::vec3 t = ndcOf(half.camera, config.camera.target);
    EXPECT_NEAR(t.x, 0.f, 1e-5f);
    EXPECT_NEAR(t.y, 0.f, 1e-5f);
    const FrameSetup after = resolveFrame(scene, config, 6);  // t = 1.5 s
    EXPECT_NEAR(glm::distance(after.camera.position, glm::vec3(4, 1, 5)), 0.f, 1e-5f);
    EXPECT_NEAR(yfovOf(after.camera), 0.5f, 1e-5f);
}

// A smooth path can overshoot between keys (here past 1.5 rad between the last
// two keys, whose tangents differ); the field of view stays within the keys'.
TEST(CameraPath, FieldOfViewStaysWithinTheKeyedOnes) {
    const Scene scene = boxScene();
    Config config = cameraPathConfig();
    config.frames = FrameRange{0, 300, 100.f};
    Track<float>& fov = config.camera.path.yfovRad;
    fov.interpolation = Interpolation::CatmullRom;
    fov.timesSec = {0.f, 1.f, 2.f, 3.f};
    fov.values = {0.2f, 0.3f, 1.5f, 1.5f};
    float curveMax = 0.f, shownMax = 0.f, shownMin = 10.f;
    for (int f = 0; f <= 300; ++f) {
        curveMax = std::max(curveMax, fov.eval(float(f) / 100.f));
        const float shown = yfovOf(resolveFrame(scene, config, f).camera);
        shownMax = std::max(shownMax, shown);
        shownMin = std::min(shownMin, shown);
    }
    ASSERT_GT(curveMax, 1.51f) << "the curve must overshoot for this test to mean anything";
    EXPECT_LE(shownMax, 1.5f + 1e-4f);
    EXPECT_GE(shownMin, 0.2f - 1e-4f);
}

// The camera path under a turntable and beside a light path: the path gives
// the camera's pose before the studio turns, the light follows its own keys.
TEST(CameraPath, CombinesWithATurntableAndALightPath) {
    Scene scene = boxScene();
    Config config = cameraPathConfig();
    config.turntable.enabled = true;
    config.turntable.periodFrames = 4;
    LightSpec light;
    light.name = "walker";
    light.type = LightType::Point;
    light.intensity = 10.f;
    light.path.position.timesSec = {0.f, 1.f};
    light.path.position.values = {glm::vec3(0, 3, 0), glm::vec3(4, 3, 0)};
    config.lights.push_back(light);
    Config still = config;
    still.turntable.enabled = false;
    const glm::vec3 pivot = scene.bounds.center();
    for (int frame : {0, 1, 2, 3}) {
        const FrameSetup turned = resolveFrame(scene, config, frame), plain = resolveFrame(scene, still, frame);
        const float objectAngle = 2.f * kPi * float(frame) / 4.f;
        EXPECT_NEAR(glm::distance(inObjectFrame(turned.camera.position, pivot, objectAngle), plain.camera.position), 0.f,
                    1e-4f)
            << frame;
        ASSERT_EQ(turned.lights.size(), 1u);
        EXPECT_NEAR(glm::distance(inObjectFrame(turned.lights[0].position, pivot, objectAngle), plain.lights[0].position),
                    0.f, 1e-4f)
            << frame;
    }
    EXPECT_NEAR(glm::distance(resolveFrame(scene, still, 2).lights[0].position, glm::vec3(2, 3, 0)), 0.f, 1e-5f);
}

// A path through its target, or keyed up along the view, is an error at the
// path's place naming the time, found before rendering.
TEST(CameraPath, PassingThroughTheTargetOrLookingAlongUpIsAnErrorAtThatTime) {
    const Scene scene = boxScene();
    Config config = cameraPathConfig();
    config.camera.target = {2.f, 1.f, 5.f};  // on the path, at t = 0.5 s
    try {
        validateConfigAgainstScene(scene, config);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 7);
        EXPECT_NE(std::string(e.what()).find("camera target must differ from its position at t=0.5s"), std::string::npos)
            << e.what();
    }
    config = cameraPathConfig();
    config.camera.upGiven = true;
    config.camera.path.up.timesSec = {0.f, 1.f};
    config.camera.path.up.values = {glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};  // turns onto the view axis
    config.camera.path.position.values = {glm::vec3(2, 1, 5), glm::vec3(2, 1, 5)};
    try {
        validateConfigAgainstScene(scene, config);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("camera up must not be parallel to the view direction"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("at t=1s"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace vpl
