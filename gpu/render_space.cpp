#include "gpu/render_space.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace vpl::gpu {

RenderSpace::RenderSpace(const Bounds& sceneBounds) {
    const float r = sceneBounds.radius();
    radius = r > 0.f && std::isfinite(r) ? r : 1.f;
    if (!sceneBounds.empty()) {
        const double grid = std::exp2(std::ceil(std::log2(4.0 * double(radius))));
        origin = glm::round(glm::dvec3(sceneBounds.center()) / grid) * grid;
        bounds.extend(glm::vec3(glm::dvec3(sceneBounds.min) - origin));
        bounds.extend(glm::vec3(glm::dvec3(sceneBounds.max) - origin));
    }
}

FrameSetup RenderSpace::toRenderSpace(const FrameSetup& worldFrame) const {
    FrameSetup f = worldFrame;
    if (origin == glm::dvec3(0.0)) return f;
    for (auto& l : f.lights) l.position = glm::vec3(glm::dvec3(l.position) - origin);
    f.camera.position = glm::vec3(glm::dvec3(f.camera.position) - origin);
    // viewFromRender = viewFromWorld * worldFromRender, in double: in float the
    // product would lose what the translation by origin cancels.
    f.camera.viewFromWorld = glm::mat4(glm::dmat4(worldFrame.camera.viewFromWorld) *
                                       glm::translate(glm::dmat4(1.0), origin));
    // A mesh's motion in render space: renderFromWorld x motion x worldFromRender, in double.
    const glm::dmat4 toWorld = glm::translate(glm::dmat4(1.0), origin), fromWorld = glm::translate(glm::dmat4(1.0), -origin);
    for (auto& m : f.pose.motion)
        if (m != glm::mat4(1.f)) m = glm::mat4(fromWorld * glm::dmat4(m) * toWorld);
    // A skin's matrices take mesh space to world space: render space is one translation after.
    for (auto& skin : f.pose.skinning)
        for (auto& m : skin) m = glm::mat4(fromWorld * glm::dmat4(m));
    return f;
}

std::pair<float, float> RenderSpace::depthRange(const glm::vec3& eye) const {
    const float r = radius;
    const float d = glm::length(bounds.center() - eye);
    float farPlane = d + r * 1.01f;
    float nearPlane = std::max(d - r * 1.01f, farPlane * 1e-4f);
    return {nearPlane, farPlane};
}

LightViews RenderSpace::lightViews(const FrameLight& light, int size) const {
    LightViews v;
    const bool wide = light.type == LightType::Point ||
                      (light.type == LightType::Spot && light.outerConeRad > glm::radians(60.f));
    if (light.type == LightType::Directional) {
        const float r = radius * 1.01f;
        const glm::vec3 c = bounds.center();
        const glm::mat4 view = glm::lookAt(c - light.direction * r * 2.f, c, anyPerpendicular(light.direction));
        v.clipFromWorld.push_back(glm::ortho(-r, r, -r, r, r * 0.5f, r * 3.5f) * view);
        v.axis.push_back(light.direction);
        v.ortho = true;
        v.texelAtUnitDist = 2.f * r / float(size);
        v.planeTexelArea = v.texelAtUnitDist * v.texelAtUnitDist;
    } else if (!wide) {
        const float fov = std::min(2.f * light.outerConeRad + glm::radians(4.f), glm::radians(150.f));
        auto [n, f] = depthRange(light.position);
        const glm::mat4 view =
            glm::lookAt(light.position, light.position + light.direction, anyPerpendicular(light.direction));
        v.clipFromWorld.push_back(glm::perspective(fov, 1.f, n, f) * view);
        v.axis.push_back(light.direction);
        v.texelAtUnitDist = 2.f * std::tan(fov * 0.5f) / float(size);
        v.planeTexelArea = v.texelAtUnitDist * v.texelAtUnitDist;
    } else {
        auto [n, f] = depthRange(light.position);
        n = std::min(n, f * 1e-3f);  // faces look in every direction
        const glm::mat4 proj = glm::perspective(glm::radians(90.f), 1.f, n, f);
        for (int face = 0; face < 6; ++face) {
            v.clipFromWorld.push_back(
                proj * glm::lookAt(light.position, light.position + kCubeTargets[face], kCubeUps[face]));
            v.axis.push_back(kCubeTargets[face]);
        }
        v.cube = true;
        v.texelAtUnitDist = 2.f / float(size);
        v.planeTexelArea = v.texelAtUnitDist * v.texelAtUnitDist;
    }
    return v;
}

}  // namespace vpl::gpu
