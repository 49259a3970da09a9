// The reference's media against closed forms on constant boxes (no GPU):
// - a plane seen through an absorbing slab under a light from above reflects
//   rho/pi E exp(-sigma_a d h) exp(-sigma_a d h / |dir.y|) (light and view
//   paths through the slab's thickness h);
// - a homogeneous slab under a directional light, nothing behind it, scatters
//   sigma_s d p E (1 - exp(-k)) / (k |dir.y|), k = sigma_t d h (1/|dir.y| +
//   1/|light.y|), p the HG phase at the pixel's scattering angle;
// - a horizontal ray through a slab lit from straight above, half of it under
//   an opaque roof, gathers sigma_s d p E exp(-sigma_t d s) (1 - exp(-sigma_t d L)) /
//   (sigma_t d) over its lit length L only (the light's geometric shadow).
// Boxes are ~100 units wide so no light path leaves through a side.
#include "reference/reference_renderer.h"
#include "plane_view.h"
#include "test_util.h"
#include "volume_scene.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

using namespace vpl;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSize = 33;  // odd: the centre pixel's ray is the camera's axis

using vpltest::quad;

Scene sceneWith(std::vector<Primitive> prims, Volume v, float rho = 0.5f) {
    Scene s;
    Material m;
    m.baseColorFactor = glm::vec4(rho, rho, rho, 1.f);
    s.materials.push_back(m);
    s.primitives = std::move(prims);
    for (const auto& p : s.primitives) s.bounds.extend(p.bounds);
    s.bounds.extend(glm::vec3(0, 1, 0));
    v.validate();
    s.volumes.push_back(std::move(v));
    return s;
}

Volume slab(float yMin, float yMax, float density, float sigmaS, float sigmaA, float g) {
    Volume v = makeBoxVolume({-50, yMin, -50}, {50, yMax, 50}, density);
    v.sigmaS = sigmaS;
    v.sigmaA = sigmaA;
    v.g = g;
    return v;
}

FrameSetup frameWith(const FrameCamera& cam, glm::vec3 lightDir, float lux) {
    FrameSetup f;
    f.camera = cam;
    FrameLight l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(lightDir);
    l.intensity = lux;
    f.lights.push_back(l);
    return f;
}

ref::ReferenceImage render(const Scene& s, const FrameSetup& f, int spp) {
    RenderSettings display;
    display.toneMap = ToneMap::Clamp;
    ref::ReferenceSettings rs;
    rs.bounces = 0;
    rs.samplesPerPixel = spp;
    return ref::ReferenceRenderer(s, display, rs, kSize, kSize).render(f);
}

float red(const ref::ReferenceImage& img, int x, int y) { return img.linearRgb[(std::size_t(y) * img.width + x) * 3]; }

// The unit direction of pixel (x, y)'s centre ray, as plane_view.h finds it.
glm::vec3 pixelDir(const FrameCamera& cam, int x, int y) {
    return glm::normalize(vpltest::planePointAt(cam, x, y, kSize) - cam.position);
}

}  // namespace

TEST(VolumeReference, SurfaceThroughAnAbsorbingSlabIsAttenuatedBothWays) {
    const float rho = 0.5f, E = 3.f, d = 2.f, sigmaA = 0.6f, h = 0.5f;
    const Scene s = sceneWith({quad({-20, 0, 20}, {40, 0, 0}, {0, 0, -40})}, slab(1.0f, 1.0f + h, d, 0.f, sigmaA, 0.f),
                              rho);
    const FrameCamera cam = vpltest::topCamera();
    const auto img = render(s, frameWith(cam, {0, -1, 0}, E), 1);
    double worst = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const glm::vec3 dir = pixelDir(cam, x, y);
            const double tau = sigmaA * d * h;
            const double expected = rho / kPi * E * std::exp(-tau) * std::exp(-tau / std::abs(dir.y));
            worst = std::max(worst, std::abs(red(img, x, y) - expected) / expected);
        }
    EXPECT_LT(worst, 1e-4) << "transmittance of a constant box is closed form: only float rounding remains";
}

TEST(VolumeReference, SingleScatteringOfAHomogeneousSlabMatchesTheClosedForm) {
    const float E = 5.f, d = 1.5f, sigmaS = 0.8f, sigmaA = 0.2f, g = 0.5f, h = 1.f;
    const Scene s = sceneWith({}, slab(0.f, h, d, sigmaS, sigmaA, g));
    const FrameCamera cam = vpltest::topCamera();  // 3 above the slab's floor, far plane at 10: past the slab
    const glm::vec3 lightDir = glm::normalize(glm::vec3(0.4f, -1.f, 0.2f));
    const auto img = render(s, frameWith(cam, lightDir, E), 16);
    double worst = 0, sumRel = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const glm::vec3 dir = pixelDir(cam, x, y);
            const double sigmaT = sigmaS + sigmaA;
            const double k = sigmaT * d * h * (1.0 / std::abs(dir.y) + 1.0 / std::abs(lightDir.y));
            const double p = hgPhase(glm::dot(-lightDir, dir), g);
            const double expected = sigmaS * d * p * E * (1.0 - std::exp(-k)) / (k * std::abs(dir.y));
            const double rel = std::abs(red(img, x, y) - expected) / expected;
            worst = std::max(worst, rel);
            sumRel += rel;
        }
    // 16 x 32 stratified jittered points per pixel on a smooth integrand.
    EXPECT_LT(worst, 0.01);
    EXPECT_LT(sumRel / (kSize * kSize), 0.002);
}

TEST(VolumeReference, GeometryShadowsTheInScatteredLight) {
    const float E = 4.f, d = 1.f, sigmaS = 0.3f, sigmaA = 0.1f, g = -0.3f;
    // The camera looks along +x through the slab (y in [0, 1], x in [-5, 5]) at height 0.5.
    FrameCamera cam;
    cam.position = {-10, 0.5f, 0};
    cam.viewFromWorld = glm::lookAt(cam.position, glm::vec3(0, 0.5f, 0), glm::vec3(0, 1, 0));
    cam.znear = 0.1f;
    cam.zfar = 100.f;
    cam.clipFromView = glm::perspective(glm::radians(20.f), 1.f, cam.znear, cam.zfar);
    Volume v = makeBoxVolume({-5, 0, -50}, {5, 1, 50}, d);
    v.sigmaS = sigmaS;
    v.sigmaA = sigmaA;
    v.g = g;
    const double sigmaT = (sigmaS + sigmaA) * d;
    const double p = hgPhase(0.f, g);  // light straight down, ray horizontal: 90 degrees
    const double depthT = std::exp(-sigmaT * 0.5);  // light's path from the slab's top to the ray
    auto expected = [&](double litLength) { return sigmaS * d * p * E * depthT * (1 - std::exp(-sigmaT * litLength)) / sigmaT; };
    const int c = kSize / 2;

    const auto open = render(sceneWith({}, v), frameWith(cam, {0, -1, 0}, E), 64);
    EXPECT_NEAR(red(open, c, c), expected(10.0), 0.01 * expected(10.0));
    // A roof over x > 0 at y = 2 (above the camera's view at this pixel): only x in [-5, 0] is lit.
    const auto roofed = render(sceneWith({quad({0, 2, -50}, {0, 0, 100}, {60, 0, 0})}, v), frameWith(cam, {0, -1, 0}, E), 64);
    EXPECT_NEAR(red(roofed, c, c), expected(5.0), 0.01 * expected(5.0));
    EXPECT_LT(red(roofed, c, c), 0.9 * red(open, c, c));
}

TEST(VolumeReference, NoVolumesLeaveTheImageUnchanged) {
    // The same plane scene with a volume of zero density renders exactly as without one.
    const FrameCamera cam = vpltest::topCamera();
    Scene with = sceneWith({quad({-20, 0, 20}, {40, 0, 0}, {0, 0, -40})}, slab(1.f, 2.f, 0.f, 1.f, 1.f, 0.f));
    Scene without = with;
    without.volumes.clear();
    const auto a = render(with, frameWith(cam, {0.3f, -1, 0}, 2.f), 1);
    const auto b = render(without, frameWith(cam, {0.3f, -1, 0}, 2.f), 1);
    EXPECT_EQ(a.linearRgb, b.linearRgb);
}
