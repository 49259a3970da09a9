// The near-field pass (render.near_field_rays, gpu/shaders/near_field.frag.glsl)
// against a closed form. A sun straight down lights a floor (y = 0); a wall
// (z = 0, facing +z) stands on it, edge-on to the sun, so it has no direct
// light and is lit only by the floor. The VPL gather clamps 1/d^2 at the
// clamp distance c; the pass must add, at a wall point of height h,
//   albedo/pi * E_res(h),  E_res(h) = L_floor * integral of cos(theta) (1 - d^2/c^2) [d < c] dw
// over the directions that reach the floor, d = h / -w_y their length, L_floor =
// rho_floor * E_sun / pi. Same VPLs with and without it (rsm mode, one seed),
// so the difference of the two images is the pass's light alone.
#include "hard/hard_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

using namespace vpl;
using namespace vplhard;

namespace {

constexpr int kPixels = 128;
constexpr float kSun = 2.f;             // lux
constexpr float kFloorAlbedo = 0.7f, kWallAlbedo = 0.5f;
constexpr float kClampFraction = 0.05f;  // of the scene's radius

Scene cornerScene() {
    Scene s;
    s.sourcePath = "test:near_field_corner";
    addMesh(s, makeQuad({-4, 0, 4}, {8, 0, 0}, {0, 0, -8}), addMaterial(s, glm::vec3(kFloorAlbedo), "floor"), "floor");
    addMesh(s, makeQuad({-4, 0, 0}, {8, 0, 0}, {0, 2, 0}), addMaterial(s, glm::vec3(kWallAlbedo), "wall"), "wall");
    return s;
}

Config cornerConfig(int rays, int interleave, bool tiled) {
    Config cfg = lookAtConfig({0, 0.2f, 1.2f}, {0, 0.2f, 0}, 30.f);
    cfg.width = cfg.height = kPixels;
    cfg.lights.push_back(directionalLight({0, -1, 0}, kSun));
    cfg.render.mode = RenderMode::Rsm;
    cfg.render.rsmSize = 128;
    cfg.render.vplCount = 64;
    cfg.render.indirectClamp = kClampFraction;
    cfg.render.nearFieldRays = rays;
    cfg.render.interleave = interleave;
    cfg.render.tiled = tiled;
    return cfg;
}

// E_res(h) / L_floor by the midpoint rule over the wall's hemisphere (normal
// +z). It depends on h / c alone: tabulated at kTable points, interpolated.
double residualIrradiancePerRadianceAt(double hOverC) {
    const int n = 400;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const double theta = (i + 0.5) / n * kPi / 2;  // from the wall's normal
        for (int j = 0; j < 2 * n; ++j) {
            const double phi = (j + 0.5) / (2 * n) * 2 * kPi;
            const double wy = std::sin(theta) * std::sin(phi);
            if (wy >= 0) continue;
            const double d = hOverC / -wy;  // in units of c
            if (d >= 1) continue;
            sum += std::cos(theta) * (1 - d * d) * std::sin(theta);
        }
    }
    return sum * (kPi / 2 / n) * (2 * kPi / (2 * n));
}

struct ResidualTable {
    static constexpr int kTable = 129;
    std::vector<double> at;
    ResidualTable() {
        for (int i = 0; i < kTable; ++i) at.push_back(residualIrradiancePerRadianceAt(double(i) / (kTable - 1)));
    }
    double operator()(double hOverC) const {
        const double x = std::clamp(hOverC, 0.0, 1.0) * (kTable - 1);
        const int i = std::min(int(x), kTable - 2);
        return at[std::size_t(i)] + (x - i) * (at[std::size_t(i) + 1] - at[std::size_t(i)]);
    }
};

// The pass's light on the wall (the image with it less the image without),
// in bands of height, against the closed form for a floor of radiance
// `floorRadiance`, within 6% in every band.
void expectTheWallGetsTheClosedForm(const Scene& scene, const Config& without, const Config& with,
                                    double floorRadiance, const std::string& what) {
    const double c = kClampFraction * scene.bounds.radius();
    static const ResidualTable residual;
    gpu::Renderer off(scene, without.render, kPixels, kPixels);
    const gpu::RenderedFrame base = off.render(resolveFrame(scene, without, 0));
    gpu::Renderer on(scene, with.render, kPixels, kPixels);
    const gpu::RenderedFrame image = on.render(resolveFrame(scene, with, 0));
    const std::vector<float> pos = on.readWorldPositions();
    ASSERT_TRUE(allFinite(image.linearRgb));
    constexpr int kBands = 6;
    double got[kBands] = {}, want[kBands] = {};
    int count[kBands] = {};
    for (int i = 0; i < kPixels * kPixels; ++i) {
        const float* p = &pos[std::size_t(i) * 4];
        if (p[3] == 0.f || std::abs(p[2]) > 1e-3f) continue;  // the wall alone
        const double h = p[1];
        if (h <= 0.02 * c || h >= c) continue;
        const int band = std::min(kBands - 1, int(h / c * kBands));
        // The outermost pixel columns: the interleaved filter's window is clamped there.
        if (i % kPixels < 2 || i % kPixels >= kPixels - 2) continue;
        got[band] += luminanceAt(image, i) - luminanceAt(base, i);
        want[band] += kWallAlbedo / kPi * floorRadiance * residual(h / c);
        ++count[band];
    }
    for (int b = 0; b < kBands; ++b) {
        ASSERT_GT(count[b], 40) << "band " << b << ": the camera must see the wall's foot";
        std::printf("%s band %d (h/c %.2f-%.2f, %d px): %.5g against %.5g (ratio %.3f)\n", what.c_str(), b,
                    double(b) / kBands, double(b + 1) / kBands, count[b], got[b] / count[b], want[b] / count[b],
                    got[b] / want[b]);
        EXPECT_NEAR(got[b] / want[b], 1.0, 0.06) << what << " band " << b;
    }
}

class NearField : public vpltest::GlBackendTest {};

TEST_P(NearField, AddsWhatTheClampRemovesFromTheLightOfANearbyFloor) {
    const Scene scene = cornerScene();
    const double floorRadiance = kFloorAlbedo * kSun / kPi;
    for (const auto& [interleave, tiled] : {std::pair{1, false}, {1, true}, {2, false}, {2, true}})
        expectTheWallGetsTheClosedForm(scene, cornerConfig(0, interleave, tiled), cornerConfig(64, interleave, tiled),
                                       floorRadiance,
                                       "k=" + std::to_string(interleave) + (tiled ? " tiled" : " per-pixel"));
}

// Every light that is on adds its near field, each over its own RSM: a second
// sun slanted along the wall (so the wall stays edge-on to both) lights the
// floor with the rest, and the wall gets the closed form of the floor's total.
TEST_P(NearField, AddsTheNearFieldOfEveryLightThatIsOn) {
    const Scene scene = cornerScene();
    auto twoSuns = [](int rays) {
        Config cfg = cornerConfig(rays, 1, false);
        cfg.lights[0].intensity = 0.6f * kSun;
        cfg.lights.push_back(directionalLight(glm::normalize(glm::vec3(0.6f, -0.8f, 0.f)), 0.5f * kSun));
        cfg.lights[1].name = "slanted";
        return cfg;
    };
    // The floor's irradiance: 0.6 E from above and 0.5 E x cos(36.9 degrees) = 0.4 E from the side.
    expectTheWallGetsTheClosedForm(scene, twoSuns(0), twoSuns(64), kFloorAlbedo * kSun / kPi, "two suns");
}

// The open floor, farther than c from the wall, has no surface within reach of
// its rays: the pass must leave those pixels exactly as they were.
TEST_P(NearField, AddsNothingWhereNoSurfaceIsWithinTheClampDistance) {
    const Scene scene = cornerScene();
    Config cfg = cornerConfig(16, 1, false);
    cfg.camera.position = {0, 3, 3};
    cfg.camera.target = {0, 0, 2};
    gpu::Renderer on(scene, cfg.render, kPixels, kPixels);
    const gpu::RenderedFrame with = on.render(resolveFrame(scene, cfg, 0));
    cfg.render.nearFieldRays = 0;
    gpu::Renderer off(scene, cfg.render, kPixels, kPixels);
    const gpu::RenderedFrame base = off.render(resolveFrame(scene, cfg, 0));
    const std::vector<float> pos = on.readWorldPositions();
    const double c = kClampFraction * scene.bounds.radius();
    int far = 0;
    for (int i = 0; i < kPixels * kPixels; ++i) {
        const float* p = &pos[std::size_t(i) * 4];
        if (p[3] == 0.f || p[1] > 1e-3f || p[2] < 2 * c) continue;  // the open floor, beyond c from the wall
        ++far;
        EXPECT_EQ(luminanceAt(with, i), luminanceAt(base, i)) << "pixel " << i;
    }
    EXPECT_GT(far, 1000);
}

VPL_ON_BOTH_BACKENDS(NearField);

}  // namespace
