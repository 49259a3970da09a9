// The ground as a shadow catcher (pipeline/ground.h) on the GPU and in the
// reference: a box on the catcher under a directional light, over a
// transparent background. Where nothing shadows the ground its alpha is 0 (it
// is not seen); in the box's shadow it is 1 (the light it loses, all of it);
// the box itself is opaque. The bounce the box throws onto the ground is
// added colour, on both renderers alike; a visible ground is an opaque surface.
// The GPU's cases run on both back ends (EGL and OSMesa).
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/frame.h"
#include "pipeline/ground.h"
#include "reference/reference_renderer.h"
#include "hard/hard_util.h"
#include "test_util.h"

#include <cmath>
#include <cstdio>

using namespace vpl;
using namespace vplhard;

namespace {

constexpr int kPx = 64;
const glm::vec3 kBoxLo(-0.5f, 0.f, -0.5f), kBoxHi(0.5f, 1.f, 0.5f);
const glm::vec3 kLightDir = glm::normalize(glm::vec3(0.5f, -1.f, 0.3f));

Scene boxOnGround(bool catcher) {
    Scene s;
    s.sourcePath = "test:catcher";
    addMesh(s, makeBox(kBoxLo, kBoxHi), addMaterial(s, glm::vec3(0.7f, 0.5f, 0.3f), "box"), "box");
    recomputeBounds(s);
    GroundSpec g;
    g.present = true;
    g.shadowCatcher = catcher;
    g.radius = 3.f;
    addGround(s, g);
    return s;
}

Config config(RenderMode mode) {
    Config cfg = lookAtConfig({0.f, 3.f, 5.f}, {0.f, 0.3f, 0.f}, 50.f);
    cfg.width = cfg.height = kPx;
    cfg.lights.push_back(directionalLight(kLightDir, 3.f));
    cfg.render = smallIndirect(cfg.render, mode);
    cfg.render.transparentBackground = true;
    return cfg;
}

// Does the ray from p toward the light meet the box? (slabs)
bool shadowed(const glm::vec3& p) {
    const glm::vec3 d = -kLightDir;
    float t0 = 0.f, t1 = 1e9f;
    for (int a = 0; a < 3; ++a) {
        const float ta = (kBoxLo[a] - p[a]) / d[a], tb = (kBoxHi[a] - p[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    return t0 <= t1;
}

// Ground pixels by what their centre sees: 2 deep in the box's shadow (and 0.15
// around), 0 lit with nothing shadowed within 0.15 and off the box's foot, 1 between.
struct GroundPixels {
    std::vector<int> inShadow, lit;
};
GroundPixels groundPixels(const Scene& scene, const Config& cfg) {
    const ref::ReferenceRenderer r(scene, cfg.render, ref::ReferenceSettings{}, cfg.width, cfg.height);
    const FrameSetup frame = resolveFrame(scene, cfg, 0);
    const glm::mat4 worldFromClip = glm::inverse(frame.camera.clipFromView * frame.camera.viewFromWorld);
    const auto probe = r.probe(frame);
    GroundPixels out;
    for (int y = 0; y < cfg.height; ++y)
        for (int x = 0; x < cfg.width; ++x) {
            const int i = y * cfg.width + x;
            if (probe[std::size_t(i)].primitive != 1) continue;
            const glm::vec2 ndc((x + 0.5f) / cfg.width * 2.f - 1.f, 1.f - (y + 0.5f) / cfg.height * 2.f);
            const glm::vec4 a = worldFromClip * glm::vec4(ndc, -1.f, 1.f), b = worldFromClip * glm::vec4(ndc, 1.f, 1.f);
            const glm::vec3 o = glm::vec3(a) / a.w, d = glm::vec3(b) / b.w - o;
            const glm::vec3 p = o + d * (-o.y / d.y);
            int n = 0;
            for (float dx : {-0.15f, 0.f, 0.15f})
                for (float dz : {-0.15f, 0.f, 0.15f}) n += shadowed(p + glm::vec3(dx, 0.f, dz));
            const bool nearFoot = std::abs(p.x) < 0.8f && std::abs(p.z) < 0.8f;
            if (n == 9) out.inShadow.push_back(i);
            if (n == 0 && !nearFoot) out.lit.push_back(i);
        }
    return out;
}

ref::ReferenceImage referenceOf(const Scene& scene, const Config& cfg, int bounces) {
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = bounces > 0 ? 128 : 1;
    rs.bounces = bounces;
    rs.jitter = false;
    rs.threads = 2;
    return ref::ReferenceRenderer(scene, cfg.render, rs, cfg.width, cfg.height).render(resolveFrame(scene, cfg, 0));
}

class ShadowCatcher : public vpltest::GlBackendTest {};

}  // namespace

TEST(Ground, ShadowCatcherPixelIsTheLightTheSceneTakesOrAdds) {
    EXPECT_EQ(shadowCatcherPixel(glm::vec3(0.5f), 0.5f).alpha, 0.f);      // as lit as with nothing in the way
    EXPECT_NEAR(shadowCatcherPixel(glm::vec3(0.1f), 0.4f).alpha, 0.75f, 1e-6f);  // a quarter of the light left
    EXPECT_EQ(shadowCatcherPixel(glm::vec3(0.1f), 0.4f).colour, glm::vec3(0.f));
    const CatcherPixel brighter = shadowCatcherPixel(glm::vec3(0.6f, 0.4f, 0.2f), 0.2f);  // the bounce adds light
    EXPECT_EQ(brighter.alpha, 0.f);
    const float y = 0.2126f * 0.6f + 0.7152f * 0.4f + 0.0722f * 0.2f;
    EXPECT_NEAR(brighter.colour.x, 0.6f * (1.f - 0.2f / y), 1e-5f);
    EXPECT_EQ(shadowCatcherPixel(glm::vec3(0.3f), 0.f).alpha, 0.f) << "no light reaches it: not seen";
}

TEST(Ground, StandsUnderTheSceneWithoutMovingTheFraming) {
    Scene s;
    addMesh(s, makeBox({-1.f, 2.f, -1.f}, {1.f, 4.f, 3.f}), addMaterial(s, glm::vec3(0.5f)), "box");
    recomputeBounds(s);
    const Bounds before = s.bounds;
    const FrameSetup framed = resolveFrame(s, Config{}, 0);
    GroundSpec g;
    g.present = true;
    addGround(s, g);
    ASSERT_EQ(s.primitives.size(), 2u);
    const Primitive& disc = s.primitives[1];
    EXPECT_EQ(disc.bounds.min.y, 2.f) << "at the bounds' bottom";
    EXPECT_NEAR(disc.bounds.max.x - before.center().x, kGroundExtentRadii * before.radius(), 1e-4f);
    EXPECT_TRUE(s.materials.back().doubleSided);
    EXPECT_FALSE(s.materials.back().shadowCatcher);
    EXPECT_EQ(s.subject().min, before.min);
    EXPECT_EQ(s.subject().max, before.max);
    EXPECT_LT(s.bounds.min.x, before.min.x) << "the lights' bounds hold the ground";
    const FrameSetup withGround = resolveFrame(s, Config{}, 0);
    EXPECT_EQ(withGround.camera.position, framed.camera.position) << "the automatic camera frames the subject";
    EXPECT_EQ(withGround.lights[0].position, framed.lights[0].position) << "and so does the studio rig";
    g.height = 1.5f;
    g.radius = 10.f;
    addGround(s, g);
    EXPECT_EQ(s.primitives[2].bounds.max.y, 1.5f);
    EXPECT_NEAR(s.primitives[2].bounds.max.x - before.center().x, 10.f, 1e-4f);
    Scene empty;
    EXPECT_THROW(addGround(empty, g), InputError);
}

TEST_P(ShadowCatcher, IsSeenOnlyInTheShadowOnBothRenderers) {
    const Scene scene = boxOnGround(true);
    const Config cfg = config(RenderMode::Direct);
    const GroundPixels px = groundPixels(scene, cfg);
    ASSERT_GT(px.inShadow.size(), 20u);
    ASSERT_GT(px.lit.size(), 400u);
    gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
    const gpu::RenderedFrame f = renderer.render(resolveFrame(scene, cfg, 0));
    const ref::ReferenceImage truth = referenceOf(scene, cfg, 0);
    ASSERT_EQ(f.alpha.size(), std::size_t(kPx * kPx));
    const auto check = [&](const char* who, const std::vector<float>& alpha, const std::vector<float>& rgb) {
        float worstLit = 0.f, worstShadow = 1.f, added = 0.f;
        for (int i : px.lit) {
            worstLit = std::max(worstLit, alpha[std::size_t(i)]);
            added = std::max(added, std::abs(rgb[std::size_t(i) * 3]));
        }
        for (int i : px.inShadow) worstShadow = std::min(worstShadow, alpha[std::size_t(i)]);
        std::printf("[ measured ] %s: alpha at most %.5f and colour at most %.5f where no shadow falls, alpha at "
                    "least %.4f in the shadow\n", who, worstLit, added, worstShadow);
        EXPECT_LT(worstLit, 1e-4f) << who;
        EXPECT_LT(added, 1e-4f) << who << ": nothing added where nothing happens";
        EXPECT_GT(worstShadow, 0.99f) << who;
    };
    check("GPU", f.alpha, f.linearRgb);
    check("reference", truth.alpha, truth.linearRgb);
    // The box is opaque on both; the ground's alpha agrees pixel for pixel but at the shadow's edges (PCF).
    int agree = 0, ground = 0;
    for (std::size_t i = 0; i < f.alpha.size(); ++i) {
        if (truth.alpha[i] == 1.f && f.alpha[i] == 1.f) continue;
        ++ground;
        agree += std::abs(f.alpha[i] - truth.alpha[i]) < 0.05f;
    }
    EXPECT_GT(agree, ground * 95 / 100);
}

TEST_P(ShadowCatcher, KeepsTheBoxsBounceOnBothRenderers) {
    const Scene scene = boxOnGround(true);
    // Most of the light's RSM is ground, which cannot light itself: enough VPLs
    // that the box's few carry its bounce (at 64 VPLs and a 64² RSM, the GPU's was 0.23 of the reference's).
    Config cfg = config(RenderMode::Rsm);
    cfg.render.vplCount = 1024;
    cfg.render.rsmSize = 128;
    gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
    const gpu::RenderedFrame f = renderer.render(resolveFrame(scene, cfg, 0));
    const ref::ReferenceImage truth = referenceOf(scene, cfg, 1);
    // The ground's added light (alpha 0, colour > 0): the box's bounce, orange.
    const GroundPixels px = groundPixels(scene, cfg);
    double gpuAdded = 0, refAdded = 0;
    for (std::size_t i = 0; i < f.alpha.size(); ++i) {
        if (truth.alpha[i] == 1.f) continue;  // the box
        gpuAdded += f.linearRgb[i * 3];
        refAdded += truth.linearRgb[i * 3];
    }
    std::printf("[ measured ] the bounce on the catcher (red, summed): GPU %.4f, reference %.4f\n", gpuAdded, refAdded);
    EXPECT_GT(refAdded, 0.05);
    EXPECT_NEAR(gpuAdded / refAdded, 1.0, 0.3);
    float worstLit = 0.f;
    for (int i : px.lit) worstLit = std::max(worstLit, f.alpha[std::size_t(i)]);
    EXPECT_LT(worstLit, 1e-4f) << "the bounce adds light: it takes none";
}

TEST_P(ShadowCatcher, AVisibleGroundIsAnOpaqueSurface) {
    const Scene scene = boxOnGround(false);
    const Config cfg = config(RenderMode::Direct);
    const GroundPixels px = groundPixels(scene, cfg);
    gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
    const gpu::RenderedFrame f = renderer.render(resolveFrame(scene, cfg, 0));
    const ref::ReferenceImage truth = referenceOf(scene, cfg, 0);
    for (int i : px.lit) {
        EXPECT_EQ(f.alpha[std::size_t(i)], 1.f);
        EXPECT_EQ(truth.alpha[std::size_t(i)], 1.f);
        // Lambertian 0.8 under 3 lux at cos = |dir.y|: 0.8 / pi x 3 x cos.
        EXPECT_NEAR(truth.linearRgb[std::size_t(i) * 3], 0.8f / 3.14159265f * 3.f * -kLightDir.y, 1e-4f);
        EXPECT_NEAR(f.linearRgb[std::size_t(i) * 3], truth.linearRgb[std::size_t(i) * 3], 1e-3f);
    }
}

VPL_ON_BOTH_BACKENDS(ShadowCatcher);
