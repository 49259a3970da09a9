// The same room at 1e4 and at 1e-3 scene units, and 1e5 units from the
// origin. Radiance is scale-free once point and spot intensities scale with
// units^2 (E = I cos / d^2), so each must give the plain scene's image: every
// near/far plane, shadow bias and the indirect clamp must be relative to the
// scene, and positions 1e5 from the origin (float steps of 1/128 there) must
// not jitter the G-buffer or the RSM. Coordinates are multiples of 1/8 so the
// offset scene holds exactly the plain scene's geometry.
#include "hard_util.h"

using namespace vpl;
using namespace vplhard;

namespace {

class HardScale : public HardTest {};

struct Placement {
    const char* name;
    float scale;
    glm::vec3 offset;
};

Scene placedRoom(const Placement& at) {
    Scene scene = closedRoom({-2, 0, -2}, {2, 3, 2}, glm::vec3(0.7f),
                             {{0.63f, 0.065f, 0.05f}, {0.14f, 0.45f, 0.091f}, glm::vec3(0.7f), glm::vec3(0.7f),
                              glm::vec3(0.7f), glm::vec3(0.7f)});
    addMesh(scene, makeBox({-0.75f, 0.f, -0.5f}, {0.25f, 1.f, 0.5f}), addMaterial(scene, glm::vec3(0.5f), "block"), "block");
    for (auto& p : scene.primitives)
        for (auto& v : p.positions) v = v * at.scale + at.offset;
    recomputeBounds(scene);
    return scene;
}

Config placedConfig(const Placement& at, RenderMode mode) {
    auto place = [&](glm::vec3 p) { return p * at.scale + at.offset; };
    Config cfg = lookAtConfig(place({0, 1.625f, 1.875f}), place({0, 0.75f, 0}));
    const float units2 = at.scale * at.scale;
    cfg.lights.push_back(spotLight(place({1.25f, 2.5f, 1.f}), place({0, 0, 0}), 40.f * units2, 20, 50));
    cfg.lights.push_back(pointLight(place({-1.5f, 2.5f, -1.5f}), 10.f * units2));
    cfg.render.mode = mode;
    return cfg;
}

TEST_P(HardScale, ScaledAndDistantScenesGiveThePlainImage) {
    const Placement plain{"plain", 1.f, glm::vec3(0.f)};
    for (RenderMode mode : {RenderMode::Direct, RenderMode::Pooled}) {
        SCOPED_TRACE(toString(mode));
        const Scene plainScene = placedRoom(plain);
        const Config plainCfg = placedConfig(plain, mode);
        const auto ref = renderChecked(plainScene, plainCfg.render, resolveFrames(plainScene, plainCfg, 1));
        for (const Placement& at : {Placement{"1e4 units", 1e4f, glm::vec3(0.f)},
                                    Placement{"1e-3 units", 1e-3f, glm::vec3(0.f)},
                                    Placement{"1e5 from the origin", 1.f, glm::vec3(1e5f, -1e5f, 1e5f)}}) {
            SCOPED_TRACE(at.name);
            const Scene scene = placedRoom(at);
            const Config cfg = placedConfig(at, mode);
            const auto frames = renderChecked(scene, cfg.render, resolveFrames(scene, cfg, 1));
            const Frame& f = frames[0];
            const double err = relativeL1(f.img, ref[0].img);
            // Positions: the plain scene's, placed, to a small fraction of the room.
            int far = 0, covered = 0;
            for (int i = 0; i < kSize * kSize; ++i) {
                const float* p = &f.positions[std::size_t(i) * 4];
                const float* q = &ref[0].positions[std::size_t(i) * 4];
                if (p[3] == 0.f || q[3] == 0.f) continue;
                ++covered;
                const glm::vec3 local = (glm::vec3(p[0], p[1], p[2]) - at.offset) / at.scale;
                far += glm::length(local - glm::vec3(q[0], q[1], q[2])) > 0.02f;
            }
            std::printf("%s, %s: image L1 %.5f, VPL flux / units^2 %.5f vs %.5f, %d of %d positions off by > 2 cm\n",
                        at.name, toString(mode), err, f.img.pool.totalFlux / (at.scale * at.scale),
                        ref[0].img.pool.totalFlux, far, covered);
            EXPECT_EQ(covered, kSize * kSize);
            EXPECT_LE(far, kSize * kSize / 100) << "G-buffer positions off the plain scene's";
            EXPECT_NEAR(f.img.pool.totalFlux / (at.scale * at.scale), ref[0].img.pool.totalFlux,
                        1e-3 * ref[0].img.pool.totalFlux);
            // Measured: direct <= 6e-4; pooled <= 5e-3 (a few VPLs drawn
            // differently at 1e4). Before render-space coordinates the scene
            // 1e5 from the origin was 0.77 off, with no VPL flux at all.
            EXPECT_LT(err, mode == RenderMode::Direct ? 0.005 : 0.015);
        }
    }
}

VPL_HARD_BOTH_BACKENDS(HardScale);

}  // namespace
