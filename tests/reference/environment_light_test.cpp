// The environment light (pipeline/environment.h) on the GPU and in the
// reference. The white furnace: a diffuse sphere in a uniform environment of
// radiance L shows L x albedo everywhere (nothing occludes a convex body's
// hemisphere), exactly in the reference and within the directional cut's
// error on the GPU. The project's own sky (a gradient and a small sun) over a
// ground: the GPU's image, background included, against the reference.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/environment_source.h"
#include "io/formats/image_any.h"
#include "io/formats/image_io.h"
#include "pipeline/frame.h"
#include "pipeline/metrics.h"
#include "pipeline/procedural.h"
#include "pipeline/studio_rig.h"
#include "reference/reference_renderer.h"
#include "hard/hard_util.h"
#include "test_util.h"

#include <cmath>
#include <cstdio>

using namespace vpl;
using namespace vplhard;

namespace {

constexpr int kPx = 64;
constexpr float kAlbedo = 0.8f;
constexpr float kL = 0.5f;

MeshData sphere(float radius, const glm::vec3& centre) {
    std::vector<glm::vec2> profile;
    constexpr int kRings = 24;
    for (int i = 0; i <= kRings; ++i) {
        const float a = -1.5707963f + 3.14159265f * float(i) / kRings;
        profile.push_back({radius * std::cos(a), radius * std::sin(a)});
    }
    profile.front().x = profile.back().x = 0.f;
    LatheOptions o;
    o.segments = 48;
    o.creaseAngleRad = 3.f;
    MeshData m = makeLathe(profile, o);
    for (auto& p : m.positions) p += centre;
    return m;
}

Scene furnaceScene() {
    Scene s;
    s.sourcePath = "test:furnace";
    addMesh(s, sphere(1.f, glm::vec3(0.f)), addMaterial(s, glm::vec3(kAlbedo), "sphere"), "sphere");
    recomputeBounds(s);
    s.environment = std::make_shared<const Environment>(Environment::uniform(glm::vec3(kL)));
    return s;
}

Scene skyScene() {
    Scene s;
    s.sourcePath = "test:sky";
    addMesh(s, makeQuad({-3, 0, 3}, {6, 0, 0}, {0, 0, -6}), addMaterial(s, glm::vec3(0.6f), "ground"), "ground");
    addMesh(s, sphere(0.8f, {0.f, 0.8f, 0.f}), addMaterial(s, {0.7f, 0.45f, 0.3f}, "sphere"), "sphere");
    recomputeBounds(s);
    s.environment = std::make_shared<const Environment>(skyEnvironment(128, 64, 35.f, 3.f));
    return s;
}

Config config(RenderMode mode, int environmentLights = kDefaultEnvironmentLights) {
    Config cfg = lookAtConfig({0, 1.6f, 4.5f}, {0, 0.6f, 0}, 45.f);
    cfg.width = cfg.height = kPx;
    cfg.environment.present = true;
    cfg.render = smallIndirect(cfg.render, mode);
    cfg.render.environmentBackground = true;
    cfg.render.environmentLights = environmentLights;
    return cfg;
}

ref::ReferenceImage reference(const Scene& scene, const Config& cfg, int spp, int bounces) {
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = spp;
    rs.bounces = bounces;
    rs.threads = 2;
    return ref::ReferenceRenderer(scene, cfg.render, rs, cfg.width, cfg.height).render(resolveFrame(scene, cfg, 0));
}

std::vector<int> pixelsOf(const Scene& scene, const Config& cfg, int primitive) {
    const ref::ReferenceRenderer r(scene, cfg.render, ref::ReferenceSettings{}, cfg.width, cfg.height);
    std::vector<int> out;
    const auto probe = r.probe(resolveFrame(scene, cfg, 0));
    for (std::size_t i = 0; i < probe.size(); ++i)
        if (probe[i].primitive == primitive) out.push_back(int(i));
    return out;
}

class EnvironmentLit : public vpltest::DefaultBackendTest<::testing::Test> {};

}  // namespace

TEST_F(EnvironmentLit, TheReferenceFurnaceShowsRadianceTimesAlbedo) {
    const Scene scene = furnaceScene();
    const Config cfg = config(RenderMode::Direct);
    const std::vector<int> sphere = pixelsOf(scene, cfg, 0), background = pixelsOf(scene, cfg, -1);
    ASSERT_GT(sphere.size(), 400u);
    ASSERT_GT(background.size(), 400u);
    for (int bounces : {0, 1}) {
        const ref::ReferenceImage img = reference(scene, cfg, 64, bounces);
        double sum = 0, worst = 0;
        for (int i : sphere) {
            const double v = img.linearRgb[std::size_t(i) * 3];
            sum += v;
            worst = std::max(worst, std::abs(v / (kL * kAlbedo) - 1.0));
        }
        std::printf("[ measured ] reference furnace, %d bounce(s): mean / (L albedo) %.5f, worst pixel %.4f\n", bounces,
                    sum / double(sphere.size()) / (kL * kAlbedo), worst);
        EXPECT_NEAR(sum / double(sphere.size()), kL * kAlbedo, 0.005 * kL * kAlbedo);
        EXPECT_LT(worst, 0.2) << "64 MIS pairs per pixel (measured 0.131)";
        for (int i : background) EXPECT_EQ(img.linearRgb[std::size_t(i) * 3 + 1], kL) << "the environment behind";
    }
}

TEST_F(EnvironmentLit, TheGpuFurnaceIsWithinTheCutsError) {
    const Scene scene = furnaceScene();
    const std::vector<int> sphere = pixelsOf(scene, config(RenderMode::Direct), 0);
    double worstAt[2] = {0, 0}, meanAt[2] = {0, 0};
    const int counts[2] = {16, 64};
    for (int k = 0; k < 2; ++k) {
        const Config cfg = config(RenderMode::Direct, counts[k]);
        gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
        const gpu::RenderedFrame f = renderer.render(resolveFrame(scene, cfg, 0));
        double sum = 0;
        for (int i : sphere) {
            const double v = f.linearRgb[std::size_t(i) * 3];
            sum += v;
            worstAt[k] = std::max(worstAt[k], std::abs(v / (kL * kAlbedo) - 1.0));
        }
        meanAt[k] = sum / double(sphere.size()) / (kL * kAlbedo);
        // The background is the environment's texel, as in the reference.
        EXPECT_FLOAT_EQ(f.linearRgb[1], kL);
    }
    std::printf("[ measured ] GPU furnace: mean / (L albedo) %.4f at 16 lights, %.4f at 64; worst pixel %.4f, %.4f\n",
                meanAt[0], meanAt[1], worstAt[0], worstAt[1]);
    EXPECT_NEAR(meanAt[1], 1.0, 0.03);
    EXPECT_LT(worstAt[1], 0.15);
    EXPECT_LT(worstAt[1], worstAt[0]) << "more lights, closer to the furnace";
}

// The sky over a ground, every mode with indirect light against the reference
// with one bounce; the background pixel for pixel.
TEST_F(EnvironmentLit, TheSkyAgreesWithTheReference) {
    const Scene scene = skyScene();
    const Config base = config(RenderMode::Direct);
    const ref::ReferenceImage truth = reference(scene, base, 64, 1);
    const std::vector<int> background = pixelsOf(scene, base, -1);
    ASSERT_GT(background.size(), 200u);
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled}) {
        const Config cfg = config(mode);
        gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
        const gpu::RenderedFrame f = renderer.render(resolveFrame(scene, cfg, 0));
        const double relMse = radianceErrors(f.linearRgb, truth.linearRgb).relMse();
        double gpuSum = 0, refSum = 0;
        for (std::size_t i = 0; i < f.linearRgb.size(); ++i) {
            gpuSum += f.linearRgb[i];
            refSum += truth.linearRgb[i];
        }
        std::printf("[ measured ] sky, %s, %d lights: relMSE %.5f, energy GPU / reference %.4f\n", toString(mode),
                    cfg.render.environmentLights, relMse, gpuSum / refSum);
        int same = 0;
        for (int i : background)
            same += std::abs(f.linearRgb[std::size_t(i) * 3] - truth.linearRgb[std::size_t(i) * 3]) <=
                    1e-4f * truth.linearRgb[std::size_t(i) * 3];
        EXPECT_GE(same, int(background.size()) * 95 / 100) << "the same texels behind the scene";
        if (mode != RenderMode::Direct) {
            EXPECT_NEAR(gpuSum / refSum, 1.0, 0.1);
            EXPECT_LT(relMse, 0.05);
        }
    }
}

// A turntable carries the environment with the camera: the background the
// camera sees is the same at every frame, and so is the sphere's light.
TEST_F(EnvironmentLit, ATurntableTurnsTheEnvironmentWithTheCamera) {
    const Scene scene = skyScene();
    Config cfg = config(RenderMode::Direct);
    cfg.turntable.enabled = true;
    cfg.turntable.periodFrames = 4.0;
    cfg.frames.end = 3;
    gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
    const gpu::RenderedFrame a = renderer.render(resolveFrame(scene, cfg, 0));
    const gpu::RenderedFrame b = renderer.render(resolveFrame(scene, cfg, 1));
    const std::vector<int> background = pixelsOf(scene, cfg, -1);
    int same = 0;
    for (int i : background) same += a.linearRgb[std::size_t(i) * 3] == b.linearRgb[std::size_t(i) * 3];
    EXPECT_GE(same, int(background.size()) * 95 / 100);
    EXPECT_LT(relativeL1(a, b), 0.02) << "a symmetric scene under a turning studio looks the same";
}

// An environment image file, read through OpenImageIO as the vplpool binary
// reads it (cli/main.cpp installs the reader): the texels as written, times
// the intensity; and the size limit is read from the header.
TEST(EnvironmentFile, AnExrComesBackAsWritten) {
    const Environment sky = skyEnvironment(64, 32);
    const auto dir = vpltest::freshTempDir("environment_file");
    const std::string exr = (dir / "sky.exr").string();
    writeExr(exr, ImageRgbF{64, 32, sky.texels(), {}});
    setEnvironmentImageReader(&readEnvironmentImage);
    EnvironmentSpec spec;
    spec.present = true;
    spec.file = exr;
    spec.intensity = 2.f;
    const auto env = loadEnvironment(spec);
    ASSERT_TRUE(env);
    ASSERT_EQ(env->texels().size(), sky.texels().size());
    for (std::size_t i = 0; i < sky.texels().size(); ++i) EXPECT_FLOAT_EQ(env->texels()[i], 2.f * sky.texels()[i]);
    EXPECT_THROW(readEnvironmentImage(exr, 64 * 32 - 1), InputError);
    setEnvironmentImageReader(nullptr);
    try {
        loadEnvironment(spec);
        ADD_FAILURE() << "a file loads without a reader";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("OpenImageIO"), std::string::npos) << e.what();
    }
}

// The studio rig's dim uniform environment (pipeline/studio_rig.h): a frame
// without light gets it with the spots, on both renderers. It is the same light
// as a config's uniform environment of its radiance with lights: studio (the
// same images, byte for byte, on both), and the GPU's image of it agrees with
// the reference's: rsm within the sky's bound above; pooled, whose pool is
// shared by the rig's 11 lights (their holes' flux on the unpooled VPLs, which
// have no visibility), within a looser one (docs/accuracy.md, "The studio
// rig's environment").
TEST_F(EnvironmentLit, TheStudioRigsEnvironmentLightsBothRenderers) {
    Scene bare = skyScene();
    bare.environment = nullptr;
    Config rigged = config(RenderMode::Pooled);
    rigged.environment.present = false;
    rigged.render.environmentBackground = false;
    rigged.render.environmentLights = 0;  // the rig's default
    Scene lit = skyScene();
    lit.environment = std::make_shared<const Environment>(Environment::uniform(glm::vec3(kStudioEnvironmentRadiance)));
    Config asked = rigged;
    asked.environment.present = true;
    asked.studioLights = true;
    asked.render.environmentLights = kStudioEnvironmentLights;
    const FrameSetup frame = resolveFrame(bare, rigged, 0);
    ASSERT_EQ(frame.lights.size(), 3u + std::size_t(kStudioEnvironmentLights));

    const ref::ReferenceImage truth = reference(bare, rigged, 64, 1);
    EXPECT_EQ(truth.linearRgb, reference(lit, asked, 64, 1).linearRgb);
    gpu::Renderer renderer(bare, rigged.render, kPx, kPx);
    EXPECT_EQ(renderer.render(frame).linearRgb,
              gpu::Renderer(lit, asked.render, kPx, kPx).render(resolveFrame(lit, asked, 0)).linearRgb);

    // What the environment adds: the reference without it (the spots alone) is darker.
    Scene dark = lit;
    dark.environment = std::make_shared<const Environment>(Environment::uniform(glm::vec3(0.f)));
    const ref::ReferenceImage spots = reference(dark, asked, 64, 1);
    const auto sum = [](const std::vector<float>& v) {
        double s = 0;
        for (float x : v) s += x;
        return s;
    };
    const double refSum = sum(truth.linearRgb);
    EXPECT_LT(sum(spots.linearRgb) / refSum, 0.95) << "the environment adds light where the spots do not reach";
    for (RenderMode mode : {RenderMode::Rsm, RenderMode::Pooled}) {
        Config c = rigged;
        c.render.mode = mode;
        const std::vector<float> image = gpu::Renderer(bare, c.render, kPx, kPx).render(frame).linearRgb;
        const double relMse = radianceErrors(image, truth.linearRgb).relMse();
        std::printf("[ measured ] the rig and its environment, %s: GPU / reference energy %.4f, relMSE %.5f; "
                    "the spots alone carry %.4f of the energy\n",
                    toString(mode), sum(image) / refSum, relMse, sum(spots.linearRgb) / refSum);
        EXPECT_NEAR(sum(image) / refSum, 1.0, 0.1) << toString(mode);
        EXPECT_LT(relMse, mode == RenderMode::Rsm ? 0.05 : 0.25) << toString(mode) << " (measured 0.0188 / 0.144)";
    }
}
