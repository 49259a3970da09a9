// Keyframed lights through resolveFrame and the pooled renderer: a position
// track with two keys at the same time (the light jumps from the left room
// of two_rooms to the right one between two frames), a direction track of a
// single key, frames before the first key and after the last, for each
// interpolation. Held values must give a still light (nothing retired; with
// a full pool, identical frames); the jump must drop the left room's VPLs
// from the pool at once, refill it by at most U a frame, and keep the VPLs'
// total flux the RSM's, so the image right after the jump stays close to a
// fresh render.
#include "hard_util.h"

#include "io/formats/scene_source.h"

using namespace vpl;
using namespace vplhard;

namespace {

class HardKeyframes : public HardTest {};

Config jumpingSpotConfig(Interpolation interpolation) {
    Config cfg;
    cfg.width = cfg.height = kSize;
    cfg.camera.kind = CameraSpec::Kind::Gltf;
    cfg.camera.gltfName = "Camera";
    cfg.frames = FrameRange{-2, 11, 4.f};  // t = -0.5 .. 2.75 s around keys at 0, 1, 1 and 2 s
    LightSpec spot;
    spot.name = "jumper";
    spot.type = LightType::Spot;
    spot.intensity = 40.f;
    spot.innerConeRad = glm::radians(30.f);
    spot.outerConeRad = glm::radians(40.f);
    spot.path.position.interpolation = interpolation;
    spot.path.position.timesSec = {0.f, 1.f, 1.f, 2.f};
    spot.path.position.values = {glm::vec3(-1.6f, 2.3f, -0.5f), glm::vec3(-1.2f, 2.3f, 0.4f),
                                 glm::vec3(1.4f, 2.3f, 0.5f), glm::vec3(1.9f, 2.3f, -0.4f)};
    spot.path.direction.interpolation = interpolation;
    spot.path.direction.timesSec = {0.5f};  // one key: held for all time
    spot.path.direction.values = {glm::vec3(0.f, -1.f, 0.f)};
    cfg.lights.push_back(spot);
    cfg.render.toneMap = ToneMap::Clamp;
    cfg.render.shadowMapSize = 256;
    cfg.render.rsmSize = 64;
    cfg.render.vplCount = 128;
    cfg.render.unpooledVpls = 16;
    cfg.render.vplShadowMapSize = 32;
    return cfg;
}

TEST_P(HardKeyframes, DuplicateTimesSingleKeysAndHeldEndsThroughThePool) {
    const Scene scene = loadScene("generated:two_rooms");
    for (Interpolation interp : {Interpolation::Step, Interpolation::Linear, Interpolation::CatmullRom}) {
        SCOPED_TRACE("interpolation " + std::to_string(int(interp)));
        const Config cfg = jumpingSpotConfig(interp);
        std::vector<FrameSetup> setups;
        for (int f = cfg.frames.start; f <= cfg.frames.end; ++f) setups.push_back(resolveFrame(scene, cfg, f));
        const auto at = [&](int frame) { return std::size_t(frame - cfg.frames.start); };
        for (const auto& s : setups) {
            ASSERT_EQ(s.lights.size(), 1u);
            EXPECT_TRUE(std::isfinite(s.lights[0].position.x) && std::isfinite(s.lights[0].direction.x));
        }
        // Before the first key and after the last, the light holds still.
        EXPECT_EQ(setups[at(-2)].lights[0].position, setups[at(0)].lights[0].position);
        EXPECT_EQ(setups[at(8)].lights[0].position, setups[at(11)].lights[0].position);
        // The later of two keys at t = 1 s holds from 1 s on: the right room.
        EXPECT_GT(setups[at(4)].lights[0].position.x, 1.f);
        EXPECT_LT(setups[at(3)].lights[0].position.x, 0.f);

        const RenderSettings& rs = cfg.render;
        const auto frames = renderChecked(scene, rs, setups);
        for (int f : {-1, 0, 9, 10, 11}) {
            SCOPED_TRACE("held frame " + std::to_string(f));
            const auto& img = frames[at(f)].img;
            const auto& prev = frames[at(f) - 1].img;
            EXPECT_EQ(img.pool.removedOccluded + img.pool.removedAged, 0) << "VPLs retired under a still light";
            // A full pool stays as it is; one still refilling after the jump grows by U.
            if (prev.pool.size == rs.poolCapacity()) {
                EXPECT_EQ(img.pool.added, 0);
                if (f != 9) {
                    EXPECT_TRUE(img.linearRgb == prev.linearRgb) << "a still light changed the image";
                }
            } else {
                EXPECT_EQ(img.pool.added, std::min(rs.poolMaxAdded, rs.poolCapacity() - prev.pool.size));
            }
        }
        EXPECT_EQ(frames[at(0)].img.pool.size, rs.poolCapacity());
        // The jump: the left room's VPLs are unlit now and leave at once.
        const auto& before = frames[at(3)].img;
        const auto& after = frames[at(4)].img;
        std::printf("interp %d: jump removes %d of %d pooled VPLs, adds %d; VPL flux %.4f\n", int(interp),
                    after.pool.removedOccluded, before.pool.size, after.pool.added, after.pool.totalFlux);
        // Only the floor by the door is lit from both rooms (measured: 95-99% go).
        EXPECT_GT(after.pool.removedOccluded, before.pool.size * 9 / 10);
        EXPECT_LE(after.pool.added, rs.poolMaxAdded);
        // Against a fresh renderer whose pool was filled at the new pose.
        const auto fresh = renderFrames(scene, rs, {setups[at(4)]});
        EXPECT_NEAR(after.pool.totalFlux, fresh[0].img.pool.totalFlux, 1e-4 * fresh[0].img.pool.totalFlux);
        const double err = relativeL1(after, fresh[0].img);
        std::printf("interp %d: image right after the jump vs a fresh pool: L1 %.4f\n", int(interp), err);
        // The unpooled VPLs (no visibility) carry what the 8 new pooled ones
        // cannot: measured 0.05.
        EXPECT_LT(err, 0.1);
    }
}

VPL_HARD_DEFAULT_BACKEND(HardKeyframes);

}  // namespace
