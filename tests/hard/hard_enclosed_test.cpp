// A light shut inside closed geometry, and lights lying on a surface.
// Inside a closed black box the light reaches no surface that reflects: no
// RSM texel has flux, so every pooled VPL is invalid, the pool must drain in
// one frame, and the image must be exactly black (the room is in the box's
// shadow and no VPL is left). When the light comes out the pool refills at
// most U per frame while the unpooled VPLs carry the rest of the RSM's flux.
// A light on a surface sees that surface edge-on: it gets no direct light
// (cos = 0 exactly), and in a closed room of one albedo rho the RSM's flux is
// rho I times the solid angle the light sees (2 pi for a point light on the
// floor, 4 pi in the open), a closed form for the VPLs' total.
#include "hard_util.h"

using namespace vpl;
using namespace vplhard;

namespace {

class HardEnclosed : public HardTest {};

const glm::vec3 kRoomLo(-2, 0, -2), kRoomHi(2, 3, 2);

TEST_P(HardEnclosed, LightInsideABlackBoxDrainsThePoolAndLeavesBlack) {
    Scene scene = closedRoom(kRoomLo, kRoomHi, glm::vec3(0.5f));
    addMesh(scene, makeBox({0.6f, 0.3f, 0.6f}, {1.f, 0.7f, 1.f}), addMaterial(scene, glm::vec3(0.f), "black"), "box");
    Config cfg = lookAtConfig({0, 1.5f, 1.9f}, {0.3f, 0.8f, -1.f});
    cfg.lights.push_back(pointLight({-1, 2, -1}, 20.f));
    const FrameSetup open = resolveFrame(scene, cfg, 0);
    FrameSetup shut = open;
    shut.lights[0].position = glm::vec3(0.8f, 0.5f, 0.8f);  // the box's centre
    const std::vector<FrameSetup> setups = {open, shut, shut, open, open};

    for (RenderMode mode : {RenderMode::Pooled, RenderMode::Rsm, RenderMode::AllSm}) {
        SCOPED_TRACE(toString(mode));
        const RenderSettings rs = withMode(cfg.render, mode);
        const auto frames = renderChecked(scene, rs, setups);
        EXPECT_GT(frames[0].img.pool.totalFlux, 0.0);
        EXPECT_GT(imageSum(frames[0].img), 0.0);
        for (int k : {1, 2}) {
            SCOPED_TRACE(k);
            const auto& f = frames[std::size_t(k)].img;
            EXPECT_EQ(f.pool.totalFlux, 0.0);
            EXPECT_EQ(f.pool.size, 0);
            EXPECT_EQ(f.pool.unpooled, 0);
            EXPECT_EQ(f.pool.added, 0);
            double maxValue = 0;
            for (float v : f.linearRgb) maxValue = std::max(maxValue, double(v));
            EXPECT_EQ(maxValue, 0.0) << "light escapes the closed box";
        }
        if (mode == RenderMode::Pooled) {
            EXPECT_EQ(frames[1].img.pool.removedOccluded, frames[0].img.pool.size);
            // Back out: the pool grows by U a frame; the unpooled VPLs carry the
            // remainder, so the total flux is the full RSM's at once.
            EXPECT_EQ(frames[3].img.pool.added, rs.poolMaxAdded);
            EXPECT_EQ(frames[4].img.pool.size, 2 * rs.poolMaxAdded);  // static light: nothing retired
            EXPECT_NEAR(frames[3].img.pool.totalFlux, frames[0].img.pool.totalFlux, 1e-4 * frames[0].img.pool.totalFlux);
        } else {
            EXPECT_EQ(frames[3].img.linearRgb, frames[0].img.linearRgb);
        }
    }
}

TEST_P(HardEnclosed, LightsLyingOnASurface) {
    const float rho = 0.5f, intensity = 10.f;
    const Scene scene = closedRoom(kRoomLo, kRoomHi, glm::vec3(rho));
    struct Case {
        const char* name;
        LightSpec light;
        double solidAngle;  // of the flux-weighted view: int s^2 dw
        int darkAxis;       // the surface the light lies on: x = value or y = value
        float darkValue;
    };
    LightSpec wallSpot = spotLight({-2, 1.5f, 0.2f}, {0, 1.5f, 0.2f}, intensity, 0, 60);
    const Case cases[] = {
        {"point in the open", pointLight({0.3f, 1.5f, -0.4f}, intensity), 4 * kPi, -1, 0},
        {"point on the floor", pointLight({0.3f, 0.f, -0.4f}, intensity), 2 * kPi, 1, 0.f},
        {"spot on the wall", wallSpot, spotSolidAngleIntegral(0, glm::radians(60.0)), 0, -2.f},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        Config cfg = lookAtConfig({1.2f, 1.6f, 1.9f}, {-0.5f, 0.8f, -1.f}, 70.f);
        cfg.lights.push_back(c.light);
        for (RenderMode mode : {RenderMode::Pooled, RenderMode::Rsm}) {
            SCOPED_TRACE(toString(mode));
            const auto frames = renderChecked(scene, withMode(cfg.render, mode), resolveFrames(scene, cfg, 1));
            const Frame& f = frames[0];
            const double want = rho * intensity * c.solidAngle;
            std::printf("%s, %s: VPL flux %.4f, analytic %.4f\n", c.name, toString(mode), f.img.pool.totalFlux, want);
            EXPECT_NEAR(f.img.pool.totalFlux, want, 0.002 * want);  // measured 6e-5
            if (c.darkAxis < 0) continue;
            // The surface under the light gets indirect light only: compare with a direct render.
            const auto direct = renderFrames(scene, withMode(cfg.render, RenderMode::Direct), resolveFrames(scene, cfg, 1));
            int onSurface = 0;
            for (int i = 0; i < kSize * kSize; ++i) {
                const float* p = &f.positions[std::size_t(i) * 4];
                if (p[3] == 0.f || std::abs(p[c.darkAxis] - c.darkValue) > 1e-4f) continue;
                ++onSurface;
                ASSERT_EQ(direct[0].img.linearRgb[std::size_t(i) * 3], 0.f) << "direct light on the light's own surface";
                EXPECT_GT(f.img.linearRgb[std::size_t(i) * 3], 0.f) << "no indirect light at pixel " << i;
            }
            EXPECT_GT(onSurface, 200);
        }
    }
}

VPL_HARD_BOTH_BACKENDS(HardEnclosed);

}  // namespace
