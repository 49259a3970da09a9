// Surfaces as a glTF file's author made them, on the GPU and in the reference
// alike (issue 26): COLOR_0 multiplies the base colour in every pass that
// reads albedo (so vertex colours times a texture render as the same texture
// under a base colour factor of those colours, byte for byte, the bounce
// included), and single-sided materials show no back face to the camera
// (seen from behind, a single-sided panel leaves the image as if it were not
// there, while it still casts its shadow), and an unlit material shows its
// colour at any exposure (KHR_materials_unlit: "show this colour").
#include "gpu/context.h"
#include "gpu/exposure_meter.h"
#include "gpu/renderer.h"
#include "pipeline/frame.h"
#include "reference/reference_renderer.h"
#include "hard/hard_util.h"

using namespace vpl;
using namespace vplhard;

namespace {

constexpr int kPx = 64;

// A floor under a spot, a wall behind it and a textured panel standing on the
// floor, facing +z (toward the camera of `config(true)`).
Scene panelScene(bool panelColours, bool panel = true, bool doubleSided = false) {
    Scene s;
    s.sourcePath = "test:panel";
    const int grey = addMaterial(s, glm::vec3(0.8f), "grey");
    addMesh(s, makeQuad({-3, 0, 3}, {6, 0, 0}, {0, 0, -6}), grey, "floor");
    addMesh(s, makeQuad({-3, 0, -2}, {6, 0, 0}, {0, 3, 0}), grey, "wall");
    Texture t;
    t.name = "stripes";
    t.width = t.height = 4;
    t.rgba8.resize(4 * 4 * 4);
    for (std::size_t i = 0; i < 16; ++i) {
        t.rgba8[i * 4 + 0] = std::uint8_t(40 + 50 * (i % 4));
        t.rgba8[i * 4 + 1] = std::uint8_t(200 - 30 * (i / 4));
        t.rgba8[i * 4 + 2] = 120;
        t.rgba8[i * 4 + 3] = 255;
    }
    s.textures.push_back(t);
    const glm::vec4 tint(1.f, 0.5f, 0.25f, 1.f);
    const int panelMaterial = addMaterial(s, glm::vec3(1.f), "panel");
    Material& m = s.materials[std::size_t(panelMaterial)];
    m.baseColorTexture.texture = 0;
    m.doubleSided = doubleSided;
    if (!panelColours) m.baseColorFactor = tint;
    if (panel) {
        Primitive& p = addMesh(s, makeQuad({-1, 0, 0}, {2, 0, 0}, {0, 1.5f, 0}), panelMaterial, "panel");
        if (panelColours) p.colors.assign(p.positions.size(), tint);
    }
    // The bounds do not depend on whether the panel is there (they set depth ranges and clamps).
    s.bounds.extend(glm::vec3(-1, 0, 0));
    s.bounds.extend(glm::vec3(1, 1.5f, 0));
    return s;
}

Config config(bool fromFront, RenderMode mode) {
    Config cfg = fromFront ? lookAtConfig({0, 2.5f, 4.5f}, {0, 0.6f, 0}, 60.f) : lookAtConfig({0, 2.5f, -1.5f}, {0, 0.6f, 1.f}, 70.f);
    cfg.width = cfg.height = kPx;
    cfg.lights.push_back(spotLight({0, 2.5f, 2.5f}, {0, 0, 0}, 20.f, 50.f, 70.f));
    cfg.render = smallIndirect(cfg.render, mode);
    return cfg;
}

std::vector<float> gpuImage(const Scene& scene, const Config& cfg) {
    gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
    return r.render(resolveFrame(scene, cfg, 0)).linearRgb;
}

std::vector<float> referenceImage(const Scene& scene, const Config& cfg) {
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = 4;
    rs.bounces = 1;
    rs.jitter = false;
    rs.threads = 1;
    const ref::ReferenceRenderer r(scene, cfg.render, rs, cfg.width, cfg.height);
    return r.render(resolveFrame(scene, cfg, 0)).linearRgb;
}

double sum(const std::vector<float>& v) {
    double s = 0;
    for (float x : v) s += x;
    return s;
}

class AuthoredSurfaces : public vpltest::DefaultBackendTest<::testing::Test> {};

TEST_F(AuthoredSurfaces, VertexColoursMultiplyTheBaseColourInEveryPass) {
    const Scene coloured = panelScene(true), factored = panelScene(false);
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Pooled}) {
        SCOPED_TRACE(toString(mode));
        const Config cfg = config(true, mode);
        const std::vector<float> a = gpuImage(coloured, cfg), b = gpuImage(factored, cfg);
        ASSERT_TRUE(allFinite(a));
        EXPECT_EQ(a, b) << "COLOR_0 x texture should be the texture under a factor of the same colour";
        // And the colours are not lost: without them the panel is the texture alone.
        Scene white = coloured;
        white.primitives.back().colors.clear();
        EXPECT_NE(a, gpuImage(white, cfg));
    }
    const Config cfg = config(true, RenderMode::Pooled);
    EXPECT_EQ(referenceImage(coloured, cfg), referenceImage(factored, cfg));
}

TEST_F(AuthoredSurfaces, ASingleSidedPanelSeenFromBehindIsNotDrawnButCastsItsShadow) {
    const Scene without = panelScene(false, false), single = panelScene(false, true, false),
                twoSided = panelScene(false, true, true);
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Pooled}) {
        SCOPED_TRACE(toString(mode));
        const Config front = config(true, mode), behind = config(false, mode);
        // From the front it is drawn, single-sided or not.
        EXPECT_EQ(gpuImage(single, front), gpuImage(twoSided, front));
        EXPECT_NE(gpuImage(single, front), gpuImage(without, front));
        // From behind, the single-sided panel is not seen; the double-sided one is.
        const std::vector<float> none = gpuImage(without, behind), culled = gpuImage(single, behind),
                                 drawn = gpuImage(twoSided, behind);
        EXPECT_NE(culled, drawn) << "the double-sided panel's back should be drawn";
        // The floor in front of the camera lies in the panel's shadow either way, so the
        // culled image is darker than the bare scene's, and only there.
        EXPECT_LT(sum(culled), sum(none));
        std::size_t differ = 0;
        for (std::size_t i = 0; i < none.size(); ++i) differ += culled[i] != none[i];
        EXPECT_GT(differ, 0u);
    }
    // The reference agrees: culled from behind, drawn from the front.
    const Config behind = config(false, RenderMode::Direct);
    const std::vector<float> refCulled = referenceImage(single, behind), refDrawn = referenceImage(twoSided, behind);
    EXPECT_NE(refCulled, refDrawn);
    const Config front = config(true, RenderMode::Direct);
    EXPECT_EQ(referenceImage(single, front), referenceImage(twoSided, front));
}

TEST_F(AuthoredSurfaces, AnUnlitMaterialShowsItsColourAtAnyExposure) {
    // Orange, sRGB (255, 128, 0), filling the view; no light is needed to see it.
    Scene s;
    s.sourcePath = "test:unlit";
    const int orange = addMaterial(s, glm::vec3(1.f, 0.2158605f, 0.f), "orange");
    s.materials[std::size_t(orange)].unlit = true;
    addMesh(s, makeQuad({-3, -3, 0}, {6, 0, 0}, {0, 6, 0}), orange, "panel");
    for (float ev : {-2.f, 0.f, 1.44f}) {
        SCOPED_TRACE(ev);
        Config cfg = lookAtConfig({0, 0, 3}, {0, 0, 0}, 40.f);
        cfg.width = cfg.height = 16;
        cfg.lights.push_back(pointLight({0, 0, 2}, 5.f));
        cfg.render.exposureEv = ev;
        gpu::Renderer r(s, cfg.render, cfg.width, cfg.height);
        const gpu::RenderedFrame f = r.render(resolveFrame(s, cfg, 0));
        ref::ReferenceSettings rs;
        rs.samplesPerPixel = 1;
        rs.threads = 1;
        const ref::ReferenceImage g = ref::ReferenceRenderer(s, cfg.render, rs, cfg.width, cfg.height).render(resolveFrame(s, cfg, 0));
        const std::size_t centre = (std::size_t(8) * 16 + 8) * 4;
        for (const auto* rgba : {&f.displayRgba8, &g.displayRgba8}) {
            EXPECT_EQ(int((*rgba)[centre]), 255);
            EXPECT_NEAR(int((*rgba)[centre + 1]), 128, 1);
            EXPECT_EQ(int((*rgba)[centre + 2]), 0);
        }
    }
    // Automatic exposure meters lit surfaces alone: an unlit scene leaves nothing to meter.
    Config cfg = lookAtConfig({0, 0, 3}, {0, 0, 0}, 40.f);
    cfg.lights.push_back(pointLight({0, 0, 2}, 5.f));
    EXPECT_FALSE(gpu::meterExposureEv(s, cfg.render, 16, 16, resolveFrame(s, cfg, 0)).has_value());
}

}  // namespace
