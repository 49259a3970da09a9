#pragma once
// The studio rig: the automatic lighting of a frame that has no light (and
// what `lights: studio` asks for), placed relative to the camera and sized to
// the scene's bounds, as a product or museum photographer sets one up:
//   auto_key  above and to the right of the view, on the camera's side;
//   auto_fill low on the other side, dimmer, to open the key's shadows;
//   auto_rim  behind the subject and above, to separate its silhouette.
// Spots aimed at the bounds' centre from twice the bounds' radius, each cone
// just wider than the bounding sphere; their illuminance at the centre is
// kStudioKeyLux, kStudioFillLux and kStudioRimLux (E = I / d^2 on the axis).
// The offsets are those of the automatic camera, which looks along -Z, turned
// about +Y to wherever the camera looks from (a camera looking straight down
// keeps them as they are), so a file's own camera looking from -Z is lit from
// its own side. A camera inside the bounds (a room, a closed vitrine) gets one
// spot just above it that points where it looks (a rig outside would light
// the walls' backs). With the spots comes a dim uniform environment
// (studioEnvironment), unless the scene has an environment of its own: it
// lights what none of the spots reaches (the dark side, a cavity's floor)
// with its visibility, as a studio's walls do. docs/config.md, "Automatic light".
#include "pipeline/environment.h"
#include "pipeline/frame.h"
#include "pipeline/scene.h"

#include <memory>
#include <vector>

namespace vpl {

// pi lux: a diffuse surface facing the key has radiance equal to its albedo.
inline constexpr float kStudioKeyLux = 3.14159265358979f;
inline constexpr float kStudioFillLux = 0.35f * kStudioKeyLux;  // a key-to-fill ratio near 3:1
inline constexpr float kStudioRimLux = 0.6f * kStudioKeyLux;
// The rig's environment: uniform grey radiance, so a surface open to all of it
// has radiance 0.1 x its albedo, a tenth of what the key gives it.
inline constexpr float kStudioEnvironmentRadiance = 0.1f;

// The rig for `camera` (the frame's, after a turntable's turn `rig`) seen from
// `unrigged` (the same camera before the turn: the rig's offsets follow its
// view, and `rig` then turns the lights with the camera). Exterior cameras get
// key, fill and rim; a camera inside the bounds, the key alone above it.
std::vector<FrameLight> studioRig(const Scene& scene, const FrameCamera& camera, const FrameCamera& unrigged,
                                  const glm::mat4& rig);

// The rig's dim uniform environment (kStudioEnvironmentRadiance), one shared
// instance; its source names it for `plan`.
const std::shared_ptr<const Environment>& studioEnvironment();

}  // namespace vpl
