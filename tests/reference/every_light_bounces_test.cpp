// Indirect light from every light that is on (pipeline/vpl_lights.h), on the
// GPU and in the reference: three spots, each lighting one wall of a room
// alone, so the floor in view is lit by the walls' bounce only. Before the
// lights shared the VPL budget, only the first light bounced and the floor
// had a third of its light; now every mode's floor carries the reference's
// (indirect from all lights, its default), and a light switched off takes
// its bounce with it.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/frame.h"
#include "pipeline/metrics.h"
#include "reference/reference_renderer.h"
#include "hard/hard_util.h"

using namespace vpl;
using namespace vplhard;

namespace {

constexpr int kPx = 64;

// A floor, three walls (back grey, left red, right green) and three narrow
// spots, each on one wall: the floor below the camera sees no light directly.
Scene threeWalls() {
    Scene s;
    s.sourcePath = "test:three_walls";
    addMesh(s, makeQuad({-2, 0, 2}, {4, 0, 0}, {0, 0, -4}), addMaterial(s, glm::vec3(0.8f), "floor"), "floor");
    addMesh(s, makeQuad({-2, 0, -2}, {4, 0, 0}, {0, 2.5f, 0}), addMaterial(s, glm::vec3(0.7f), "back"), "back");
    addMesh(s, makeQuad({-2, 0, 2}, {0, 0, -4}, {0, 2.5f, 0}), addMaterial(s, {0.8f, 0.2f, 0.1f}, "left"), "left");
    addMesh(s, makeQuad({2, 0, -2}, {0, 0, 4}, {0, 2.5f, 0}), addMaterial(s, {0.1f, 0.7f, 0.2f}, "right"), "right");
    return s;
}

Config config(RenderMode mode) {
    Config cfg = lookAtConfig({0, 3.2f, 2.4f}, {0, 0.2f, -0.4f}, 60.f);
    cfg.width = cfg.height = kPx;
    LightSpec back = spotLight({0, 1.8f, 1.5f}, {0, 1.6f, -2.f}, 60.f, 8.f, 12.f);
    back.name = "back";
    LightSpec left = spotLight({1.f, 1.8f, 0.f}, {-2.f, 1.6f, 0.f}, 60.f, 8.f, 12.f);
    left.name = "left";
    LightSpec right = spotLight({-1.f, 1.8f, 0.f}, {2.f, 1.6f, 0.f}, 60.f, 8.f, 12.f);
    right.name = "right";
    cfg.lights = {back, left, right};
    cfg.render = smallIndirect(cfg.render, mode);
    cfg.render.vplCount = 96;
    cfg.render.unpooledVpls = 16;
    return cfg;
}

std::vector<float> reference(const Scene& scene, const FrameSetup& setup, const Config& cfg, bool allLights) {
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = 32;
    rs.bounces = 1;
    rs.jitter = false;
    rs.threads = 2;
    rs.indirectFromAllLights = allLights;
    const ref::ReferenceRenderer r(scene, cfg.render, rs, cfg.width, cfg.height);
    return r.render(setup).linearRgb;
}

// The floor's pixels in view: lit by the walls' bounce alone.
std::vector<bool> floorPixels(const Scene& scene, const FrameSetup& setup, const Config& cfg) {
    ref::ReferenceSettings rs;
    const ref::ReferenceRenderer r(scene, cfg.render, rs, cfg.width, cfg.height);
    std::vector<bool> out;
    for (const auto& p : r.probe(setup)) out.push_back(p.primitive == 0);
    return out;
}

// Sum of the floor's radiance, per channel summed.
double floorSum(const std::vector<float>& rgb, const std::vector<bool>& floor) {
    double sum = 0;
    for (std::size_t i = 0; i < floor.size(); ++i)
        if (floor[i]) sum += double(rgb[3 * i]) + rgb[3 * i + 1] + rgb[3 * i + 2];
    return sum;
}

class EveryLightBounces : public vpltest::DefaultBackendTest<::testing::TestWithParam<RenderMode>> {};

}  // namespace

TEST_P(EveryLightBounces, TheFloorCarriesTheBounceOfEveryLight) {
    const Scene scene = threeWalls();
    const Config cfg = config(GetParam());
    const FrameSetup setup = resolveFrame(scene, cfg, 0);
    const std::vector<bool> floor = floorPixels(scene, setup, cfg);
    ASSERT_GT(std::count(floor.begin(), floor.end(), true), kPx * kPx / 4);
    const double all = floorSum(reference(scene, setup, cfg, true), floor);
    const double first = floorSum(reference(scene, setup, cfg, false), floor);
    gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
    const gpu::RenderedFrame image = renderer.render(setup);
    const double gpuFloor = floorSum(image.linearRgb, floor);
    std::printf("[ measured ] %s: floor radiance GPU / reference (all lights) %.4f; the first light's bounce alone is "
                "%.4f of it; VPLs pooled %d, unpooled %d, shadow maps %d\n",
                toString(GetParam()), gpuFloor / all, first / all, image.pool.size, image.pool.unpooled,
                image.pool.shadowMaps);
    // The first light's bounce is under half the floor's light (measured 0.464): the other two carry the rest.
    EXPECT_LT(first / all, 0.6);
    // Measured (llvmpipe, 64 x 64): rsm 0.9988, allsm 0.9987, pooled 1.0000.
    EXPECT_NEAR(gpuFloor / all, 1.0, 0.1);
}

TEST_P(EveryLightBounces, ALightSwitchedOffTakesOnlyItsOwnBounce) {
    const Scene scene = threeWalls();
    Config cfg = config(GetParam());
    cfg.frames.end = 3;
    std::vector<FrameSetup> setups = resolveFrames(scene, cfg, 4);
    for (int f = 2; f < 4; ++f) setups[std::size_t(f)].lights[1].intensity = 0.f;  // the left spot goes dark
    const std::vector<bool> floor = floorPixels(scene, setups[0], cfg);
    gpu::Renderer renderer(scene, cfg.render, kPx, kPx);
    std::vector<gpu::RenderedFrame> frames;
    for (const auto& s : setups) frames.push_back(renderer.render(s));
    const double before = floorSum(reference(scene, setups[0], cfg, true), floor);
    const double after = floorSum(reference(scene, setups[3], cfg, true), floor);
    const double gpuBefore = floorSum(frames[1].linearRgb, floor), gpuAfter = floorSum(frames[3].linearRgb, floor);
    std::printf("[ measured ] %s: floor with the left spot off / on: reference %.4f, GPU %.4f\n", toString(GetParam()),
                after / before, gpuAfter / gpuBefore);
    // Measured (llvmpipe): reference 0.731; rsm and allsm 0.722, pooled 0.717.
    EXPECT_LT(after / before, 0.85);
    EXPECT_NEAR(gpuAfter / gpuBefore, after / before, 0.06);
    if (GetParam() == RenderMode::Pooled) {
        // The dark light's VPLs left at once (rule 1); the two still lights lost none of theirs.
        EXPECT_GT(frames[2].pool.removedOccluded, 0);
        EXPECT_EQ(frames[2].pool.removedAged, 0);
    }
}

INSTANTIATE_TEST_SUITE_P(Modes, EveryLightBounces,
                         ::testing::Values(RenderMode::Rsm, RenderMode::AllSm, RenderMode::Pooled),
                         [](const auto& info) { return std::string(toString(info.param)); });
