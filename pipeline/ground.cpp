// The ground and its shadow catcher's composite (ground.h).
#include "pipeline/ground.h"

#include "pipeline/error.h"
#include "pipeline/vpl.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vpl {
namespace {
constexpr int kGroundSegments = 96;
}  // namespace

void addGround(Scene& scene, const GroundSpec& spec) {
    if (scene.bounds.empty()) throw InputError(spec.where, "ground: the scene has no geometry to stand it under");
    if (scene.subjectBounds.empty()) scene.subjectBounds = scene.bounds;
    const Bounds& subject = scene.subjectBounds;
    const glm::vec3 c = subject.center();
    const float y = spec.height.value_or(subject.min.y);
    const float e = spec.radius.value_or(kGroundExtentRadii * std::max(subject.radius(), 1e-3f));

    Material m;
    m.name = spec.shadowCatcher ? "ground (shadow catcher)" : "ground";
    m.baseColorFactor = glm::vec4(spec.color, 1.f);
    m.doubleSided = true;
    m.shadowCatcher = spec.shadowCatcher;
    scene.materials.push_back(m);

    Primitive p;
    p.name = "the ground (config ground:)";
    p.material = int(scene.materials.size()) - 1;
    // A disc (the same under a turntable's turn), a fan about its centre,
    // counter-clockwise seen from above: the front faces +Y.
    p.positions.push_back({c.x, y, c.z});
    for (int i = 0; i < kGroundSegments; ++i) {
        const float a = 6.28318531f * float(i) / float(kGroundSegments);
        p.positions.push_back({c.x + e * std::cos(a), y, c.z - e * std::sin(a)});
    }
    p.normals.assign(p.positions.size(), glm::vec3(0.f, 1.f, 0.f));
    for (int i = 0; i < kGroundSegments; ++i)
        p.indices.insert(p.indices.end(), {0u, std::uint32_t(1 + i), std::uint32_t(1 + (i + 1) % kGroundSegments)});
    for (const glm::vec3& v : p.positions) p.bounds.extend(v);
    scene.bounds.extend(p.bounds);
    scene.primitives.push_back(std::move(p));
}

CatcherPixel shadowCatcherPixel(const glm::vec3& lit, float unshadowedLuminance) {
    CatcherPixel out;
    if (!(unshadowedLuminance > 0.f)) return out;  // no light reaches it: nothing to show
    const float r = float(luminance(lit)) / unshadowedLuminance;
    if (r <= 1.f) {
        out.alpha = std::clamp(1.f - r, 0.f, 1.f);
    } else {
        out.colour = lit * (1.f - 1.f / r);
    }
    return out;
}

}  // namespace vpl
