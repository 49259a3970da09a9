// render.background: transparent (docs/config.md): frames with alpha, the
// coverage of each pixel, on the GPU and in the reference alike. An opaque box
// and, beside it over nothing, a 50% blended panel: alpha 1 on the box, 0.5
// on the panel, 0 on the background. The EXR's radiance is premultiplied (the
// image over black, bit for bit), the PNG's colour straight (the covering
// colour itself); both come back through OpenImageIO as they were written.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/image_any.h"
#include "io/formats/image_io.h"
#include "pipeline/display.h"
#include "pipeline/frame.h"
#include "reference/reference_renderer.h"
#include "hard/hard_util.h"
#include "test_util.h"

#include <cmath>

using namespace vpl;
using namespace vplhard;

namespace {

constexpr int kPx = 48;

Scene boxAndPanel() {
    Scene s;
    s.sourcePath = "test:transparent";
    addMesh(s, makeBox({-1.2f, -0.5f, -0.5f}, {-0.2f, 0.5f, 0.5f}), addMaterial(s, glm::vec3(0.7f, 0.5f, 0.3f), "box"),
            "box");
    const int panel = addMaterial(s, glm::vec3(0.2f, 0.4f, 0.9f), "panel");
    s.materials[std::size_t(panel)].baseColorFactor = glm::vec4(0.2f, 0.4f, 0.9f, 0.5f);
    s.materials[std::size_t(panel)].alphaMode = AlphaMode::Blend;
    addMesh(s, makeQuad({0.3f, -0.5f, 0.f}, {1.f, 0, 0}, {0, 1.f, 0}), panel, "panel");
    return s;
}

Config config(bool transparent) {
    Config cfg = lookAtConfig({0, 0, 4}, {0, 0, 0}, 45.f);
    cfg.width = cfg.height = kPx;
    cfg.lights.push_back(pointLight({0.5f, 1.5f, 3.f}, 8.f));
    cfg.render.mode = RenderMode::Direct;
    cfg.render.transparentBackground = transparent;
    return cfg;
}

// The coverage each pixel should have, from what its centre ray meets: the
// box (the probe's opaque surface), else the panel's rectangle on z = 0.
std::vector<float> expectedAlpha(const Scene& scene, const Config& cfg) {
    const ref::ReferenceRenderer r(scene, cfg.render, ref::ReferenceSettings{}, cfg.width, cfg.height);
    const FrameSetup frame = resolveFrame(scene, cfg, 0);
    const glm::mat4 worldFromClip = glm::inverse(frame.camera.clipFromView * frame.camera.viewFromWorld);
    const auto probe = r.probe(frame);
    std::vector<float> out;
    for (int y = 0; y < cfg.height; ++y)
        for (int x = 0; x < cfg.width; ++x) {
            if (probe[std::size_t(y) * cfg.width + x].primitive == 0) {
                out.push_back(1.f);
                continue;
            }
            const glm::vec2 ndc((x + 0.5f) / cfg.width * 2.f - 1.f, 1.f - (y + 0.5f) / cfg.height * 2.f);
            const glm::vec4 a = worldFromClip * glm::vec4(ndc, -1.f, 1.f), b = worldFromClip * glm::vec4(ndc, 1.f, 1.f);
            const glm::vec3 o = glm::vec3(a) / a.w, d = glm::vec3(b) / b.w - o;
            const glm::vec3 hit = o + d * (-o.z / d.z);
            out.push_back(hit.x > 0.3f && hit.x < 1.3f && hit.y > -0.5f && hit.y < 0.5f ? 0.5f : 0.f);
        }
    return out;
}

ref::ReferenceImage referenceOf(const Scene& scene, const Config& cfg) {
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = 1;
    rs.bounces = 0;
    rs.jitter = false;
    rs.threads = 1;
    return ref::ReferenceRenderer(scene, cfg.render, rs, cfg.width, cfg.height).render(resolveFrame(scene, cfg, 0));
}

class TransparentBackground : public vpltest::DefaultBackendTest<::testing::Test> {};

}  // namespace

TEST_F(TransparentBackground, AlphaIsTheCoverageAndTheRadianceIsPremultiplied) {
    const Scene scene = boxAndPanel();
    const std::vector<float> want = expectedAlpha(scene, config(true));
    ASSERT_GT(std::count(want.begin(), want.end(), 1.f), 100);
    ASSERT_GT(std::count(want.begin(), want.end(), 0.5f), 100);
    ASSERT_GT(std::count(want.begin(), want.end(), 0.f), 100);
    gpu::Renderer clear(scene, config(true).render, kPx, kPx);
    const gpu::RenderedFrame t = clear.render(resolveFrame(scene, config(true), 0));
    gpu::Renderer black(scene, config(false).render, kPx, kPx);
    const gpu::RenderedFrame o = black.render(resolveFrame(scene, config(false), 0));
    ASSERT_EQ(t.alpha.size(), std::size_t(kPx * kPx));
    EXPECT_TRUE(o.alpha.empty()) << "an opaque frame carries no alpha";
    EXPECT_EQ(t.linearRgb, o.linearRgb) << "premultiplied radiance is the image over black";
    int checked = 0;
    for (std::size_t i = 0; i < want.size(); ++i) {
        EXPECT_NEAR(t.alpha[i], want[i], 1e-3f) << "pixel " << i;
        EXPECT_EQ(int(t.displayRgba8[i * 4 + 3]), int(std::lround(want[i] * 255.f))) << "pixel " << i;
        EXPECT_EQ(int(o.displayRgba8[i * 4 + 3]), 255);
        if (want[i] == 1.f) {  // covered: the colour is the opaque image's, to the byte
            for (int c = 0; c < 3; ++c) EXPECT_EQ(t.displayRgba8[i * 4 + c], o.displayRgba8[i * 4 + c]) << "pixel " << i;
            ++checked;
        }
    }
    EXPECT_GT(checked, 100);
    // The PNG's straight colour is the CPU's display of the premultiplied radiance (pipeline/display.h).
    EXPECT_EQ(displayRgba8(t.linearRgb, 0.f, config(true).render.toneMap, t.alpha), t.displayRgba8);
}

TEST_F(TransparentBackground, TheReferenceGivesTheSameCoverage) {
    const Scene scene = boxAndPanel();
    const ref::ReferenceImage r = referenceOf(scene, config(true));
    const ref::ReferenceImage black = referenceOf(scene, config(false));
    gpu::Renderer gpuRenderer(scene, config(true).render, kPx, kPx);
    const gpu::RenderedFrame g = gpuRenderer.render(resolveFrame(scene, config(true), 0));
    ASSERT_EQ(r.alpha.size(), g.alpha.size());
    EXPECT_TRUE(black.alpha.empty());
    EXPECT_EQ(r.linearRgb, black.linearRgb);
    for (std::size_t i = 0; i < r.alpha.size(); ++i) EXPECT_NEAR(r.alpha[i], g.alpha[i], 1e-3f) << "pixel " << i;
    // Jittered camera rays: a fractional coverage along the box's edges, between 0 and 1.
    ref::ReferenceSettings aa;
    aa.samplesPerPixel = 16;
    aa.bounces = 0;
    aa.threads = 1;
    aa.jitter = true;
    const ref::ReferenceImage soft =
        ref::ReferenceRenderer(scene, config(true).render, aa, kPx, kPx).render(resolveFrame(scene, config(true), 0));
    int between = 0;
    for (float a : soft.alpha) between += a > 0.02f && a < 0.98f && std::abs(a - 0.5f) > 0.02f;
    EXPECT_GT(between, 10) << "edge pixels partly covered";
}

TEST_F(TransparentBackground, AlphaRoundTripsThroughPngAndExrReadWithOpenImageIo) {
    const Scene scene = boxAndPanel();
    gpu::Renderer renderer(scene, config(true).render, kPx, kPx);
    const gpu::RenderedFrame f = renderer.render(resolveFrame(scene, config(true), 0));
    const auto dir = vpltest::freshTempDir("transparent_background");
    const std::string exr = (dir / "f.exr").string(), png = (dir / "f.png").string();
    writeExr(exr, ImageRgbF{kPx, kPx, f.linearRgb, f.alpha});
    writePng(png, ImageRgba8{kPx, kPx, f.displayRgba8});
    EXPECT_EQ(readImageInfo(exr).channels, 4);
    EXPECT_EQ(readImageInfo(png).channels, 4);
    const ImageRgbF e = readImageRgbF(exr);
    EXPECT_EQ(e.rgb, f.linearRgb);
    EXPECT_EQ(e.alpha, f.alpha);
    EXPECT_EQ(readExr(exr).alpha, f.alpha);  // and through the project's own reader
    // OIIO takes a PNG's alpha as straight and associates it on reading: R, G, B
    // come back multiplied by A, which is what the PNG's straight colour means.
    const ImageRgbF p = readImageRgbF(png);
    ASSERT_EQ(p.alpha.size(), std::size_t(kPx * kPx));
    for (std::size_t i = 0; i < p.alpha.size(); ++i) {
        const float a = f.displayRgba8[i * 4 + 3] / 255.f;
        EXPECT_NEAR(p.alpha[i], a, 1e-6f) << "pixel " << i;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(p.rgb[i * 3 + c], f.displayRgba8[i * 4 + c] / 255.f * a, 1.5f / 255.f);
    }
}
