// The GPU's volume (direct mode) against the reference's (bounces 0) on
// hand-built scenes, from the same FrameSetup: a plane under a directional
// light through a homogeneous slab (the 3D texture's constant path), and a
// plane under a spot light through an 8^3 grid of varying density (trilinear
// texture lookups, the marches toward the light and the camera, the volume's
// shadow on the plane), and a spot light inside a constant box (in-scattering
// peaked near the light). Both estimate the same integrals (the GPU by the
// midpoint rule, the reference by jittered strata), so they agree to the
// tolerance measured here; pixels within two of a geometric edge are left out.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "plane_view.h"
#include "reference/reference_renderer.h"
#include "gl_fixture.h"
#include "test_util.h"
#include "volume_scene.h"

#include <algorithm>
#include <cmath>

using namespace vpl;

namespace {

constexpr int kSize = 48;

using vpltest::quad;

Scene planeWith(Volume v) {
    Scene s;
    Material m;
    m.baseColorFactor = glm::vec4(0.5f, 0.5f, 0.5f, 1.f);
    s.materials.push_back(m);
    s.primitives.push_back(quad({-4, 0, 4}, {8, 0, 0}, {0, 0, -8}));
    s.bounds = s.primitives[0].bounds;
    s.bounds.extend(glm::vec3(0, 1.5f, 0));
    v.validate();
    s.volumes.push_back(std::move(v));
    return s;
}

struct Agreement {
    double meanRel = 0, p95Rel = 0, maxRel = 0;
};

// Relative error |gpu - ref| / max(ref, 1% of the brightest), red channel, interior pixels.
Agreement measure(const std::vector<float>& gpu, const std::vector<float>& ref) {
    float brightest = 0;
    for (float v : ref) brightest = std::max(brightest, v);
    std::vector<double> e;
    for (int y = 2; y < kSize - 2; ++y)
        for (int x = 2; x < kSize - 2; ++x) {
            const std::size_t i = (std::size_t(y) * kSize + x) * 3;
            e.push_back(std::abs(double(gpu[i]) - ref[i]) / std::max(ref[i], 0.01f * brightest));
        }
    Agreement a;
    for (double v : e) a.meanRel += v / double(e.size());
    std::sort(e.begin(), e.end());
    a.p95Rel = e[std::size_t(0.95 * double(e.size() - 1))];
    a.maxRel = e.back();
    return a;
}

class VolumeGpu : public vpltest::DefaultBackendTest<::testing::Test> {
protected:
    Agreement compare(const Scene& scene, const FrameSetup& frame, const char* what) {
        RenderSettings rs;
        rs.mode = RenderMode::Direct;
        rs.toneMap = ToneMap::Clamp;
        gpu::Renderer gpuRenderer(scene, rs, kSize, kSize);
        const auto g = gpuRenderer.render(frame);
        ref::ReferenceSettings s;
        s.bounces = 0;
        s.samplesPerPixel = 16;
        const auto r = ref::ReferenceRenderer(scene, rs, s, kSize, kSize).render(frame);
        const Agreement a = measure(g.linearRgb, r.linearRgb);
        std::cout << what << ": relative error mean " << a.meanRel << ", p95 " << a.p95Rel << ", max " << a.maxRel
                  << "\n";
        return a;
    }
};

FrameSetup frameWith(FrameLight l) {
    FrameSetup f;
    f.camera = vpltest::topCamera();
    f.lights.push_back(l);
    return f;
}

}  // namespace

TEST_F(VolumeGpu, HomogeneousSlabUnderADirectionalLightAgreesWithTheReference) {
    Volume v = makeBoxVolume({-10, 0.5f, -10}, {10, 1.5f, 10}, 1.f);
    v.sigmaS = 0.6f;
    v.sigmaA = 0.2f;
    v.g = 0.4f;
    FrameLight l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(glm::vec3(0.3f, -1.f, 0.2f));
    l.intensity = 3.f;
    const Agreement a = compare(planeWith(v), frameWith(l), "slab, directional");
    EXPECT_LT(a.meanRel, 0.02);
    EXPECT_LT(a.p95Rel, 0.05);
}

TEST_F(VolumeGpu, VaryingGridUnderASpotLightAgreesWithTheReference) {
    Volume v;
    v.name = "blob";
    v.nx = v.ny = v.nz = 8;
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                const glm::vec3 c = (glm::vec3(x, y, z) + 0.5f) / 8.f - 0.5f;
                v.density.push_back(std::max(0.f, 2.f * (0.5f - glm::length(c))) + 0.1f * float((x + 2 * y + z) % 3));
            }
    // The grid's box is [-1.5, 1.5] x [0.3, 1.8] x [-1.5, 1.5].
    v.worldFromGrid = glm::scale(glm::translate(glm::mat4(1.f), glm::vec3(-1.5f, 0.3f, -1.5f)),
                                 glm::vec3(3.f / 8, 1.5f / 8, 3.f / 8));
    v.sigmaS = 1.2f;
    v.sigmaA = 0.3f;
    v.g = -0.2f;
    FrameLight l;
    l.type = LightType::Spot;
    l.position = {1.5f, 2.5f, 0.5f};
    l.direction = glm::normalize(glm::vec3(-1.5f, -2.5f, -0.5f));
    l.intensity = 8.f;
    l.outerConeRad = 0.6f;
    l.innerConeRad = 0.4f;
    const Agreement a = compare(planeWith(v), frameWith(l), "8^3 grid, spot");
    EXPECT_LT(a.meanRel, 0.03);
    EXPECT_LT(a.p95Rel, 0.1);
}

TEST_F(VolumeGpu, SpotInsideAConstantBoxAgreesWithTheReference) {
    // The light inside the fog: in-scattering peaks as 1/d^2 near it, within the
    // box's single voxel, so the march must not step by voxels alone.
    Volume v = makeBoxVolume({-3, 0.f, -3}, {3, 2.5f, 3}, 1.f);
    v.sigmaS = 0.5f;
    v.sigmaA = 0.05f;
    v.g = 0.3f;
    FrameLight l;
    l.type = LightType::Spot;
    l.position = {-1.f, 2.f, 0.5f};
    l.direction = glm::normalize(glm::vec3(1.f, -2.f, -0.5f));
    l.intensity = 10.f;
    l.outerConeRad = 0.5f;
    l.innerConeRad = 0.3f;
    const Agreement a = compare(planeWith(v), frameWith(l), "spot inside a constant box");
    EXPECT_LT(a.meanRel, 0.01);
    EXPECT_LT(a.p95Rel, 0.03);
}

TEST_F(VolumeGpu, ASceneWithoutVolumesRendersAsBefore) {
    // The same plane with and without a zero-density volume: no volume code
    // changes a scene that has no medium (the image is identical).
    Scene with = planeWith(makeBoxVolume({-1, 0.5f, -1}, {1, 1.5f, 1}, 0.f));
    Scene without = with;
    without.volumes.clear();
    FrameLight l;
    l.type = LightType::Point;
    l.position = {0.5f, 2.f, 0.3f};
    l.intensity = 5.f;
    RenderSettings rs;
    rs.mode = RenderMode::Direct;
    const auto a = gpu::Renderer(with, rs, kSize, kSize).render(frameWith(l));
    const auto b = gpu::Renderer(without, rs, kSize, kSize).render(frameWith(l));
    EXPECT_EQ(a.displayRgba8, b.displayRgba8);
}

TEST_F(VolumeGpu, TheRsmSeesTheVolumesShadowSoVplsCarryLessLight) {
    // A directional light straight down through an absorbing slab of optical
    // depth tau: every RSM texel on the plane receives exp(-tau) of the light,
    // so the VPLs' total flux falls by exactly that factor.
    const float tau = 0.8f;
    Volume v = makeBoxVolume({-10, 0.5f, -10}, {10, 1.0f, 10}, 1.f);
    v.sigmaS = 0.f;
    v.sigmaA = tau / 0.5f;
    Scene with = planeWith(v);
    Scene without = with;
    without.volumes.clear();
    FrameLight l;
    l.type = LightType::Directional;
    l.direction = {0, -1, 0};
    l.intensity = 2.f;
    RenderSettings rs;
    rs.mode = RenderMode::Rsm;
    rs.vplCount = 64;
    const auto a = gpu::Renderer(with, rs, kSize, kSize).render(frameWith(l));
    const auto b = gpu::Renderer(without, rs, kSize, kSize).render(frameWith(l));
    ASSERT_GT(b.pool.totalFlux, 0.0);
    EXPECT_NEAR(a.pool.totalFlux / b.pool.totalFlux, std::exp(-tau), 1e-3);
}
