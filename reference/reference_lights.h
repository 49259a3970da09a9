#pragma once
// The punctual lights as the reference evaluates them: in the form the
// shaders take them (setLightUniforms in gpu/light_shadows.cpp) and what
// each sends to a point, unshadowed, as light.glsl computes it.
#include "pipeline/frame.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vpl::ref {

// A punctual light's parameters in the form the shaders use (setLightUniforms).
struct LightParams {
    LightType type;
    glm::vec3 position, direction, radiantColor;
    float range, spotScale, spotOffset;
    bool on;
};

inline LightParams lightParams(const FrameLight& l) {
    LightParams p;
    p.type = l.type;
    p.position = l.position;
    p.direction = l.direction;
    p.radiantColor = l.color * l.intensity;
    p.range = l.range;
    p.spotScale = 1.f / std::max(1e-3f, std::cos(l.innerConeRad) - std::cos(l.outerConeRad));
    p.spotOffset = -std::cos(l.outerConeRad) * p.spotScale;
    p.on = l.intensity > 0.f;
    return p;
}

// The light's unshadowed arrival at p: direction toward it, distance
// (infinite for directional) and attenuation (1/d^2, range window, spot
// falloff) as the shaders compute it. Returns the attenuation (0: none).
inline float arrival(const LightParams& l, const glm::vec3& p, glm::vec3& toLight, float& dist) {
    if (l.type == LightType::Directional) {
        toLight = -l.direction;
        dist = std::numeric_limits<float>::infinity();
        return 1.f;
    }
    const glm::vec3 d = l.position - p;
    dist = std::max(glm::length(d), 1e-6f);
    toLight = d / dist;
    float atten = 1.f / (dist * dist);
    if (l.range > 0.f) {
        const float r = dist / l.range;
        atten *= std::clamp(1.f - r * r * r * r, 0.f, 1.f);
    }
    if (l.type == LightType::Spot) {
        const float sp = std::clamp(glm::dot(l.direction, -toLight) * l.spotScale + l.spotOffset, 0.f, 1.f);
        atten *= sp * sp;
    }
    return atten;
}

}  // namespace vpl::ref
