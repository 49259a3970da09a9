#pragma once
// The GPU tests' small sequence scene: the project's relic room under a spot
// (the indirect bounce's primary light) and a point light, 64 x 64 with 48 VPLs
// and small maps, so a frame stays near 50 ms on llvmpipe. reuse_test and
// advance_test move its lights and camera frame by frame.
#include "pipeline/config.h"

#include <glm/gtc/constants.hpp>

namespace vpltest {

inline constexpr int kRelicRoomSize = 64;

inline vpl::Config relicRoomTwoLights(vpl::RenderMode mode) {
    using namespace vpl;
    Config cfg;
    cfg.width = cfg.height = kRelicRoomSize;
    cfg.camera.kind = CameraSpec::Kind::LookAt;
    cfg.camera.position = glm::vec3(0.f, 1.2f, 3.2f);
    cfg.camera.target = glm::vec3(0.f, 0.6f, 0.f);
    LightSpec spot;
    spot.name = "spot";
    spot.type = LightType::Spot;
    spot.position = glm::vec3(0.8f, 2.2f, 1.f);
    spot.target = glm::vec3(0.f, 0.f, 0.f);
    spot.intensity = 30.f;
    spot.outerConeRad = glm::radians(45.f);
    LightSpec point;
    point.name = "point";
    point.type = LightType::Point;
    point.position = glm::vec3(-1.f, 1.8f, 0.5f);
    point.intensity = 5.f;
    cfg.lights = {spot, point};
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
