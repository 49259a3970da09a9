// VPLs almost touching their receivers, and grazing light. An inside corner
// (a floor meeting a wall) under a directional light that runs parallel to
// the wall: the wall gets no direct light at all (cos = 0 exactly) and is lit
// only by floor VPLs, the nearest of which sit within a texel of it, where
// the 1/d^2 of the geometry term is singular and the clamp takes over. The
// floor's radiance is uniform, so the wall's irradiance has a closed form in
// one variable (integrated here numerically in double). A floor under light
// at 85-89 degrees from its normal checks the shadow bias at grazing angles.
#include "hard_util.h"

#include <algorithm>

using namespace vpl;
using namespace vplhard;

namespace {

// Irradiance at height h on a wall (the plane z = zw, normal +z) from a
// floor y = 0 of uniform radiance `radiance` covering x in [x0, x1],
// z in [zw, zw + depth], seen from wall point x: E = L * int int u h /
// (u^2+h^2+s^2)^2 ds du, the s integral in closed form, the u integral by
// the trapezoid rule in log u (the integrand peaks at u ~ h; below
// u = 1e-4 h it adds O(1e-8)).
double wallIrradiance(double radiance, double x, double h, double x0, double x1, double depth) {
    const double s0 = x0 - x, s1 = x1 - x;
    auto inner = [&](double u) {
        const double a2 = u * u + h * h, a = std::sqrt(a2);
        auto F = [&](double s) { return s / (2 * a2 * (a2 + s * s)) + std::atan(s / a) / (2 * a2 * a); };
        return u * h * (F(s1) - F(s0));
    };
    const int n = 4000;
    const double lo = std::log(1e-4 * h), hi = std::log(depth);
    double sum = 0, prev = 0;
    for (int i = 0; i <= n; ++i) {
        const double u = std::exp(lo + (hi - lo) * i / n);
        const double f = inner(u) * u;  // du = u d(ln u)
        if (i > 0) sum += 0.5 * (f + prev) * (hi - lo) / n;
        prev = f;
    }
    return radiance * sum;
}

class HardCorner : public HardTest {};

TEST(HardCornerReference, WallIrradianceIntegralMatchesTheInfinitePlaneLimit) {
    // An infinite floor of radiance L gives pi/2 L on a perpendicular wall at any height.
    for (double h : {1e-3, 0.05, 1.0})
        EXPECT_NEAR(wallIrradiance(1.0, 0, h, -1e5, 1e5, 1e5), kPi / 2, 1e-3) << "h " << h;
}

TEST_P(HardCorner, FloorVplsNextToTheWallMatchTheAnalyticIrradiance) {
    const float rhoFloor = 0.8f, rhoWall = 0.6f, lux = 2.f;
    const float x0 = -3, x1 = 3, zWall = -1, z1 = 5, wallTop = 3;
    Scene scene;
    const int floorMat = addMaterial(scene, glm::vec3(rhoFloor), "floor");
    const int wallMat = addMaterial(scene, glm::vec3(rhoWall), "wall");
    addMesh(scene, makeQuad({x0, 0, z1}, {x1 - x0, 0, 0}, {0, 0, zWall - z1}), floorMat, "floor");
    addMesh(scene, makeQuad({x0, 0, zWall}, {x1 - x0, 0, 0}, {0, wallTop, 0}), wallMat, "wall");
    // Parallel to the wall (z = 0): grazing it, 26.6 degrees from the floor's normal.
    const glm::vec3 dir = glm::normalize(glm::vec3(0.5f, -1.f, 0.f));
    Config cfg = lookAtConfig({0, 1.5f, 4}, {0, 0.7f, zWall});
    cfg.lights.push_back(directionalLight(dir, lux));
    cfg.render.vplCount = 256;
    cfg.render.unpooledVpls = 32;
    const auto setups = resolveFrames(scene, cfg, 1);
    const double floorE = lux * -dir.y;
    const double floorL = rhoFloor / kPi * floorE;
    const float clampDist = cfg.render.indirectClamp * scene.bounds.radius();

    for (RenderMode mode : {RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm}) {
        SCOPED_TRACE(toString(mode));
        const auto frames = renderChecked(scene, withMode(cfg.render, mode), setups);
        const Frame& f = frames[0];
        // All of the floor's reflected flux is in the VPLs: rho E A.
        const double floorFlux = rhoFloor * floorE * (x1 - x0) * (z1 - zWall);
        EXPECT_NEAR(f.img.pool.totalFlux, floorFlux, 0.03 * floorFlux);

        double wallGot = 0, wallWant = 0, cornerGot = 0, cornerWant = 0, worstRatio = 0, floorErr = 0;
        int wallPixels = 0, cornerPixels = 0, floorPixels = 0;
        for (int i = 0; i < kSize * kSize; ++i) {
            const float* p = &f.positions[std::size_t(i) * 4];
            if (p[3] == 0.f) continue;
            const double got = luminanceAt(f.img, i);
            if (std::abs(p[2] - zWall) < 1e-4f) {
                const double want = rhoWall / kPi * wallIrradiance(floorL, p[0], p[1], x0, x1, z1 - zWall);
                wallGot += got;
                wallWant += want;
                worstRatio = std::max(worstRatio, got / want);
                ++wallPixels;
                if (p[1] < 2 * clampDist) cornerGot += got, cornerWant += want, ++cornerPixels;
            } else if (std::abs(p[1]) < 1e-4f) {
                // The floor sees only direct light: the wall holds no flux, floor VPLs are coplanar.
                floorErr = std::max(floorErr, std::abs(got - floorL) / floorL);
                ++floorPixels;
            }
        }
        ASSERT_GT(wallPixels, 1000);
        ASSERT_GT(cornerPixels, 20);
        ASSERT_GT(floorPixels, 500);
        std::printf("%s: wall got/analytic %.4f, corner band (h < %.3f) %.4f, worst pixel ratio %.2f, floor max err %.4f\n",
                    toString(mode), wallGot / wallWant, 2 * clampDist, cornerGot / cornerWant, worstRatio, floorErr);
        EXPECT_LT(floorErr, 0.01);
        // 256 VPLs on 36 m^2: the wall's mean is close (measured 0.98-1.002 over
        // the modes; before the VPL shadow maps stored distances from the VPL,
        // pooled and allsm gave 0.57), single pixels near a VPL are not.
        EXPECT_NEAR(wallGot / wallWant, 1.0, 0.05);
        // In the corner band the clamp can remove energy (the bias Kollig and
        // Keller describe; measured 0.88-1.04 here) but nothing blows up and
        // the light does not vanish either.
        EXPECT_NEAR(cornerGot / cornerWant, 1.0, 0.3);
        EXPECT_LT(worstRatio, 8.0);  // measured 4.6
    }
}

// A floor under a directional light close to the horizon: radiance rho/pi E cos(theta)
// everywhere, no shadow acne (self-shadowing stripes) at 85 and 89 degrees.
TEST_P(HardCorner, GrazingDirectionalLightOnAPlaneHasNoAcne) {
    const float rho = 0.5f, lux = 10.f;
    Scene scene;
    addMesh(scene, makeQuad({-4, 0, 4}, {8, 0, 0}, {0, 0, -8}), addMaterial(scene, glm::vec3(rho)), "floor");
    for (float fromNormalDeg : {85.f, 89.f}) {
        SCOPED_TRACE(fromNormalDeg);
        const float t = glm::radians(fromNormalDeg);
        const glm::vec3 dir(std::sin(t) * 0.8f, -std::cos(t), std::sin(t) * 0.6f);
        Config cfg = lookAtConfig({0, 3, 3}, {0, 0, 0});
        cfg.lights.push_back(directionalLight(dir, lux));
        const auto frames = renderChecked(scene, withMode(cfg.render, RenderMode::Direct), resolveFrames(scene, cfg, 1));
        const double want = rho / kPi * lux * std::cos(t);
        double worst = 0;
        int n = 0;
        for (int i = 0; i < kSize * kSize; ++i) {
            if (frames[0].positions[std::size_t(i) * 4 + 3] == 0.f) continue;
            worst = std::max(worst, std::abs(frames[0].img.linearRgb[std::size_t(i) * 3] - want) / want);
            ++n;
        }
        ASSERT_GT(n, 1000);
        EXPECT_LT(worst, 0.01) << "worst relative error on the floor";
    }
}

VPL_HARD_BOTH_BACKENDS(HardCorner);

}  // namespace
