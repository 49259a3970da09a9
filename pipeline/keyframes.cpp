#include "pipeline/keyframes.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/matrix_decompose.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace vpl {
namespace {

// Cubic Hermite basis on s in [0,1]; m0, m1 are tangents already scaled by the
// segment's duration.
template <class T>
T hermite(const T& p0, const T& m0, const T& p1, const T& m1, float s) {
    float s2 = s * s, s3 = s2 * s;
    float h00 = 2.f * s3 - 3.f * s2 + 1.f;
    float h10 = s3 - 2.f * s2 + s;
    float h01 = -2.f * s3 + 3.f * s2;
    float h11 = s3 - s2;
    return h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
}

// Where timeSec falls among n sorted key times. Returns -1 before the first key,
// n-1 at or after the last key, else the segment [i, i+1] with t[i] <= timeSec < t[i+1]
// (so t[i+1] > t[i] strictly: duplicate times never give a zero-length segment,
// and at a duplicated time the later key wins).
int findSegment(const std::vector<float>& times, std::size_t n, float timeSec) {
    if (timeSec < times[0]) return -1;
    if (timeSec >= times[n - 1]) return int(n) - 1;
    auto it = std::upper_bound(times.begin(), times.begin() + std::ptrdiff_t(n), timeSec);
    return int(it - times.begin()) - 1;
}

// Catmull-Rom tangent (value per second) at key i, with one-sided differences at
// the ends and across duplicated times (a jump is a break in the curve, so the
// tangent must not look across it).
template <class T>
T catmullRomTangent(const std::vector<float>& t, const std::vector<T>& p, std::size_t n, std::size_t i) {
    bool hasPrev = i > 0 && t[i - 1] < t[i];
    bool hasNext = i + 1 < n && t[i + 1] > t[i];
    if (hasPrev && hasNext) return (p[i + 1] - p[i - 1]) / (t[i + 1] - t[i - 1]);
    if (hasNext) return (p[i + 1] - p[i]) / (t[i + 1] - t[i]);
    if (hasPrev) return (p[i] - p[i - 1]) / (t[i] - t[i - 1]);
    return p[i] * 0.f;
}

// Shared evaluation of a keyed curve: `values` holds one value per key, or for
// CubicSpline in-tangent, value, out-tangent per key (glTF layout).
template <class T>
T evalCurve(Interpolation interp, const std::vector<float>& times, const std::vector<T>& values, float timeSec) {
    bool cubic = interp == Interpolation::CubicSpline && values.size() >= 3 * times.size();
    std::size_t n = std::min(times.size(), cubic ? values.size() / 3 : values.size());
    if (n == 0) return T(0.f);
    auto value = [&](std::size_t k) -> const T& { return cubic ? values[3 * k + 1] : values[k]; };
    if (!std::isfinite(timeSec)) timeSec = timeSec > 0 ? times[n - 1] : times[0];
    int seg = findSegment(times, n, timeSec);
    if (seg < 0) return value(0);
    std::size_t i = std::size_t(seg);
    if (i + 1 >= n) return value(n - 1);

    float t0 = times[i], t1 = times[i + 1];
    float dt = t1 - t0;  // > 0 by findSegment
    float s = std::clamp((timeSec - t0) / dt, 0.f, 1.f);
    switch (interp) {
        case Interpolation::Step: return value(i);
        case Interpolation::Linear: return value(i) * (1.f - s) + value(i + 1) * s;
        case Interpolation::CubicSpline:
            if (cubic) {
                // glTF: p(s) = h00 v_k + h10 dt b_k + h01 v_{k+1} + h11 dt a_{k+1}.
                return hermite(values[3 * i + 1], values[3 * i + 2] * dt, values[3 * (i + 1) + 1],
                               values[3 * (i + 1)] * dt, s);
            }
            [[fallthrough]];  // no tangents stored: use Catmull-Rom tangents instead
        case Interpolation::CatmullRom: {
            T m0 = catmullRomTangent(times, values, n, i) * dt;
            T m1 = catmullRomTangent(times, values, n, i + 1) * dt;
            return hermite(values[i], m0, values[i + 1], m1, s);
        }
    }
    return value(i);
}

glm::quat quatFromXyzw(const glm::vec4& v) {
    float len = glm::length(v);
    if (!(len > 1e-20f) || !std::isfinite(len)) return glm::quat(1.f, 0.f, 0.f, 0.f);
    glm::vec4 u = v / len;
    return glm::quat(u.w, u.x, u.y, u.z);
}

glm::vec4 xyzwFromQuat(const glm::quat& q) { return glm::vec4(q.x, q.y, q.z, q.w); }

// glTF reference slerp: shortest arc, falls back to lerp for nearly equal quaternions.
glm::quat slerpShortest(glm::quat a, glm::quat b, float s) {
    float d = glm::dot(a, b);
    if (d < 0.f) {
        b = -b;
        d = -d;
    }
    if (d > 0.9995f) return glm::normalize(a * (1.f - s) + b * s);
    float theta = std::acos(std::min(d, 1.f));
    float sinTheta = std::sin(theta);
    float wa = std::sin((1.f - s) * theta) / sinTheta;
    float wb = std::sin(s * theta) / sinTheta;
    return glm::normalize(a * wa + b * wb);
}

void checkNode(const Scene& scene, int node) {
    if (node < 0 || std::size_t(node) >= scene.nodes.size())
        throw std::out_of_range("worldFromNode: node " + std::to_string(node) + " not in [0, " +
                                std::to_string(scene.nodes.size()) + ")");
}

}  // namespace

std::vector<float> evalWeights(const AnimationSampler& sampler, float timeSec) {
    const std::size_t n = sampler.weightCount, keys = sampler.timesSec.size();
    std::vector<float> out(n, 0.f);
    const std::size_t perKey = sampler.interpolation == Interpolation::CubicSpline ? 3 : 1;
    if (n == 0 || keys == 0 || sampler.weights.size() != keys * perKey * n) return out;
    Track<float> track{sampler.interpolation, sampler.timesSec, std::vector<float>(keys * perKey)};
    for (std::size_t w = 0; w < n; ++w) {
        for (std::size_t k = 0; k < keys * perKey; ++k) track.values[k] = sampler.weights[k * n + w];
        out[w] = track.eval(timeSec);
    }
    return out;
}

glm::mat4 localFromNodeAt(const Scene& scene, int nodeIndex, float timeSec) {
    const Node& node = scene.nodes[std::size_t(nodeIndex)];
    glm::vec3 translation = node.translation, scale = node.scale;
    glm::quat rotation = node.rotation;
    bool animated = false;
    for (const Animation& anim : scene.animations) {
        for (const AnimationChannel& ch : anim.channels) {
            if (ch.node != nodeIndex || ch.sampler < 0 || std::size_t(ch.sampler) >= anim.samplers.size())
                continue;
            const AnimationSampler& sampler = anim.samplers[std::size_t(ch.sampler)];
            if (sampler.timesSec.empty() || sampler.values.empty()) continue;
            if (!animated && node.hasMatrix) {
                // glTF forbids animating matrix nodes; decompose so a sloppy file still animates.
                glm::vec3 skew;
                glm::vec4 perspective;
                glm::quat r;
                if (glm::decompose(node.matrix, scale, r, translation, skew, perspective)) rotation = r;
            }
            animated = true;
            glm::vec4 v = evalSampler(sampler, timeSec, ch.path == AnimationPath::Rotation);
            switch (ch.path) {
                case AnimationPath::Translation: translation = glm::vec3(v); break;
                case AnimationPath::Rotation: rotation = quatFromXyzw(v); break;
                case AnimationPath::Scale: scale = glm::vec3(v); break;
            }
        }
    }
    if (!animated) return localFromNodeRest(node);
    Node posed = node;
    posed.hasMatrix = false;
    posed.translation = translation;
    posed.rotation = rotation;
    posed.scale = scale;
    return localFromNodeRest(posed);
}

template <class T>
T Track<T>::eval(float timeSec) const {
    return evalCurve(interpolation, timesSec, values, timeSec);
}

template struct Track<float>;
template struct Track<glm::vec3>;
template struct Track<glm::vec4>;

glm::vec4 evalSampler(const AnimationSampler& sampler, float timeSec, bool isRotation) {
    const auto& times = sampler.timesSec;
    const auto& values = sampler.values;
    bool cubic = sampler.interpolation == Interpolation::CubicSpline && values.size() >= 3 * times.size();
    std::size_t n = std::min(times.size(), cubic ? values.size() / 3 : values.size());
    if (n == 0) return isRotation ? glm::vec4(0.f, 0.f, 0.f, 1.f) : glm::vec4(0.f);
    if (!isRotation) return evalCurve(sampler.interpolation, times, values, timeSec);

    if (sampler.interpolation == Interpolation::Linear) {
        float t = std::isfinite(timeSec) ? timeSec : (timeSec > 0 ? times[n - 1] : times[0]);
        int seg = findSegment(times, n, t);
        if (seg < 0) return xyzwFromQuat(quatFromXyzw(values[0]));
        std::size_t i = std::size_t(seg);
        if (i + 1 >= n) return xyzwFromQuat(quatFromXyzw(values[n - 1]));
        float s = std::clamp((t - times[i]) / (times[i + 1] - times[i]), 0.f, 1.f);
        return xyzwFromQuat(slerpShortest(quatFromXyzw(values[i]), quatFromXyzw(values[i + 1]), s));
    }
    // Step, CubicSpline (and Catmull-Rom): component-wise, then normalized.
    return xyzwFromQuat(quatFromXyzw(evalCurve(sampler.interpolation, times, values, timeSec)));
}

glm::mat4 localFromNodeRest(const Node& node) {
    if (node.hasMatrix) return node.matrix;
    glm::mat4 m = glm::translate(glm::mat4(1.f), node.translation);
    // A hand-built or corrupt node may carry a non-unit quaternion: mat4_cast
    // would then scale and shear. Normalise it; a zero one means no rotation.
    const float len = glm::length(node.rotation);
    if (len > 0.f && std::isfinite(len)) m = m * glm::mat4_cast(node.rotation / len);
    return glm::scale(m, node.scale);
}

glm::mat4 worldFromNodeAtRest(const Scene& scene, int node) {
    glm::mat4 world(1.f);
    std::size_t steps = 0;  // bounded: a hand-made Scene could hold a parent cycle
    for (int n = node; n >= 0 && std::size_t(n) < scene.nodes.size() && steps <= scene.nodes.size();
         n = scene.nodes[std::size_t(n)].parent, ++steps)
        world = localFromNodeRest(scene.nodes[std::size_t(n)]) * world;
    return world;
}

glm::mat4 worldFromNode(const Scene& scene, int node, float timeSec) {
    checkNode(scene, node);
    glm::mat4 world(1.f);
    // Walk up to the root; the step bound stops a malformed parent cycle.
    std::size_t steps = 0;
    for (int n = node; n >= 0 && steps <= scene.nodes.size(); n = scene.nodes[std::size_t(n)].parent, ++steps) {
        checkNode(scene, n);
        world = localFromNodeAt(scene, n, timeSec) * world;
    }
    return world;
}

}  // namespace vpl
