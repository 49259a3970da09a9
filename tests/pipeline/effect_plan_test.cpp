// The effect plan's rules without a GPU (pipeline/effect_plan.h): which
// effects a scene and its settings call for, and which results a frame may keep
// from the one before. Scenes are built by hand, one triangle and the
// materials or volumes a rule looks at, so each case changes one input.
#include "pipeline/effect_plan.h"

#include <gtest/gtest.h>

namespace vpl {
namespace {

Scene triangleScene() {
    Scene s;
    s.sourcePath = "test.glb";
    Primitive p;
    p.name = "tri";
    p.material = 0;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    p.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    p.indices = {0, 1, 2};
    for (const auto& v : p.positions) p.bounds.extend(v), s.bounds.extend(v);
    s.primitives.push_back(p);
    s.materials.push_back(Material{});
    s.materials[0].name = "stone";
    return s;
}

Config config(RenderMode mode, int frames = 4) {
    Config c;
    c.scenePath = "test.glb";
    c.camera.kind = CameraSpec::Kind::LookAt;
    c.camera.position = {0.3f, 0.3f, 3.f};
    c.camera.target = {0.3f, 0.3f, 0.f};
    LightSpec key;
    key.name = "key";
    key.type = LightType::Spot;
    key.position = glm::vec3(0.3f, 0.3f, 2.f);
    key.target = glm::vec3(0.3f, 0.3f, 0.f);
    key.intensity = 10.f;
    LightSpec fill = key;
    fill.name = "fill";
    fill.position = glm::vec3(1.f, 1.f, 2.f);
    fill.intensity = 2.f;
    c.lights = {key, fill};
    c.frames.start = 0;
    c.frames.end = frames - 1;
    c.render.mode = mode;
    return c;
}

const PlannedEffect& find(const EffectPlan& p, Effect e, int light = -1) {
    for (const auto& x : p.effects)
        if (x.effect == e && x.light == light) return x;
    throw std::runtime_error(std::string("no effect ") + toString(e));
}

TEST(EffectPlan, ASceneWithoutVolumesEmissionAlphaMasksOrNormalMapsRunsNoneOfThem) {
    const EffectPlan p = planEffects(triangleScene(), config(RenderMode::Pooled));
    for (Effect e : {Effect::Volume, Effect::Emission, Effect::AlphaTest, Effect::NormalMap})
        EXPECT_FALSE(find(p, e).on) << toString(e) << ": " << find(p, e).reason;
    EXPECT_EQ(find(p, Effect::Volume).reason, "no volumes: no volume code runs");
    EXPECT_TRUE(find(p, Effect::Volume).computed.empty());
}

TEST(EffectPlan, EachMaterialFeatureTurnsItsEffectOnAndNamesTheMaterial) {
    Scene s = triangleScene();
    s.materials[0].emissiveFactor = {0.f, 0.5f, 0.f};
    s.materials[0].alphaMode = AlphaMode::Mask;
    s.materials[0].normalTexture.texture = 0;
    s.volumes.push_back(Volume{});
    const EffectPlan p = planEffects(s, config(RenderMode::Pooled));
    for (Effect e : {Effect::Volume, Effect::Emission, Effect::AlphaTest, Effect::NormalMap})
        EXPECT_TRUE(find(p, e).on) << toString(e);
    EXPECT_NE(find(p, Effect::Emission).reason.find("'stone'"), std::string::npos) << find(p, Effect::Emission).reason;
    // A material no primitive uses calls for nothing.
    Scene unused = triangleScene();
    unused.materials.push_back(Material{});
    unused.materials[1].emissiveFactor = glm::vec3(1.f);
    EXPECT_FALSE(find(planEffects(unused, config(RenderMode::Pooled)), Effect::Emission).on);
}

TEST(EffectPlan, DirectModeHasNoIndirectBounceAndADarkLightNeitherLightNorShadow) {
    Config c = config(RenderMode::Direct);
    c.lights[1].intensity = 0.f;
    const EffectPlan p = planEffects(triangleScene(), c);
    EXPECT_FALSE(find(p, Effect::Indirect).on);
    EXPECT_EQ(find(p, Effect::Indirect).reason, "mode direct renders no bounce");
    EXPECT_TRUE(p.rsmComputed.empty());
    EXPECT_TRUE(find(p, Effect::DirectLight, 0).on);
    EXPECT_FALSE(find(p, Effect::DirectLight, 1).on);
    EXPECT_FALSE(find(p, Effect::ShadowMap, 1).on);
    EXPECT_EQ(find(p, Effect::ShadowMap, 1).reason, "the light is off on every frame");
    EXPECT_TRUE(find(planEffects(triangleScene(), config(RenderMode::Rsm)), Effect::Indirect).on);
}

TEST(EffectPlan, AStillSequenceIsComputedOnceWithoutCarriedStateAndPooledKeepsOnlyWhatIsProvable) {
    const Scene s = triangleScene();
    const EffectPlan rsm = planEffects(s, config(RenderMode::Rsm, 5));
    EXPECT_EQ(rsm.gbufferComputed, (FrameRanges{{0, 0}}));
    EXPECT_EQ(rsm.wholeFrameKept, (FrameRanges{{1, 4}}));
    EXPECT_EQ(rsm.rsmComputed, (FrameRanges{{0, 0}}));
    EXPECT_EQ(find(rsm, Effect::Indirect).computed, (FrameRanges{{0, 0}}));

    // The pool changes on still frames, so its gather is computed on every one;
    // the RSM, the shadow maps and the G-buffer are kept.
    const EffectPlan pooled = planEffects(s, config(RenderMode::Pooled, 5));
    EXPECT_TRUE(pooled.wholeFrameKept.empty());
    EXPECT_EQ(find(pooled, Effect::Indirect).computed, (FrameRanges{{0, 4}}));
    EXPECT_EQ(pooled.rsmComputed, (FrameRanges{{0, 0}}));
    EXPECT_EQ(find(pooled, Effect::ShadowMap, 0).computed, (FrameRanges{{0, 0}}));
    EXPECT_EQ(pooled.gbufferComputed, (FrameRanges{{0, 0}}));
    EXPECT_NE(find(pooled, Effect::Indirect).reuse.find("the pool changes on a still frame"), std::string::npos);

    // Reuse off: every frame computes everything.
    Config off = config(RenderMode::Rsm, 5);
    off.render.reuse = false;
    const EffectPlan none = planEffects(s, off);
    EXPECT_TRUE(none.wholeFrameKept.empty());
    EXPECT_EQ(none.gbufferComputed, (FrameRanges{{0, 4}}));
    EXPECT_EQ(find(none, Effect::ShadowMap, 1).computed, (FrameRanges{{0, 4}}));
}

TEST(EffectPlan, AMovingLightRedrawsItsOwnMapAndRsmOnlyAndAMovingCameraOnlyTheGBuffer) {
    const Scene s = triangleScene();
    Config c = config(RenderMode::AllSm, 4);
    c.lights[0].path.position.timesSec = {0.f, 3.f / 24.f};
    c.lights[0].path.position.values = {glm::vec3(0.3f, 0.3f, 2.f), glm::vec3(0.6f, 0.3f, 2.f)};
    const EffectPlan p = planEffects(s, c);
    EXPECT_EQ(find(p, Effect::ShadowMap, 0).computed, (FrameRanges{{0, 3}}));
    EXPECT_EQ(find(p, Effect::ShadowMap, 1).computed, (FrameRanges{{0, 0}}));
    EXPECT_EQ(p.rsmComputed, (FrameRanges{{0, 3}}));
    EXPECT_EQ(p.gbufferComputed, (FrameRanges{{0, 0}}));
    EXPECT_TRUE(p.wholeFrameKept.empty());
}

// The plan says where the automatic lights come from and why.
TEST(EffectPlan, TheStudioRigsLightsSayWhyTheyAreThere) {
    Config c = config(RenderMode::Pooled, 2);
    c.lights.clear();
    const EffectPlan p = planEffects(triangleScene(), c);
    const PlannedEffect& key = find(p, Effect::DirectLight, 0);
    EXPECT_EQ(key.name, "direct light 'auto_key'");
    EXPECT_EQ(key.reason.rfind("the studio rig, added: nothing else lights the frame", 0), 0u) << key.reason;
    EXPECT_EQ(find(p, Effect::DirectLight, 2).name, "direct light 'auto_rim'");
    const PlannedEffect& ambient = find(p, Effect::DirectLight, 3);
    EXPECT_EQ(ambient.name, "direct light 'env_0'");
    EXPECT_EQ(ambient.reason.rfind("the environment (the studio rig's dim uniform environment): one of its " +
                                       std::to_string(kStudioEnvironmentLights) + " directional lights", 0),
              0u)
        << ambient.reason;
    c.studioLights = true;
    EXPECT_EQ(find(planEffects(triangleScene(), c), Effect::DirectLight, 1).reason.rfind(
                  "the studio rig, as lights: studio asks", 0),
              0u);
    EXPECT_EQ(find(planEffects(triangleScene(), config(RenderMode::Pooled, 2)), Effect::DirectLight, 0).reason.find("studio"),
              std::string::npos);
}

TEST(FrameReuse, KeepsExactlyWhatDidNotChange) {
    const Scene s = triangleScene();
    const Config c = config(RenderMode::Rsm);
    const FrameSetup a = resolveFrame(s, c, 0);
    EXPECT_FALSE(frameReuse(RenderMode::Rsm, nullptr, a).gbuffer);
    EXPECT_EQ(frameReuse(RenderMode::Rsm, nullptr, a).shadowMap, (std::vector<bool>{false, false}));

    const FrameReuse same = frameReuse(RenderMode::Rsm, &a, a);
    EXPECT_TRUE(same.gbuffer && same.rsm && same.vpls && same.frame && same.lightsSame);
    const FrameReuse pooled = frameReuse(RenderMode::Pooled, &a, a);
    EXPECT_TRUE(pooled.rsm);
    EXPECT_FALSE(pooled.vpls);   // the pool step runs
    EXPECT_FALSE(pooled.frame);  // not by rule
    EXPECT_FALSE(frameReuse(RenderMode::Direct, &a, a).rsm);

    FrameSetup camera = a;
    camera.camera.position.x += 1e-6f;
    const FrameReuse moved = frameReuse(RenderMode::Rsm, &a, camera);
    EXPECT_FALSE(moved.gbuffer);
    EXPECT_FALSE(moved.frame);
    EXPECT_TRUE(moved.rsm);

    // A brighter key keeps its shadow map (same pose) but not its RSM; the fill keeps both.
    FrameSetup brighter = a;
    brighter.lights[0].intensity *= 2.f;
    const FrameReuse b = frameReuse(RenderMode::Rsm, &a, brighter);
    EXPECT_EQ(b.shadowMap, (std::vector<bool>{true, true}));
    EXPECT_FALSE(b.rsm);
    EXPECT_FALSE(b.frame);
    EXPECT_TRUE(b.gbuffer);

    EXPECT_EQ(b.rsmOf, (std::vector<bool>{false, true}));

    // The key going dark: the fill keeps its RSM, but the VPLs of the key go, so none are kept whole.
    FrameSetup dark = a;
    dark.lights[0].intensity = 0.f;
    const FrameReuse d = frameReuse(RenderMode::Rsm, &a, dark);
    EXPECT_EQ(d.rsmOf, (std::vector<bool>{false, true}));
    EXPECT_TRUE(d.rsm);
    EXPECT_FALSE(d.vpls);
    EXPECT_EQ(litLights(dark), std::vector<int>{1});
    // And back on: its RSM is rendered again (it was off in the frame before).
    EXPECT_EQ(frameReuse(RenderMode::Rsm, &dark, a).rsmOf, (std::vector<bool>{false, true}));

    // Every light that is on bounces: a turned fill needs its own RSM drawn again.
    FrameSetup turned = a;
    turned.lights[1].direction = glm::normalize(glm::vec3(0.f, -1.f, -1.f));
    const FrameReuse t = frameReuse(RenderMode::Rsm, &a, turned);
    EXPECT_EQ(t.shadowMap, (std::vector<bool>{true, false}));
    EXPECT_EQ(t.rsmOf, (std::vector<bool>{true, false}));
    EXPECT_FALSE(t.rsm || t.vpls);
}

TEST(FrameReuse, AShadowMapIsKeptAgainstThePoseItWasLastDrawnFor) {
    FrameLight l;
    l.position = {1, 2, 3};
    const GeometryPose still;
    EXPECT_FALSE(keepsShadowMap(nullptr, l, still, still));
    FrameLight brighter = l;
    brighter.intensity = 100.f;
    EXPECT_TRUE(keepsShadowMap(&l, brighter, still, still));
    FrameLight moved = l;
    moved.outerConeRad *= 0.5f;
    EXPECT_FALSE(keepsShadowMap(&l, moved, still, still));
    // The same light over meshes that moved since the map was drawn keeps nothing.
    GeometryPose rest;
    rest.motion.assign(2, glm::mat4(1.f));
    GeometryPose turned = rest;
    turned.motion[1][3] = glm::vec4(0.f, 1.f, 0.f, 1.f);
    EXPECT_TRUE(keepsShadowMap(&l, brighter, rest, rest));
    EXPECT_FALSE(keepsShadowMap(&l, brighter, rest, turned));
}

TEST(FrameReuse, MeshesThatMovedKeepNothing) {
    FrameSetup a;
    a.lights.push_back(FrameLight{});
    a.lights[0].intensity = 1.f;
    a.pose.motion.assign(3, glm::mat4(1.f));
    FrameSetup b = a;
    const FrameReuse same = frameReuse(RenderMode::AllSm, &a, b);
    EXPECT_TRUE(same.geometrySame && same.gbuffer && same.rsm && same.vpls && same.frame);
    b.pose.motion[2][3] = glm::vec4(0.5f, 0.f, 0.f, 1.f);
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm}) {
        const FrameReuse r = frameReuse(mode, &a, b);
        EXPECT_FALSE(r.geometrySame || r.gbuffer || r.rsm || r.vpls || r.frame || r.lightsSame) << toString(mode);
        EXPECT_EQ(r.shadowMap, std::vector<bool>{false}) << toString(mode);
    }
}

TEST(EffectPlan, FrameListsReadAsRanges) {
    EXPECT_EQ(describeFrames({}), "none");
    EXPECT_EQ(describeFrames({{0, 9}, {20, 20}, {30, 35}}), "0-9, 20, 30-35");
    EXPECT_EQ(describeFrames({{0, 0}, {2, 2}, {4, 4}}, 2), "0, 2, ... (1 more)");
    EXPECT_EQ(countFrames({{0, 9}, {20, 20}}), 11);
}

}  // namespace
}  // namespace vpl
