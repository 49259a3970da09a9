#include "pipeline/frame.h"

#include "pipeline/keyframes.h"
#include "pipeline/motion.h"
#include "pipeline/sequence.h"
#include "pipeline/studio_rig.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <string>

namespace vpl {
namespace {

constexpr float kHalfPi = 1.5707963267948966f;
// Lengths below this (metres) count as zero when aiming cameras and lights.
constexpr float kTinyLength = 1e-6f;

std::string formatTime(float t) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(t));
    return buf;
}

template <class Items>
std::string nameList(const Items& items) {
    if (items.empty()) return "none";
    std::string s;
    for (const auto& item : items) {
        if (!s.empty()) s += ", ";
        s += "'" + item.name + "'";
    }
    return s;
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Distances from `eye` to the nearest and farthest points of the bounds.
void boundsDistances(const Bounds& b, const glm::vec3& eye, float& nearest, float& farthest) {
    nearest = glm::length(glm::clamp(eye, b.min, b.max) - eye);
    farthest = 0.f;
    for (int i = 0; i < 8; ++i) {
        glm::vec3 corner((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
        farthest = std::max(farthest, glm::length(corner - eye));
    }
}

// Finite depth planes enclosing the scene from `eye`, unless the config or the
// glTF gave them. A view-space depth never exceeds the Euclidean distance, so
// the farthest corner bounds zfar; znear stays within 1/1000 of zfar to keep
// 24-bit depth precise even when the eye is inside the bounds (a room).
// A given plane <= 0 means "choose one".
void choosePlanes(const Bounds& b, const glm::vec3& eye, float znearGiven, float zfarGiven, float& znear,
                  float& zfar) {
    float autoNear = 0.05f, autoFar = 100.f;
    if (!b.empty()) {
        float nearest, farthest;
        boundsDistances(b, eye, nearest, farthest);
        autoFar = std::max(farthest * 1.01f, 1e-3f);
        autoNear = std::max(nearest * 0.5f, autoFar * 1e-3f);
    }
    znear = znearGiven > 0.f ? znearGiven : autoNear;
    zfar = zfarGiven > 0.f ? zfarGiven : autoFar;
    if (!(zfar > znear)) {
        // A given plane wins over a chosen one: move the chosen one out of its way.
        if (zfarGiven > 0.f && !(znearGiven > 0.f)) znear = zfar * 1e-3f;
        else zfar = znear * 1000.f;
    }
}

// An up vector not parallel to `forward`: the requested one, else the world axis
// least aligned with the view direction.
glm::vec3 usableUp(const glm::vec3& forward, const glm::vec3& up) {
    glm::vec3 f = glm::normalize(forward);
    if (glm::length(up) > kTinyLength && glm::length(glm::cross(f, glm::normalize(up))) > 1e-4f) return up;
    glm::vec3 a = glm::abs(f);
    if (a.y <= a.x && a.y <= a.z) return {0.f, 1.f, 0.f};
    if (a.z <= a.x) return {0.f, 0.f, 1.f};
    return {1.f, 0.f, 0.f};
}

float outputAspect(const Config& config) {
    return config.height > 0 && config.width > 0 ? float(config.width) / float(config.height) : 1.f;
}

const Camera* findCamera(const Scene& scene, const std::string& name) {
    for (const Camera& c : scene.cameras)
        if (c.name == name) return &c;
    return nullptr;
}

int findLight(const Scene& scene, const std::string& name) {
    for (std::size_t i = 0; i < scene.lights.size(); ++i)
        if (scene.lights[i].name == name) return int(i);
    return -1;
}

// Where the camera and lights stand at a frame: the turntable's rotation (the
// object turning one way is the studio turning the other), else identity.
glm::mat4 studioRig(const Scene& scene, const TurntableSpec& turntable, int frame) {
    if (!turntable.enabled) return glm::mat4(1.f);
    const glm::vec3 pivot = turntable.pivot.value_or(scene.subject().empty() ? glm::vec3(0.f) : scene.subject().center());
    const float angle = -float(turntable.angleRad(frame));
    return glm::translate(glm::mat4(1.f), pivot) * glm::rotate(glm::mat4(1.f), angle, turntable.axis) *
           glm::translate(glm::mat4(1.f), -pivot);
}

glm::vec3 movePoint(const glm::mat4& rig, const glm::vec3& p) { return glm::vec3(rig * glm::vec4(p, 1.f)); }
glm::vec3 moveVector(const glm::mat4& rig, const glm::vec3& v) { return glm::mat3(rig) * v; }

// A look-at camera; eye, target and up are given before the rig moves them.
FrameCamera lookAtCamera(const glm::vec3& eyeBefore, const glm::vec3& targetBefore, const glm::vec3& upBefore,
                         float yfovRad, float aspect, const Scene& scene, const CameraSpec& spec, const glm::mat4& rig) {
    const glm::vec3 eye = movePoint(rig, eyeBefore), target = movePoint(rig, targetBefore), up = moveVector(rig, upBefore);
    FrameCamera cam;
    cam.position = eye;
    cam.perspective = true;
    cam.yfovRad = yfovRad;
    choosePlanes(scene.bounds, eye, spec.znear.value_or(0.f), spec.zfar.value_or(0.f), cam.znear, cam.zfar);
    cam.viewFromWorld = glm::lookAt(eye, target, usableUp(target - eye, up));
    cam.clipFromView = glm::perspective(yfovRad, aspect, cam.znear, cam.zfar);
    return cam;
}

// A glTF camera at its node's (animated) world transform. The output's aspect
// replaces the camera's aspectRatio so pixels stay square (no letterbox);
// orthographic cameras keep ymag and widen xmag to the output's aspect.
FrameCamera gltfCamera(const Scene& scene, const Camera& c, const CameraSpec& spec, float aspect, float timeSec,
                       const glm::mat4& rig) {
    glm::mat4 world = rig * (c.node >= 0 && std::size_t(c.node) < scene.nodes.size()
                                 ? worldFromNode(scene, c.node, timeSec)
                                 : glm::mat4(1.f));
    glm::vec3 eye(world[3]);
    glm::vec3 forward = -glm::vec3(world[2]);
    glm::vec3 up(world[1]);
    if (!finite(eye) || !finite(forward) || glm::length(forward) < kTinyLength) {
        SourceLoc where = spec.where;
        if (where.file.empty()) where.file = scene.sourcePath;
        throw InputError(where, "glTF camera '" + c.name + "' has a degenerate node transform at t=" +
                                    formatTime(timeSec) + "s");
    }
    FrameCamera cam;
    cam.position = eye;
    cam.viewFromWorld = glm::lookAt(eye, eye + glm::normalize(forward), usableUp(forward, up));
    float znear = spec.znear.value_or(c.znear);
    float zfar = spec.zfar.value_or(c.zfar);  // glTF zfar 0 (absent) = infinite: chosen from the bounds
    if (c.perspective) {
        choosePlanes(scene.bounds, eye, znear, zfar, cam.znear, cam.zfar);
        cam.perspective = true;
        cam.yfovRad = c.yfovRad;
        cam.clipFromView = glm::perspective(c.yfovRad, aspect, cam.znear, cam.zfar);
    } else {
        // glTF allows znear = 0 for orthographic cameras; ortho depth is linear, so keep it.
        choosePlanes(scene.bounds, eye, 0.f, zfar, cam.znear, cam.zfar);
        if (znear >= 0.f && znear < cam.zfar) cam.znear = znear;
        cam.perspective = false;
        cam.yfovRad = 0.f;
        float ymag = c.ymag > 0.f ? c.ymag : 1.f;
        float xmag = ymag * aspect;
        cam.clipFromView = glm::ortho(-xmag, xmag, -ymag, ymag, cam.znear, cam.zfar);
    }
    return cam;
}

// Frames the bounding sphere from the front (+Z) and above, looking at its
// centre, from the distance at which its silhouette spans kAutoFrameFill of
// the frame's narrower side (tan of its angular radius = kAutoFrameFill x tan
// of half the narrower field of view), at any aspect ratio.
FrameCamera autoCamera(const Scene& scene, const CameraSpec& spec, float aspect, const glm::mat4& rig) {
    const Bounds& subject = scene.subject();  // not the ground (pipeline/ground.h)
    glm::vec3 centre = subject.center();
    float radius = subject.radius() > 0.f ? subject.radius() : 1.f;
    float yfov = spec.yfovRad;
    float hfov = 2.f * std::atan(std::tan(yfov * 0.5f) * aspect);
    float fov = std::min(yfov, hfov);
    float distance = radius / std::sin(std::atan(kAutoFrameFill * std::tan(fov * 0.5f)));
    glm::vec3 fromCentre = glm::normalize(glm::vec3(0.f, 0.4f, 1.f));
    return lookAtCamera(centre + fromCentre * distance, centre, {0.f, 1.f, 0.f}, yfov, aspect, scene, spec, rig);
}

FrameCamera resolveCamera(const Scene& scene, const Config& config, float timeSec, const glm::mat4& rig) {
    const CameraSpec& spec = config.camera;
    float aspect = outputAspect(config);
    switch (spec.kind) {
        case CameraSpec::Kind::Gltf: {
            const Camera* c = findCamera(scene, spec.gltfName);
            if (!c)
                throw InputError(spec.where, "the scene has no camera named '" + spec.gltfName +
                                                 "'; its cameras: " + nameList(scene.cameras));
            return gltfCamera(scene, *c, spec, aspect, timeSec, rig);
        }
        case CameraSpec::Kind::LookAt: {
            // The path's tracks replace the static values they key.
            const CameraPath& path = spec.path;
            const glm::vec3 eye = path.position.empty() ? spec.position : path.position.eval(timeSec);
            const glm::vec3 target = path.target.empty() ? spec.target : path.target.eval(timeSec);
            const glm::vec3 up = path.up.empty() ? spec.up : path.up.eval(timeSec);
            float yfovRad = spec.yfovRad;
            if (!path.yfovRad.empty()) {
                // A smooth curve can overshoot between keys: the field of view stays within the keyed ones.
                const auto [lo, hi] = std::minmax_element(path.yfovRad.values.begin(), path.yfovRad.values.end());
                yfovRad = std::clamp(path.yfovRad.eval(timeSec), *lo, *hi);
            }
            const SourceLoc& where = path.empty() ? spec.where : path.where;
            const std::string at = path.empty() ? "" : " at t=" + formatTime(timeSec) + "s";
            if (!finite(eye) || !finite(target))
                throw InputError(where, "camera position or target is not a finite point" + at);
            if (glm::length(target - eye) < kTinyLength)
                throw InputError(where, "camera target must differ from its position" + at);
            if (spec.upGiven && (!finite(up) || glm::length(up) < kTinyLength ||
                                 glm::length(glm::cross(glm::normalize(target - eye), glm::normalize(up))) < 1e-4f))
                throw InputError(where, "camera up must not be parallel to the view direction (target - position)" + at);
            return lookAtCamera(eye, target, up, yfovRad, aspect, scene, spec, rig);
        }
        case CameraSpec::Kind::Auto:
            if (!scene.cameras.empty()) return gltfCamera(scene, scene.cameras.front(), spec, aspect, timeSec, rig);
            return autoCamera(scene, spec, aspect, rig);
    }
    return autoCamera(scene, spec, aspect, rig);
}

FrameLight lightFromGltf(const Scene& scene, const Light& light, float timeSec) {
    FrameLight fl;
    fl.name = light.name;
    fl.type = light.type;
    fl.color = light.color;
    fl.intensity = light.intensity;
    fl.range = light.range;
    fl.innerConeRad = light.innerConeRad;
    fl.outerConeRad = light.outerConeRad;
    if (light.node >= 0 && std::size_t(light.node) < scene.nodes.size()) {
        glm::mat4 world = worldFromNode(scene, light.node, timeSec);
        fl.position = glm::vec3(world[3]);
        glm::vec3 d = -glm::vec3(world[2]);
        if (finite(d) && glm::length(d) > kTinyLength) fl.direction = glm::normalize(d);
    }
    return fl;
}

FrameLight newLight(const LightSpec& spec) {
    if (!spec.type) throw InputError(spec.where, "light '" + spec.name + "' needs a type (spot, point or directional)");
    Light defaults;
    FrameLight fl;
    fl.name = spec.name;
    fl.type = *spec.type;
    fl.color = defaults.color;
    fl.intensity = defaults.intensity;
    fl.range = defaults.range;
    fl.innerConeRad = defaults.innerConeRad;
    fl.outerConeRad = defaults.outerConeRad;
    return fl;
}

// Applies a spec's static fields, then its keyframed path at timeSec. Path
// tracks beat static values; a target (aiming from the final position) beats a
// direction given at the same level.
void applySpec(FrameLight& fl, const LightSpec& spec, float timeSec) {
    if (spec.type) fl.type = *spec.type;
    if (spec.position) fl.position = *spec.position;
    if (spec.color) fl.color = *spec.color;
    if (spec.intensity) fl.intensity = *spec.intensity;
    if (spec.range) fl.range = *spec.range;
    if (spec.innerConeRad) fl.innerConeRad = *spec.innerConeRad;
    if (spec.outerConeRad) fl.outerConeRad = *spec.outerConeRad;

    const LightPath& path = spec.path;
    if (!path.position.empty()) fl.position = path.position.eval(timeSec);
    // Catmull-Rom can overshoot below zero between keys; light cannot be negative.
    if (!path.color.empty()) fl.color = glm::max(path.color.eval(timeSec), glm::vec3(0.f));
    if (!path.intensity.empty()) fl.intensity = std::max(path.intensity.eval(timeSec), 0.f);

    std::optional<glm::vec3> direction, target;
    if (!path.direction.empty()) direction = path.direction.eval(timeSec);
    else if (!path.target.empty()) target = path.target.eval(timeSec);
    else if (spec.target) target = *spec.target;
    else if (spec.direction) direction = *spec.direction;
    if (target) direction = *target - fl.position;
    if (direction) {
        if (!finite(*direction) || glm::length(*direction) < kTinyLength)
            throw InputError(spec.where, "light '" + spec.name + "': " +
                                             (target ? "target equals position" : "direction is zero") +
                                             " at t=" + formatTime(timeSec) + "s");
        fl.direction = glm::normalize(*direction);
    }

    if (fl.type == LightType::Spot &&
        !(fl.innerConeRad >= 0.f && fl.innerConeRad <= fl.outerConeRad && fl.outerConeRad > 0.f &&
          fl.outerConeRad <= kHalfPi))
        throw InputError(spec.where, "light '" + spec.name + "': cone angles need 0 <= inner <= outer <= 90 degrees, outer > 0");
    if (!(fl.intensity >= 0.f) || !std::isfinite(fl.intensity))
        throw InputError(spec.where, "light '" + spec.name + "': intensity must be finite and >= 0");
}

std::vector<FrameLight> resolveLights(const Scene& scene, const Config& config, float timeSec,
                                      const FrameCamera& camera, const glm::mat4& rig) {
    // Which config spec overrides which glTF light (by index).
    std::vector<const LightSpec*> overrideOf(scene.lights.size(), nullptr);
    for (const LightSpec& spec : config.lights) {
        if (!spec.overridesGltf) continue;
        int i = findLight(scene, spec.name);
        if (i < 0)
            throw InputError(spec.where, "the scene has no light named '" + spec.name + "'; its lights: " +
                                             nameList(scene.lights));
        if (overrideOf[std::size_t(i)])
            throw InputError(spec.where, "glTF light '" + spec.name + "' is overridden twice (first at " +
                                             overrideOf[std::size_t(i)]->where.str() + ")");
        overrideOf[std::size_t(i)] = &spec;
    }

    std::vector<FrameLight> lights;
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        if (!config.gltfLights && !overrideOf[i]) continue;
        FrameLight fl = lightFromGltf(scene, scene.lights[i], timeSec);
        if (overrideOf[i]) {
            applySpec(fl, *overrideOf[i], timeSec);
        } else {
            // Repair what a loose glTF may carry rather than refuse it.
            fl.outerConeRad = std::clamp(fl.outerConeRad, 1e-4f, kHalfPi);
            fl.innerConeRad = std::clamp(fl.innerConeRad, 0.f, fl.outerConeRad);
        }
        lights.push_back(fl);
    }
    for (const LightSpec& spec : config.lights) {
        if (spec.overridesGltf) continue;
        FrameLight fl = newLight(spec);
        applySpec(fl, spec, timeSec);
        lights.push_back(fl);
    }
    for (FrameLight& fl : lights) {
        fl.position = movePoint(rig, fl.position);
        fl.direction = moveVector(rig, fl.direction);  // a rotation: stays unit
    }
    // The studio rig (pipeline/studio_rig.h) when asked for, or when nothing
    // else lights the frame (an environment does).
    if ((lights.empty() && !scene.environment) || config.studioLights) {
        const FrameCamera unrigged = rig == glm::mat4(1.f) ? camera : resolveCamera(scene, config, timeSec, glm::mat4(1.f));
        for (FrameLight& fl : studioRig(scene, camera, unrigged, rig)) lights.push_back(std::move(fl));
    }
    return lights;
}

// The environment's directional lights (pipeline/environment.h), turned by
// rotation_deg about +Y and then by the turntable with everything else.
void addEnvironmentLights(const Environment& env, bool studio, const Config& config, const glm::mat4& rig,
                          FrameSetup& setup) {
    const glm::mat3 worldFromEnv = glm::mat3(rig) * glm::mat3(glm::rotate(glm::mat4(1.f), glm::radians(config.environment.rotationDeg),
                                                                         glm::vec3(0.f, 1.f, 0.f)));
    setup.environmentFromWorld = glm::transpose(worldFromEnv);
    const std::vector<EnvironmentLight> cut = environmentLights(env, config.render.environmentLightsFor(studio));
    for (std::size_t i = 0; i < cut.size(); ++i) {
        FrameLight fl;
        fl.name = "env_" + std::to_string(i);
        fl.type = LightType::Directional;
        fl.direction = glm::normalize(worldFromEnv * -cut[i].fromDir);
        fl.intensity = std::max({cut[i].irradiance.x, cut[i].irradiance.y, cut[i].irradiance.z});
        fl.color = cut[i].irradiance / fl.intensity;
        fl.environment = true;
        setup.lights.push_back(fl);
    }
}

}  // namespace

FrameSetup resolveFrame(const Scene& scene, const Config& config, int frame) {
    FrameSetup setup;
    setup.frame = frame;
    setup.timeSec = config.frames.fps > 0.f ? config.frames.timeSec(frame) : 0.f;
    const glm::mat4 rig = studioRig(scene, config.turntable, frame);
    setup.camera = resolveCamera(scene, config, setup.timeSec, rig);
    setup.lights = resolveLights(scene, config, setup.timeSec, setup.camera, rig);
    const bool rigged = std::any_of(setup.lights.begin(), setup.lights.end(), [](const FrameLight& l) { return l.studio; });
    setup.environment = scene.environment ? scene.environment : rigged ? studioEnvironment() : nullptr;
    if (setup.environment) addEnvironmentLights(*setup.environment, !scene.environment, config, rig, setup);
    setup.pose = geometryPose(scene, setup.timeSec);
    return setup;
}

bool validateConfigAgainstScene(const Scene& scene, const Config& config, const std::function<bool()>& stopRequested) {
    // Every frame is resolved once: names, overrides and per-time problems (a
    // light path passing through its target) all surface before any output.
    // Resolving is about a microsecond per frame: seconds for the longest ranges.
    // A selection with gaps (--frames 0-99:5) resolves only its frames, unless the
    // mode renders the frames between and before too, from the sequence's first (framesCarryState).
    constexpr int kFramesBetweenStopChecks = 4096;
    const FrameRange& frames = config.frames;
    const bool everyFrame = framesCarryState(config.render.mode);
    const int n = everyFrame ? frames.carriedSpanCount() : frames.count();
    for (int i = 0; i < n; ++i) {
        if (stopRequested && i % kFramesBetweenStopChecks == 0 && stopRequested()) return false;
        resolveFrame(scene, config, everyFrame ? frames.sequenceStart() + i : frames.at(i));
    }
    if (config.frames.end < config.frames.start) resolveFrame(scene, config, config.frames.start);
    return true;
}

}  // namespace vpl
