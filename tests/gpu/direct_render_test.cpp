// Direct light against closed-form answers: a Lambertian plane of albedo rho
// under a point, spot or directional light reflects L = rho/pi * E, with
// E = I cos(theta) / d^2 (candela) or E = lux cos(theta). The scenes are built
// by hand so that every pixel's expected value is known.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/display.h"
#include "gl_fixture.h"
#include "plane_view.h"
#include "test_util.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

using namespace vpl;
using vpltest::planePointAt;
using vpltest::topCamera;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kSize = 64;

// A square plane y = 0 of half size `half` with albedo rho.
Scene planeScene(float half, float rho) {
    Scene s;
    Primitive p;
    p.name = "plane";
    p.positions = {{-half, 0, -half}, {half, 0, -half}, {half, 0, half}, {-half, 0, half}};
    p.normals.assign(4, glm::vec3(0, 1, 0));
    p.indices = {0, 2, 1, 0, 3, 2};
    p.material = 0;
    for (auto& v : p.positions) p.bounds.extend(v);
    s.bounds = p.bounds;
    s.bounds.extend(glm::vec3(0, 0.5f, 0));
    s.primitives.push_back(p);
    Material m;
    m.baseColorFactor = glm::vec4(rho, rho, rho, 1);
    s.materials.push_back(m);
    return s;
}

RenderSettings settingsFor(Backend b) {
    RenderSettings rs;
    rs.backend = b;
    rs.toneMap = ToneMap::Clamp;
    rs.shadowMapSize = 256;
    return rs;
}

class DirectRender : public vpltest::GlBackendTest {
protected:
    // Max relative error of the red channel against `expected` over pixels
    // where the expected radiance is above `floor`.
    template <class F>
    double maxRelError(const gpu::RenderedFrame& img, const FrameCamera& cam, F expected, float floor = 1e-4f) {
        double worst = 0;
        for (int y = 2; y < kSize - 2; ++y)
            for (int x = 2; x < kSize - 2; ++x) {
                const float want = expected(planePointAt(cam, x, y, kSize));
                const float got = img.linearRgb[(size_t(y) * kSize + x) * 3];
                EXPECT_TRUE(std::isfinite(got));
                if (want > floor) worst = std::max(worst, double(std::abs(got - want) / want));
            }
        return worst;
    }
};

TEST_P(DirectRender, PointLightMatchesInverseSquareLaw) {
    const float rho = 0.5f, intensity = 10.f;
    const glm::vec3 lightPos(0.3f, 1.5f, -0.2f);
    Scene scene = planeScene(4.f, rho);
    gpu::Renderer r(scene, settingsFor(GetParam()), kSize, kSize);
    FrameSetup f;
    f.camera = topCamera();
    f.lights.push_back({"p", LightType::Point, lightPos, {0, -1, 0}, {1, 1, 1}, intensity});
    const auto img = r.render(f);
    const double err = maxRelError(img, f.camera, [&](glm::vec3 p) {
        const glm::vec3 l = lightPos - p;
        const float d2 = glm::dot(l, l);
        return rho / kPi * intensity * (l.y / std::sqrt(d2)) / d2;
    });
    // Half-float G-buffer normals and albedo bound the error at ~0.1%.
    EXPECT_LT(err, 0.01);
}

TEST_P(DirectRender, SpotLightFollowsGltfConeFalloff) {
    const float rho = 0.8f, intensity = 20.f, inner = glm::radians(15.f), outer = glm::radians(30.f);
    const glm::vec3 lightPos(0, 1.f, 0);
    Scene scene = planeScene(4.f, rho);
    gpu::Renderer r(scene, settingsFor(GetParam()), kSize, kSize);
    FrameSetup f;
    f.camera = topCamera();
    FrameLight spot{"s", LightType::Spot, lightPos, {0, -1, 0}, {1, 1, 1}, intensity};
    spot.innerConeRad = inner;
    spot.outerConeRad = outer;
    f.lights.push_back(spot);
    const auto img = r.render(f);
    const double err = maxRelError(img, f.camera, [&](glm::vec3 p) {
        const glm::vec3 l = lightPos - p;
        const float d = glm::length(l);
        const float cd = l.y / d;  // cosine to the spot axis (pointing down)
        const float scale = 1.f / (std::cos(inner) - std::cos(outer));
        const float s = std::clamp(cd * scale - std::cos(outer) * scale, 0.f, 1.f);
        return rho / kPi * intensity * s * s * cd / (d * d);
    }, 0.05f);  // away from the outer edge, where a pixel straddles the cut-off
    EXPECT_LT(err, 0.01);
    // Outside the outer cone there is no light at all.
    const glm::vec3 corner = planePointAt(f.camera, 3, 3, kSize);
    ASSERT_GT(std::acos(1.f / glm::length(lightPos - corner)), outer);
    EXPECT_EQ(img.linearRgb[(3 * kSize + 3) * 3], 0.f);
}

TEST_P(DirectRender, DirectionalLightGivesUniformIlluminance) {
    const float rho = 0.3f, lux = 5.f;
    Scene scene = planeScene(4.f, rho);
    gpu::Renderer r(scene, settingsFor(GetParam()), kSize, kSize);
    FrameSetup f;
    f.camera = topCamera();
    const glm::vec3 dir = glm::normalize(glm::vec3(0.3f, -1.f, 0.2f));
    f.lights.push_back({"d", LightType::Directional, {}, dir, {1, 0.5f, 0.25f}, lux});
    const auto img = r.render(f);
    EXPECT_LT(maxRelError(img, f.camera, [&](glm::vec3) { return rho / kPi * lux * -dir.y; }), 0.01);
}

TEST_P(DirectRender, OccluderCastsShadowAndOutputIsDeterministic) {
    // A floating square between a point light and the plane: the plane under it is dark.
    Scene scene = planeScene(4.f, 0.5f);
    Primitive blocker = scene.primitives[0];
    for (auto& v : blocker.positions) v = v * 0.1f + glm::vec3(0, 0.75f, 0);  // 0.8 wide at y = 0.75
    blocker.bounds = Bounds();
    for (auto& v : blocker.positions) blocker.bounds.extend(v);
    scene.primitives.push_back(blocker);
    // Camera looks from the side so the plane under the blocker is visible.
    FrameCamera cam;
    cam.position = {0, 1.2f, 3};
    cam.viewFromWorld = glm::lookAt(cam.position, glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
    cam.clipFromView = glm::perspective(glm::radians(60.f), 1.f, 0.5f, 10.f);
    gpu::Renderer r(scene, settingsFor(GetParam()), kSize, kSize);
    FrameSetup f;
    f.camera = cam;
    f.lights.push_back({"p", LightType::Point, {0, 1.5f, 0}, {0, -1, 0}, {1, 1, 1}, 10.f});
    const auto a = r.render(f);
    // Project the plane point under the blocker's centre and a lit point far from it.
    auto pixelOf = [&](glm::vec3 p) {
        glm::vec4 c = cam.clipFromView * cam.viewFromWorld * glm::vec4(p, 1);
        glm::vec2 ndc = glm::vec2(c) / c.w;
        int x = int((ndc.x * 0.5f + 0.5f) * kSize), y = int((0.5f - ndc.y * 0.5f) * kSize);
        return a.linearRgb[(size_t(y) * kSize + x) * 3];
    };
    const float shadowed = pixelOf({0, 0, 0.1f});
    const float lit = pixelOf({1.5f, 0, 1.f});
    EXPECT_GT(lit, 0.05f);
    EXPECT_LT(shadowed, lit * 0.02f);
    const auto b = r.render(f);
    EXPECT_EQ(a.linearRgb, b.linearRgb);
    EXPECT_EQ(a.displayRgba8, b.displayRgba8);
}

// The resolve pass and the CPU's displayRgba8 (which the reference's PNGs
// use) give the same 8-bit image from the same radiance, for every tone map:
// an orange plane under a point light, whose falloff spans two decades of
// radiance, at exposures from -2 to +8 EV (the highlights well into each
// curve's shoulder), over a blue background.
TEST_P(DirectRender, CpuDisplayMatchesTheResolvePassForEveryToneMap) {
    Scene scene = planeScene(4.f, 0.5f);
    scene.materials[0].baseColorFactor = glm::vec4(0.8f, 0.4f, 0.1f, 1.f);
    FrameSetup f;
    f.camera = topCamera();
    f.lights.push_back({"p", LightType::Point, {0.3f, 1.5f, -0.2f}, {0, -1, 0}, {1, 0.9f, 0.8f}, 10.f});
    for (ToneMap op : {ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp, ToneMap::PbrNeutral})
        for (float ev : {-2.f, 0.f, 3.f, 8.f}) {
            RenderSettings rs = settingsFor(GetParam());
            rs.toneMap = op;
            rs.exposureEv = ev;
            rs.background = glm::vec3(0.05f, 0.1f, 0.4f);
            gpu::Renderer r(scene, rs, kSize, kSize);
            const auto img = r.render(f);
            const std::vector<std::uint8_t> cpu = displayRgba8(img.linearRgb, ev, op);
            ASSERT_EQ(cpu.size(), img.displayRgba8.size());
            int differ = 0, firstAt = -1;
            for (std::size_t i = 0; i < cpu.size(); ++i)
                if (cpu[i] != img.displayRgba8[i]) {
                    if (firstAt < 0) firstAt = int(i);
                    ++differ;
                }
            EXPECT_EQ(differ, 0) << toString(op) << " at " << ev << " EV: first at byte " << firstAt << ", cpu "
                                 << (firstAt >= 0 ? int(cpu[firstAt]) : 0) << " gpu "
                                 << (firstAt >= 0 ? int(img.displayRgba8[firstAt]) : 0);
        }
}

VPL_ON_BOTH_BACKENDS(DirectRender);

}  // namespace
