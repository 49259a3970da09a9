#pragma once
// One frame, fully resolved: where the camera is and what every light does at
// this frame's time. The renderer needs nothing else from the config.
#include "pipeline/config.h"
#include "pipeline/motion.h"
#include "pipeline/scene.h"

#include <functional>
#include <memory>
#include <vector>

namespace vpl {

struct FrameLight {
    std::string name;
    LightType type = LightType::Point;
    glm::vec3 position{0.f};      // world; unused for directional
    glm::vec3 direction{0.f, 0.f, -1.f};  // world, unit: where the light points (spot, directional)
    glm::vec3 color{1.f};
    float intensity = 0.f;        // cd or lx
    float range = 0.f;            // 0 = infinite
    float innerConeRad = 0.f, outerConeRad = 0.7853981633974483f;
    bool studio = false;          // one of the studio rig's (pipeline/studio_rig.h): for `plan`'s reasons
    // One of the environment's directional lights (pipeline/environment.h,
    // environmentLights): the GPU lights with them; the reference skips them
    // and integrates the environment itself.
    bool environment = false;
};

struct FrameCamera {
    glm::mat4 viewFromWorld{1.f};
    glm::mat4 clipFromView{1.f};
    glm::vec3 position{0.f};
    float znear = 0.01f, zfar = 100.f;  // finite planes used for the depth buffer
    bool perspective = true;  // false: orthographic glTF camera
    float yfovRad = 0.8f;     // vertical field of view (perspective only, 0 for orthographic)
};

struct FrameSetup {
    int frame = 0;
    float timeSec = 0.f;
    FrameCamera camera;
    std::vector<FrameLight> lights;
    // The environment that lights the frame: the scene's (config environment:),
    // else the studio rig's (studioEnvironment) when the rig lights it, else null.
    // Its directional lights are among `lights` (FrameLight::environment).
    std::shared_ptr<const Environment> environment;
    // World direction -> environment-space direction (pipeline/environment.h):
    // the environment's rotation_deg about +Y, and a turntable's turn, which
    // carries the environment with the camera and the lights.
    glm::mat3 environmentFromWorld{1.f};
    // Where the meshes are at this time (pipeline/motion.h): each primitive's
    // rigid motion from the rest pose, each skin's joint matrices; empty when
    // nothing moves or deforms: the geometry is the scene's as loaded.
    GeometryPose pose;
};

// The automatic camera's framing: the bounding sphere's silhouette spans this
// share of the frame's narrower side (a 5% margin at each edge).
inline constexpr float kAutoFrameFill = 0.9f;

// Resolves camera, lights and the meshes' motion for a frame at time frame / fps. Throws InputError
// (with the config's location) when the config names a glTF camera or light the
// scene lacks, overrides a glTF light twice, adds a light without a type, aims a
// light at its own position, or leaves a spot's cone invalid. When no light
// remains, or the config asks for it (lights: studio), the studio rig
// (pipeline/studio_rig.h: auto_key, auto_fill, auto_rim) lights the bounds from
// the camera's view, with its dim uniform environment when the scene has none
// (docs/config.md). With a turntable, the camera and every
// light (the rig's included) revolve together about its axis, so the object
// seems to turn under them.
FrameSetup resolveFrame(const Scene& scene, const Config& config, int frame);

// Checks the config against the scene once before rendering (names exist,
// overrides make sense) so that errors come before any output is written.
// Every frame is resolved, which takes a few seconds for the longest ranges
// (kMaxFramesPerRun), so `stopRequested` (SIGINT) is asked every few thousand
// frames: returns false when it stopped the check, true when every frame passed.
bool validateConfigAgainstScene(const Scene& scene, const Config& config,
                                const std::function<bool()>& stopRequested = {});

}  // namespace vpl
