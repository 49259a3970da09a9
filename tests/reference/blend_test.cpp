// alphaMode BLEND as the blend layer (gpu/gbuffer.h, docs/gltf.md): the
// nearest blended surface of each pixel over what lies behind it by its
// coverage, on the GPU and in the reference alike. A 50% red panel over blue
// gives their mix to the byte under the clamp tone map; a lit blended panel
// reflects the direct light the reference gives it; and blended surfaces cast
// no shadow and reflect no light: out of view, they leave the image as if they
// were not there, byte for byte, where an opaque one would shadow the floor.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/frame.h"
#include "reference/reference_renderer.h"
#include "hard/hard_util.h"

#include <cmath>

using namespace vpl;
using namespace vplhard;

namespace {

int blendMaterial(Scene& s, const glm::vec4& colour, bool unlit, const std::string& name) {
    const int m = addMaterial(s, glm::vec3(colour), name);
    s.materials[std::size_t(m)].baseColorFactor = colour;
    s.materials[std::size_t(m)].alphaMode = AlphaMode::Blend;
    s.materials[std::size_t(m)].unlit = unlit;
    return m;
}

// An unlit blue wall filling the view at z = 0, and in front of it at z = 1
// a panel of `panelColour` (BLEND, unlit or lit), seen from z = 4.
Scene panelOverWall(const glm::vec4& panelColour, bool unlit) {
    Scene s;
    s.sourcePath = "test:blend";
    const int blue = addMaterial(s, glm::vec3(0.f, 0.f, 1.f), "blue");
    s.materials[std::size_t(blue)].unlit = true;
    addMesh(s, makeQuad({-4, -4, 0}, {8, 0, 0}, {0, 8, 0}), blue, "wall");
    addMesh(s, makeQuad({-1, -1, 1}, {2, 0, 0}, {0, 2, 0}), blendMaterial(s, panelColour, unlit, "panel"), "panel");
    return s;
}

Config frontConfig() {
    Config cfg = lookAtConfig({0, 0, 4}, {0, 0, 0}, 40.f);
    cfg.width = cfg.height = 32;
    cfg.lights.push_back(pointLight({0, 0, 3}, 6.f));
    cfg.render.mode = RenderMode::Direct;
    cfg.render.toneMap = ToneMap::Clamp;
    cfg.render.exposureEv = 0.f;
    return cfg;
}

ref::ReferenceImage referenceOf(const Scene& s, const Config& cfg, int bounces) {
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = 1;
    rs.bounces = bounces;
    rs.jitter = false;
    rs.threads = 1;
    return ref::ReferenceRenderer(s, cfg.render, rs, cfg.width, cfg.height).render(resolveFrame(s, cfg, 0));
}

int srgbByte(float linear) {
    const float c = linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.f / 2.4f) - 0.055f;
    return int(std::lround(255.f * c));
}

class Blend : public vpltest::DefaultBackendTest<::testing::Test> {};

}  // namespace

TEST_F(Blend, AHalfRedPanelOverBlueGivesTheirMix) {
    const Config cfg = frontConfig();
    const std::size_t centre = std::size_t(16) * 32 + 16;
    for (float alpha : {0.5f, 1.f, 0.f}) {
        SCOPED_TRACE(alpha);
        const Scene s = panelOverWall({1.f, 0.f, 0.f, alpha}, true);
        gpu::Renderer r(s, cfg.render, cfg.width, cfg.height);
        const gpu::RenderedFrame f = r.render(resolveFrame(s, cfg, 0));
        const ref::ReferenceImage g = referenceOf(s, cfg, 0);
        const glm::vec3 expected(alpha, 0.f, 1.f - alpha);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(f.linearRgb[centre * 3 + std::size_t(c)], expected[c], 1e-6f) << "GPU, channel " << c;
            EXPECT_NEAR(g.linearRgb[centre * 3 + std::size_t(c)], expected[c], 1e-6f) << "reference, channel " << c;
            EXPECT_EQ(int(f.displayRgba8[centre * 4 + std::size_t(c)]), srgbByte(expected[c])) << "GPU byte " << c;
            EXPECT_EQ(int(g.displayRgba8[centre * 4 + std::size_t(c)]), srgbByte(expected[c])) << "reference byte " << c;
        }
        // Beside the panel the wall is blue alone.
        EXPECT_EQ(f.linearRgb[2], 1.f);
        EXPECT_EQ(f.linearRgb[0], 0.f);
    }
}

// A grey blended panel under a point light in front of it: its layer reflects
// albedo / pi x the direct irradiance, as the reference computes it.
TEST_F(Blend, ALitPanelReflectsTheDirectLightTheReferenceGivesIt) {
    const Config cfg = frontConfig();
    const Scene s = panelOverWall({0.6f, 0.6f, 0.6f, 0.5f}, false);
    gpu::Renderer r(s, cfg.render, cfg.width, cfg.height);
    const gpu::RenderedFrame f = r.render(resolveFrame(s, cfg, 0));
    const ref::ReferenceImage g = referenceOf(s, cfg, 0);
    const std::size_t centre = std::size_t(16) * 32 + 16;
    // At the centre the light is 2 m in front of the panel, along its normal: E = 6 / 4 lx.
    const float layer = 0.6f / float(kPi) * 6.f / 4.f;
    for (int c = 0; c < 3; ++c) {
        const float behind = c == 2 ? 1.f : 0.f;
        EXPECT_NEAR(g.linearRgb[centre * 3 + std::size_t(c)], 0.5f * layer + 0.5f * behind, 2e-3f) << c;
        EXPECT_NEAR(f.linearRgb[centre * 3 + std::size_t(c)], g.linearRgb[centre * 3 + std::size_t(c)], 5e-3f) << c;
    }
}

// A floor under a spot, seen from the side; between the spot and the floor, out
// of the camera's view, a panel: opaque, it shadows the floor; blended, it casts
// no shadow and reflects no light (pooled: the RSM leaves it out), so the image
// is the bare scene's, byte for byte, on the GPU; the reference's shadow and
// bounce rays pass through it likewise.
TEST_F(Blend, ABlendedSurfaceCastsNoShadowAndReflectsNoLight) {
    const auto scene = [](int panel) {  // 0: none, 1: opaque, 2: blended
        Scene s;
        s.sourcePath = "test:blend_shadow";
        const int grey = addMaterial(s, glm::vec3(0.7f), "grey");
        addMesh(s, makeQuad({-3, 0, 3}, {6, 0, 0}, {0, 0, -6}), grey, "floor");
        addMesh(s, makeQuad({-3, 0, -3}, {6, 0, 0}, {0, 3, 0}), grey, "wall");
        if (panel > 0) {
            const int m = panel == 2 ? blendMaterial(s, {0.9f, 0.9f, 0.9f, 0.8f}, false, "glass")
                                     : addMaterial(s, glm::vec3(0.9f), "board");
            s.materials[std::size_t(m)].doubleSided = true;
            addMesh(s, makeQuad({-0.5f, 2.5f, 0.5f}, {1, 0, 0}, {0, 0, -1}), m, "panel");
        }
        s.bounds = Bounds();
        s.bounds.extend(glm::vec3(-3, 0, -3));
        s.bounds.extend(glm::vec3(3, 3, 3));
        return s;
    };
    const Scene bare = scene(0), opaque = scene(1), blended = scene(2);
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Pooled}) {
        SCOPED_TRACE(toString(mode));
        Config cfg = lookAtConfig({0, 1.2f, 4.f}, {0, 0.3f, 0}, 40.f);  // the panel at y = 2.5 is above the view
        cfg.width = cfg.height = 48;
        cfg.lights.push_back(spotLight({0, 2.9f, 0}, {0, 0, 0}, 30.f, 40.f, 60.f));
        cfg.render = smallIndirect(cfg.render, mode);
        const auto image = [&](const Scene& s) {
            gpu::Renderer r(s, cfg.render, cfg.width, cfg.height);
            return r.render(resolveFrame(s, cfg, 0)).linearRgb;
        };
        const std::vector<float> none = image(bare);
        EXPECT_NE(image(opaque), none) << "an opaque panel should shadow the floor";
        EXPECT_EQ(image(blended), none) << "a blended one casts no shadow and reflects no light";
    }
    Config cfg = lookAtConfig({0, 1.2f, 4.f}, {0, 0.3f, 0}, 40.f);
    cfg.width = cfg.height = 24;
    cfg.lights.push_back(spotLight({0, 2.9f, 0}, {0, 0, 0}, 30.f, 40.f, 60.f));
    EXPECT_EQ(referenceOf(blended, cfg, 1).linearRgb, referenceOf(bare, cfg, 1).linearRgb);
    EXPECT_NE(referenceOf(opaque, cfg, 1).linearRgb, referenceOf(bare, cfg, 1).linearRgb);
}
