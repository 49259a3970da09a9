#include "pipeline/geometry.h"

#include <cmath>
#include <cstddef>
#include <utility>

namespace vpl {

namespace {

using dvec3 = glm::dvec3;

// Unit vector of `v` or `fallback` when v is zero, tiny or not finite.
dvec3 normalizedOr(const dvec3& v, const dvec3& fallback) {
    double len = glm::length(v);
    if (!std::isfinite(len) || len <= 1e-300) return fallback;
    dvec3 u = v / len;
    return (std::isfinite(u.x) && std::isfinite(u.y) && std::isfinite(u.z)) ? u : fallback;
}

bool finite3(const dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

dvec3 perpendicularTo(const dvec3& n) {
    // Cross with the axis least aligned with n: never parallel, well conditioned.
    dvec3 a = glm::abs(n);
    dvec3 axis = (a.x <= a.y && a.x <= a.z) ? dvec3(1, 0, 0) : (a.y <= a.z ? dvec3(0, 1, 0) : dvec3(0, 0, 1));
    return normalizedOr(glm::cross(n, axis), dvec3(1, 0, 0));
}

}  // namespace

bool isFinite(const glm::vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }
bool isFinite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool isFinite(const glm::vec4& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

glm::vec3 anyPerpendicular(const glm::vec3& n) {
    dvec3 d(n);
    if (!finite3(d) || glm::length(d) <= 1e-300) return glm::vec3(1, 0, 0);
    return glm::vec3(perpendicularTo(normalizedOr(d, dvec3(0, 0, 1))));
}

std::vector<glm::vec3> generateSmoothNormals(const std::vector<glm::vec3>& positions,
                                             const std::vector<std::uint32_t>& triangleIndices) {
    const std::size_t n = positions.size();
    // Doubles: large scene coordinates squared stay exact enough and never overflow.
    std::vector<dvec3> sum(n, dvec3(0));
    for (std::size_t t = 0; t + 2 < triangleIndices.size(); t += 3) {
        std::uint32_t i0 = triangleIndices[t], i1 = triangleIndices[t + 1], i2 = triangleIndices[t + 2];
        if (i0 >= n || i1 >= n || i2 >= n) continue;
        if (i0 == i1 || i1 == i2 || i0 == i2) continue;
        dvec3 p0(positions[i0]), p1(positions[i1]), p2(positions[i2]);
        dvec3 face = glm::cross(p1 - p0, p2 - p0);
        if (!finite3(face)) continue;
        sum[i0] += face;
        sum[i1] += face;
        sum[i2] += face;
    }
    std::vector<glm::vec3> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = glm::vec3(normalizedOr(sum[i], dvec3(kFallbackNormal)));
    return out;
}

glm::vec4 orthonormalizeTangent(const glm::vec3& normal, const glm::vec4& tangent) {
    dvec3 nd = normalizedOr(dvec3(normal), dvec3(kFallbackNormal));
    dvec3 t(tangent);
    dvec3 ortho = t - nd * glm::dot(nd, t);
    dvec3 unit = finite3(ortho) ? normalizedOr(ortho, dvec3(0)) : dvec3(0);
    // A tangent almost parallel to the normal carries no usable direction.
    if (unit == dvec3(0) || glm::length(ortho) <= 1e-6 * glm::length(t)) unit = perpendicularTo(nd);
    float w = (std::isfinite(tangent.w) && tangent.w < 0.f) ? -1.f : 1.f;
    return glm::vec4(glm::vec3(unit), w);
}

std::vector<std::uint32_t> triangleListFromStrip(const std::vector<std::uint32_t>& strip) {
    std::vector<std::uint32_t> out;
    if (strip.size() < 3) return out;
    out.reserve((strip.size() - 2) * 3);
    for (std::size_t i = 0; i + 2 < strip.size(); ++i) {
        std::size_t odd = i % 2;
        out.push_back(strip[i]);
        out.push_back(strip[i + 1 + odd]);
        out.push_back(strip[i + 2 - odd]);
    }
    return out;
}

std::vector<std::uint32_t> triangleListFromFan(const std::vector<std::uint32_t>& fan) {
    std::vector<std::uint32_t> out;
    if (fan.size() < 3) return out;
    out.reserve((fan.size() - 2) * 3);
    for (std::size_t i = 0; i + 2 < fan.size(); ++i) {
        out.push_back(fan[i + 1]);
        out.push_back(fan[i + 2]);
        out.push_back(fan[0]);
    }
    return out;
}

void flipWinding(std::vector<std::uint32_t>& triangleIndices) {
    for (std::size_t t = 0; t + 2 < triangleIndices.size(); t += 3) std::swap(triangleIndices[t + 1], triangleIndices[t + 2]);
}

}  // namespace vpl
