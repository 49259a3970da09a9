#pragma once
// The GPU tests' small sequence scene: the project's relic room under a spot
// (the indirect bounce's primary light) and a point light, 64 x 64 with 48 VPLs
// and small maps, so a frame stays near 50 ms on llvmpipe. reuse_test and
// advance_test move its lights and camera frame by frame.
#include "hard/hard_util.h"
#include "pipeline/config.h"

namespace vpltest {

inline constexpr int kRelicRoomSize = 64;

inline vpl::Config relicRoomTwoLights(vpl::RenderMode mode) {
    using namespace vpl;
    Config cfg;
    cfg.width = cfg.height = kRelicRoomSize;
    cfg.camera.kind = CameraSpec::Kind::LookAt;
    cfg.camera.position = glm::vec3(0.f, 1.2f, 3.2f);
    cfg.camera.target = glm::vec3(0.f, 0.6f, 0.f);
    cfg.lights = {vplhard::spotLight({0.8f, 2.2f, 1.f}, {0.f, 0.f, 0.f}, 30.f, 0.f, 45.f),
                  vplhard::pointLight({-1.f, 1.8f, 0.5f}, 5.f)};
    cfg.gltfLights = false;
    cfg.render.mode = mode;
    cfg.render.vplCount = 48;
    cfg.render.unpooledVpls = 8;
    cfg.render.rsmSize = 32;
    cfg.render.shadowMapSize = 256;
    cfg.render.vplShadowMapSize = 16;
    return cfg;
}

}  // namespace vpltest
