#pragma once
// The generated two_rooms scene as the GPU tests light it: its glTF camera,
// one spot high in the left room pointing down (so the right room is lit only
// through the doorway, by bounced light), at `size`x`size`, clamp tone map.
// Each test sets its own VPL counts, shadow-map size and tiling on top.
#include "pipeline/config.h"

#include <glm/glm.hpp>

namespace vpltest {

inline vpl::Config twoRoomsSpotConfig(vpl::RenderMode mode, int size) {
    vpl::Config cfg;
    cfg.width = cfg.height = size;
    cfg.camera.kind = vpl::CameraSpec::Kind::Gltf;
    cfg.camera.gltfName = "Camera";
    vpl::LightSpec spot;
    spot.name = "left_room_spot";
    spot.type = vpl::LightType::Spot;
    spot.position = glm::vec3(-1.5f, 2.4f, 0.f);
    spot.direction = glm::vec3(0.f, -1.f, 0.f);
    spot.intensity = 40.f;
    spot.innerConeRad = glm::radians(30.f);
    spot.outerConeRad = glm::radians(50.f);
    cfg.lights.push_back(spot);
    cfg.render.mode = mode;
    cfg.render.toneMap = vpl::ToneMap::Clamp;
    return cfg;
}

}  // namespace vpltest
