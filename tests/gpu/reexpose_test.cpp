// Renderer::reexpose, which `exposure_ev: auto` uses to show a run's first
// frame at the EV metered on it: the images are those of a renderer made
// with that exposure, byte for byte, and so are the frames after it (pooled
// mode's carried pool included); a frame the targets do not hold is refused.
#include "hard/hard_util.h"

using namespace vpl;
using namespace vplhard;

namespace {

class Reexpose : public vpltest::DefaultBackendTest<::testing::Test> {};

TEST_F(Reexpose, ShowsTheFrameAsARendererWithThatExposureDraws) {
    Scene scene = closedRoom({-2, 0, -2}, {2, 3, 2}, glm::vec3(0.7f));
    const int unlit = addMaterial(scene, glm::vec3(0.9f, 0.3f, 0.1f), "sign");
    scene.materials[std::size_t(unlit)].unlit = true;
    addMesh(scene, makeQuad({-0.5f, 0.5f, -1.9f}, {1, 0, 0}, {0, 1, 0}), unlit, "sign");
    Config cfg = lookAtConfig({0, 1.5f, 1.8f}, {0, 1, -2}, 70.f);
    cfg.lights.push_back(spotLight({1.f, 2.8f, 1.f}, {0, 0, 0}, 40.f, 30.f, 60.f));
    cfg.render = smallIndirect(cfg.render, RenderMode::Pooled);
    const float ev = 1.37f;
    RenderSettings metered = cfg.render;
    metered.exposureEv = ev;
    gpu::Renderer asked(scene, cfg.render, kSize, kSize), direct(scene, metered, kSize, kSize);
    const FrameSetup f0 = resolveFrame(scene, cfg, 0), f1 = resolveFrame(scene, cfg, 1);
    const gpu::RenderedFrame at0 = asked.render(f0);
    const gpu::RenderedFrame shown = asked.reexpose(f0, ev), expected = direct.render(f0);
    EXPECT_NE(at0.displayRgba8, shown.displayRgba8);
    EXPECT_EQ(shown.displayRgba8, expected.displayRgba8);
    EXPECT_EQ(shown.linearRgb, expected.linearRgb);
    // The exposure holds for the next frame, and the pool went on as the other's did.
    const gpu::RenderedFrame next = asked.render(f1), nextExpected = direct.render(f1);
    EXPECT_EQ(next.displayRgba8, nextExpected.displayRgba8);
    EXPECT_EQ(next.linearRgb, nextExpected.linearRgb);
    EXPECT_THROW(asked.reexpose(f0, 0.f), std::logic_error) << "the targets hold frame 1 now";
}

}  // namespace
