// Light intensities at the ends of the range, and spot cones at their limits.
// Zero: nothing is lit, the pool drains and its statistics stay consistent.
// Huge: flux and radiance far beyond half-float range (65504) must not turn
// into Inf in any render target; the image scales exactly with intensity, an
// emissive surface of radiance 1e5 shows 1e5, and the tone-mapped image is
// white, not NaN. Cones: a 0.5 degree spot and 90 degree spots carry the
// flux of glTF's cone falloff integrated over their solid angle.
#include "hard_util.h"

#include <algorithm>

using namespace vpl;
using namespace vplhard;

namespace {

class HardIntensity : public HardTest {};

const glm::vec3 kRoomLo(-2, 0, -2), kRoomHi(2, 3, 2);

Scene roomWithBlock() {
    Scene scene = closedRoom(kRoomLo, kRoomHi, glm::vec3(0.6f),
                             {{0.63f, 0.065f, 0.05f}, {0.14f, 0.45f, 0.091f}, glm::vec3(0.7f), glm::vec3(0.7f),
                              glm::vec3(0.7f), glm::vec3(0.7f)});
    addMesh(scene, makeBox({-0.5f, 0.f, -0.5f}, {0.5f, 1.f, 0.5f}), addMaterial(scene, glm::vec3(0.5f), "block"), "block");
    return scene;
}

TEST_P(HardIntensity, ZeroIntensityAndBlackLightLeaveBlackAndAConsistentPool) {
    const Scene scene = roomWithBlock();
    Config cfg = lookAtConfig({0, 1.6f, 1.9f}, {0, 0.7f, 0});
    cfg.lights.push_back(spotLight({1.2f, 2.6f, 1.2f}, {0, 0, 0}, 40.f, 20, 50));
    const FrameSetup lit = resolveFrame(scene, cfg, 0);
    FrameSetup off = lit, black = lit;
    off.lights[0].intensity = 0.f;
    black.lights[0].color = glm::vec3(0.f);  // intensity > 0, but no flux
    const std::vector<FrameSetup> setups = {lit, off, lit, black, off, lit};
    for (RenderMode mode : {RenderMode::Pooled, RenderMode::Rsm, RenderMode::AllSm, RenderMode::Direct}) {
        SCOPED_TRACE(toString(mode));
        const RenderSettings rs = withMode(cfg.render, mode);
        const auto frames = renderChecked(scene, rs, setups);
        for (int k : {1, 3, 4}) {
            SCOPED_TRACE(k);
            const auto& f = frames[std::size_t(k)].img;
            EXPECT_EQ(*std::max_element(f.linearRgb.begin(), f.linearRgb.end()), 0.f);
            EXPECT_EQ(f.pool.totalFlux, 0.0);
            // Before the fix a dark frame left the pool as it was but reported size 0.
            EXPECT_EQ(f.pool.size, 0) << "a pool nobody can see counted as resident";
            EXPECT_EQ(f.pool.unpooled, 0);
        }
        if (mode != RenderMode::Direct) {
            EXPECT_GT(frames[2].img.pool.totalFlux, 0.0);
        }
        // Relit at the first pose: the RSM, and so the VPLs' total flux, are the first frame's.
        EXPECT_NEAR(frames[2].img.pool.totalFlux, frames[0].img.pool.totalFlux, 1e-5 * frames[0].img.pool.totalFlux);
        EXPECT_NEAR(frames[5].img.pool.totalFlux, frames[0].img.pool.totalFlux, 1e-5 * frames[0].img.pool.totalFlux);
    }
}

TEST_P(HardIntensity, HugeIntensityScalesExactlyAndNeverOverflows) {
    Scene scene = roomWithBlock();
    // An unlit-looking emitter: albedo 0 (no VPLs, no reflection), radiance 1e5.
    const int glow = addMaterial(scene, glm::vec3(0.f), "glow");
    scene.materials[std::size_t(glow)].emissiveFactor = glm::vec3(1e5f, 5e4f, 2e5f);
    addMesh(scene, makeQuad({-1.8f, 1.8f, -1.99f}, {1.f, 0, 0}, {0, 0.8f, 0}), glow, "glow");
    Config cfg = lookAtConfig({0, 1.6f, 1.9f}, {0, 1.f, -1.f}, 70.f);
    cfg.lights.push_back(pointLight({1.f, 2.5f, 0.8f}, 1.f));
    const RenderSettings rs = withMode(cfg.render, RenderMode::Pooled);
    const FrameSetup unit = resolveFrame(scene, cfg, 0);
    const auto base = renderChecked(scene, rs, {unit});
    for (double intensity : {1e6, 1e12, 1e24}) {
        SCOPED_TRACE(intensity);
        FrameSetup bright = unit;
        bright.lights[0].intensity = float(intensity);
        const auto frames = renderChecked(scene, rs, {bright});
        const Frame& f = frames[0];
        EXPECT_NEAR(f.img.pool.totalFlux / intensity, base[0].img.pool.totalFlux, 1e-4 * base[0].img.pool.totalFlux);
        double worst = 0;
        int glowPixels = 0, white = 0, lit = 0;
        for (int i = 0; i < kSize * kSize; ++i) {
            const float* p = &f.positions[std::size_t(i) * 4];
            if (p[3] == 0.f) continue;
            if (std::abs(p[2] + 1.99f) < 1e-4f && p[0] < -0.8f && p[1] > 1.8f) {
                ++glowPixels;
                // An RGBA16F emission target gave 65504 here.
                EXPECT_EQ(f.img.linearRgb[std::size_t(i) * 3], 1e5f) << "emission above half-float range lost";
                EXPECT_EQ(f.img.linearRgb[std::size_t(i) * 3 + 2], 2e5f);
                continue;
            }
            for (int c = 0; c < 3; ++c) {
                const double want = base[0].img.linearRgb[std::size_t(i) * 3 + c];
                if (want < 1e-6) continue;
                worst = std::max(worst, std::abs(f.img.linearRgb[std::size_t(i) * 3 + c] / intensity - want) / want);
            }
            if (base[0].img.linearRgb[std::size_t(i) * 3 + 1] > 1e-4f) {
                ++lit;
                white += f.img.displayRgba8[std::size_t(i) * 4 + 1] == 255;
            }
        }
        std::printf("%g cd: worst relative difference of radiance / intensity %.3g\n", intensity, worst);
        EXPECT_GT(glowPixels, 20);
        EXPECT_LT(worst, 1e-3) << "radiance / intensity differs from the 1 cd render";  // measured < 1e-6
        EXPECT_GT(lit, 1000);
        EXPECT_EQ(white, lit) << "tone-mapped image not white at " << intensity << " cd";
    }
}

TEST_P(HardIntensity, SpotConesAtTheirLimitsCarryTheirFlux) {
    const float rho = 0.6f;
    const Scene scene = closedRoom(kRoomLo, kRoomHi, glm::vec3(rho));
    const glm::vec3 lamp(0.1f, 2.9f, -0.2f);
    struct Cone {
        float innerDeg, outerDeg, intensity;
        double tolerance;
    };
    // 0.5 degrees: glTF's 1e-3 floor on cos(inner) - cos(outer) dims it by ~1e-4, hence 1e6 cd.
    // Measured flux errors: 0.5% (0.5 degrees, 128^2 RSM), 0.002% and 0.07% (90 degrees).
    for (Cone c : {Cone{0, 0.5f, 1e6f, 0.01}, Cone{0, 90, 10, 0.002}, Cone{90, 90, 10, 0.002},
                   Cone{0, 1e-4f, 1e6f, 0}}) {
        SCOPED_TRACE(std::to_string(c.innerDeg) + " to " + std::to_string(c.outerDeg) + " degrees");
        // Looking down the spot's axis from close to the floor, so a 0.5 degree
        // cone covers many pixels.
        Config cfg = lookAtConfig({lamp.x, 0.5f, lamp.z}, {lamp.x, 0.f, lamp.z}, c.outerDeg < 1 ? 10.f : 120.f);
        cfg.camera.up = glm::vec3(0, 0, -1);
        cfg.lights.push_back(spotLight(lamp, {lamp.x, 0, lamp.z}, c.intensity, c.innerDeg, c.outerDeg));
        cfg.render.rsmSize = 128;
        const auto setups = resolveFrames(scene, cfg, 1);
        const auto frames = renderChecked(scene, withMode(cfg.render, RenderMode::Pooled), setups);
        const FrameLight& l = setups[0].lights[0];
        const double want = rho * c.intensity * spotSolidAngleIntegral(l.innerConeRad, l.outerConeRad);
        std::printf("cone %g-%g deg: VPL flux %.6g, analytic %.6g\n", c.innerDeg, c.outerDeg,
                    frames[0].img.pool.totalFlux, want);
        EXPECT_NEAR(frames[0].img.pool.totalFlux, want, c.tolerance * want + 1e-9);
        // Direct light on the floor follows the cone: E = I s^2 cos / d^2.
        const auto direct = renderChecked(scene, withMode(cfg.render, RenderMode::Direct), setups);
        const double scale = 1.0 / std::max(1e-3, std::cos(double(l.innerConeRad)) - std::cos(double(l.outerConeRad)));
        double worst = 0, peak = 0;
        for (int i = 0; i < kSize * kSize; ++i) {
            const float* p = &direct[0].positions[std::size_t(i) * 4];
            if (p[3] == 0.f || std::abs(p[1]) > 1e-4f) continue;
            const glm::dvec3 toLamp = glm::dvec3(lamp) - glm::dvec3(p[0], p[1], p[2]);
            const double d = glm::length(toLamp), cd = toLamp.y / d;
            const double s = std::clamp((cd - std::cos(double(l.outerConeRad))) * scale, 0.0, 1.0);
            const double e = c.intensity * s * s * cd / (d * d);
            peak = std::max(peak, e);
            const double got = direct[0].img.linearRgb[std::size_t(i) * 3] * kPi / rho;
            if (s > 0.3) worst = std::max(worst, std::abs(got - e) / e);  // away from the cone's edge
        }
        if (c.outerDeg >= 0.5f) {
            EXPECT_GT(peak, 0.0);
            EXPECT_LT(worst, 0.01) << "direct light off the glTF cone falloff";
        }
    }
}

VPL_HARD_BOTH_BACKENDS(HardIntensity);

}  // namespace
