// Monte Carlo convergence of the reference on the generated relic room: with
// independent samples the error of the one-bounce estimate falls as
// 1/sqrt(spp), so quadrupling spp about halves the RMSE against a high-spp
// render (made with another seed, so its own noise is independent).
#include "io/formats/scene_source.h"
#include "pipeline/frame.h"
#include "pipeline/metrics.h"
#include "reference/reference_renderer.h"
#include "test_util.h"

#include <cmath>

using namespace vpl;

namespace {

// The default config's first frame: a warm spot light high at the front left
// aimed at the vase, seen through the scene's own camera.
Config relicRoomConfig(int size) {
    Config cfg;
    cfg.scenePath = "generated:relic_room";
    cfg.width = cfg.height = size;
    LightSpec spot;
    spot.name = "sweep";
    spot.type = LightType::Spot;
    spot.position = glm::vec3(-1.4f, 2.4f, 1.2f);
    spot.target = glm::vec3(0.f, 1.05f, 0.f);
    spot.color = glm::vec3(1.f, 0.92f, 0.8f);
    spot.intensity = 30.f;
    spot.innerConeRad = glm::radians(25.f);
    spot.outerConeRad = glm::radians(40.f);
    cfg.lights.push_back(spot);
    return cfg;
}

}  // namespace

TEST(ReferenceConvergence, RmseHalvesWhenSamplesQuadruple) {
    constexpr int size = 64;
    const Scene scene = loadScene("generated:relic_room");
    const Config cfg = relicRoomConfig(size);
    const FrameSetup frame = resolveFrame(scene, cfg, 0);
    auto render = [&](int spp, std::uint64_t seed) {
        ref::ReferenceSettings s;
        s.samplesPerPixel = spp;
        s.seed = seed;
        ref::ReferenceRenderer r(scene, cfg.render, s, size, size);
        return r.render(frame).linearRgb;
    };
    // 1024 spp: its own variance is 1/64 of the 16-spp image's, small enough
    // that the expected ratios stay near 2 (1.99 for 4 -> 16, 1.94 for 16 -> 64).
    const auto truth = render(1024, 1);
    const double e4 = radianceErrors(render(4, 2), truth).rmse();
    const double e16 = radianceErrors(render(16, 2), truth).rmse();
    const double e64 = radianceErrors(render(64, 2), truth).rmse();
    std::printf("[ measured ] RMSE 4 spp %.4g, 16 spp %.4g, 64 spp %.4g: ratios %.3f, %.3f\n", e4, e16, e64, e4 / e16,
                e16 / e64);
    EXPECT_GT(e4, 0.0);
    EXPECT_NEAR(e4 / e16, 1.99, 0.2) << "RMSE 4 spp " << e4 << ", 16 spp " << e16;
    EXPECT_NEAR(e16 / e64, 1.94, 0.2) << "RMSE 16 spp " << e16 << ", 64 spp " << e64;
}

TEST(ReferenceConvergence, JitteredPixelsConvergeToTheSameImage) {
    // With --aa the camera rays spread over each pixel; away from edges the
    // pixel's average is the centre's value plus noise, so the two images
    // agree on average to the noise level.
    constexpr int size = 32;
    const Scene scene = loadScene("generated:relic_room");
    const Config cfg = relicRoomConfig(size);
    const FrameSetup frame = resolveFrame(scene, cfg, 0);
    ref::ReferenceSettings s;
    s.samplesPerPixel = 256;
    const auto centre = ref::ReferenceRenderer(scene, cfg.render, s, size, size).render(frame).linearRgb;
    s.jitter = true;
    const auto jittered = ref::ReferenceRenderer(scene, cfg.render, s, size, size).render(frame).linearRgb;
    double a = 0, b = 0;
    for (std::size_t i = 0; i < centre.size(); ++i) a += centre[i], b += jittered[i];
    std::printf("[ measured ] jittered / centred mean radiance %.4f\n", b / a);
    EXPECT_NEAR(b / a, 1.0, 0.01);
}
