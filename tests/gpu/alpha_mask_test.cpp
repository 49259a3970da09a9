// Alpha masks in every pass that draws geometry: the G-buffer, the RSM, the
// lights' shadow maps and the VPLs' shadow maps. A caster whose mask cuts all
// of it away must change nothing, in any mode, byte for byte; the same caster
// with an opaque mask must change the image. Before shadow maps tested masks
// (gpu/shaders/shadow_masked.*), a cut-away caster still cast its whole shadow:
// this test failed in every mode, and in pooled and allsm when only the VPLs'
// shadow maps ignored the mask.
//
// The scene: a floor (y = 0) seen from above, a wall at z = -2 lit low by a
// spot at z = +1 (its VPLs light the floor), and a curtain at z = -1 between
// the spot and the wall, and between the wall and the floor in front of it,
// inside the scene's bounds so that it moves no depth range or clamp.
#include "hard/hard_util.h"

using namespace vpl;
using namespace vplhard;

namespace {

Scene curtainScene(int curtainAlpha) {
    Scene s;
    s.sourcePath = "test:curtain";
    const int grey = addMaterial(s, glm::vec3(0.8f), "grey");
    addMesh(s, makeQuad({-4, 0, 4}, {8, 0, 0}, {0, 0, -8}), grey, "floor");  // normal +y
    addMesh(s, makeQuad({-4, 0, -2}, {8, 0, 0}, {0, 3, 0}), grey, "wall");   // normal +z
    if (curtainAlpha >= 0) {
        Texture t;
        t.name = "mask";
        t.width = t.height = 4;
        t.rgba8.assign(4 * 4 * 4, 200);
        for (std::size_t i = 3; i < t.rgba8.size(); i += 4) t.rgba8[i] = std::uint8_t(curtainAlpha);
        s.textures.push_back(t);
        const int curtain = addMaterial(s, glm::vec3(0.5f), "curtain");
        s.materials[std::size_t(curtain)].baseColorTexture.texture = 0;
        s.materials[std::size_t(curtain)].alphaMode = AlphaMode::Mask;
        s.materials[std::size_t(curtain)].doubleSided = true;
        addMesh(s, makeQuad({-4, 0, -1}, {8, 0, 0}, {0, 1.4f, 0}), curtain, "curtain");  // normal +z
    }
    return s;
}

Config curtainConfig(RenderMode mode) {
    Config cfg = lookAtConfig({0, 6, 2.5f}, {0, 0, -0.5f}, 60.f);
    cfg.lights.push_back(spotLight({0, 0.6f, 1.f}, {0, 0.6f, -2.f}, 10.f, 50.f, 60.f));
    cfg.render = smallIndirect(cfg.render, mode);
    return cfg;
}

std::vector<float> render(const Scene& scene, RenderMode mode) {
    const Config cfg = curtainConfig(mode);
    gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
    return r.render(resolveFrame(scene, cfg, 0)).linearRgb;
}

class AlphaMask : public vpltest::DefaultBackendTest<::testing::Test> {};

TEST_F(AlphaMask, ACasterCutAwayByItsMaskChangesNothingInAnyMode) {
    const Scene bare = curtainScene(-1), cutAway = curtainScene(0), opaque = curtainScene(255);
    ASSERT_EQ(bare.bounds.min, cutAway.bounds.min);
    ASSERT_EQ(bare.bounds.max, cutAway.bounds.max);
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm}) {
        SCOPED_TRACE(toString(mode));
        const std::vector<float> a = render(bare, mode), b = render(cutAway, mode), c = render(opaque, mode);
        ASSERT_TRUE(allFinite(a));
        EXPECT_EQ(a, b) << "a curtain its mask cuts away altered the image";
        double bareSum = 0, opaqueSum = 0;
        for (float v : a) bareSum += v;
        for (float v : c) opaqueSum += v;
        // The opaque curtain shades the wall from the spot: much less light reaches the floor.
        EXPECT_LT(opaqueSum, 0.9 * bareSum) << "the opaque curtain should darken the image";
    }
}

}  // namespace
