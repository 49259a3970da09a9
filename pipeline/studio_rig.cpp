// The studio rig (studio_rig.h): key, fill and rim placed from the camera's view.
#include "pipeline/studio_rig.h"

#include <cmath>

namespace vpl {
namespace {

glm::vec3 movePoint(const glm::mat4& rig, const glm::vec3& p) { return glm::vec3(rig * glm::vec4(p, 1.f)); }

// The rig's offsets from the bounds' centre, for the automatic camera (looking
// along -Z): x to the view's right, y up, z towards the camera.
const glm::vec3 kKeyOffset(0.35f, 1.f, 0.8f);
const glm::vec3 kFillOffset(-1.f, 0.3f, 0.6f);
const glm::vec3 kRimOffset(-0.25f, 0.9f, -1.f);

// A spot at `centre + offset` (offset turned by `turn` about +Y, then moved by
// the turntable's `rig`) aimed at the centre from `distance`, `lux` there, its
// cone just wider than a sphere of `radius`.
FrameLight spotAt(const char* name, const glm::vec3& centre, float radius, float distance, const glm::vec3& offset,
                  float turn, float lux, const glm::mat4& rig) {
    const glm::vec3 o = glm::normalize(offset);
    const float c = std::cos(turn), s = std::sin(turn);
    const glm::vec3 turned(c * o.x + s * o.z, o.y, -s * o.x + c * o.z);
    FrameLight fl;
    fl.name = name;
    fl.type = LightType::Spot;
    fl.position = movePoint(rig, centre + turned * distance);
    fl.direction = glm::normalize(movePoint(rig, centre) - fl.position);
    fl.intensity = lux * distance * distance;
    fl.outerConeRad = std::asin(radius / distance) + 0.1f;  // 30 degrees + margin
    fl.innerConeRad = fl.outerConeRad * 0.75f;
    fl.studio = true;
    return fl;
}

}  // namespace

std::vector<FrameLight> studioRig(const Scene& scene, const FrameCamera& camera, const FrameCamera& unrigged,
                                  const glm::mat4& rig) {
    const Bounds& subject = scene.subject();  // not the ground (pipeline/ground.h)
    const glm::vec3 centre = subject.center();
    const float radius = subject.radius() > 0.f ? subject.radius() : 1.f;
    const glm::vec3 inset = subject.size() * 0.01f;
    const bool interior = !subject.empty() && glm::all(glm::greaterThan(camera.position, subject.min + inset)) &&
                          glm::all(glm::lessThan(camera.position, subject.max - inset));
    if (interior) {
        // One spot just above the camera, looking where it looks: kStudioKeyLux at the
        // bounds' centre, or one radius ahead when the centre is behind the camera.
        FrameLight fl;
        fl.name = "auto_key";
        fl.type = LightType::Spot;
        const glm::mat4 worldFromView = glm::inverse(camera.viewFromWorld);
        const glm::vec3 forward = glm::normalize(glm::vec3(worldFromView * glm::vec4(0, 0, -1, 0)));
        const glm::vec3 up = glm::normalize(glm::vec3(worldFromView * glm::vec4(0, 1, 0, 0)));
        fl.position = camera.position + up * (0.05f * radius);
        fl.direction = forward;
        const float ahead = glm::dot(centre - fl.position, forward);
        const float distance = ahead > 0.05f * radius ? glm::distance(centre, fl.position) : radius;
        fl.intensity = kStudioKeyLux * distance * distance;
        fl.outerConeRad = glm::radians(50.f);
        fl.innerConeRad = glm::radians(35.f);
        fl.studio = true;
        return {fl};
    }
    const float distance = 2.f * radius;
    // The offsets turned about +Y from +Z to the camera's horizontal back direction
    // (exactly unturned for a camera looking along -Z; unturned for one looking straight down).
    const glm::vec3 forward(glm::inverse(unrigged.viewFromWorld) * glm::vec4(0, 0, -1, 0));
    const bool level = std::hypot(forward.x, forward.z) > 1e-3f * glm::length(forward);
    const float turn = level ? std::atan2(-forward.x, -forward.z) : 0.f;
    return {spotAt("auto_key", centre, radius, distance, kKeyOffset, turn, kStudioKeyLux, rig),
            spotAt("auto_fill", centre, radius, distance, kFillOffset, turn, kStudioFillLux, rig),
            spotAt("auto_rim", centre, radius, distance, kRimOffset, turn, kStudioRimLux, rig)};
}

const std::shared_ptr<const Environment>& studioEnvironment() {
    static const std::shared_ptr<const Environment> env = [] {
        Environment e = Environment::uniform(glm::vec3(kStudioEnvironmentRadiance));
        e.source = "the studio rig's dim uniform environment";
        return std::make_shared<const Environment>(std::move(e));
    }();
    return env;
}

}  // namespace vpl
