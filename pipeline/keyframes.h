#pragma once
// Keyframed tracks: exact at keys, continuous, clamped outside the keyed range.
#include "pipeline/scene.h"

#include <vector>

namespace vpl {

// One property over time. Keys must be sorted by time (duplicates allowed: the
// later key wins from that time on, which makes a jump). Step, Linear and
// CatmullRom take one value per key; CatmullRom is the time-aware cardinal form
// with tangents (p[i+1]-p[i-1])/(t[i+1]-t[i-1]), one-sided at the ends and next
// to a jump. CubicSpline takes glTF triplets (in-tangent, value, out-tangent)
// per key, tangents per second; with only one value per key it falls back to
// CatmullRom. Non-finite times clamp to the nearer end.
template <class T>
struct Track {
    Interpolation interpolation = Interpolation::Linear;
    std::vector<float> timesSec;
    std::vector<T> values;

    bool empty() const { return timesSec.empty(); }
    // Value at timeSec. Requires !empty().
    T eval(float timeSec) const;
};

extern template struct Track<float>;
extern template struct Track<glm::vec3>;
extern template struct Track<glm::vec4>;  // component-wise; used for glTF samplers

// Evaluates a glTF animation sampler at timeSec (clamped). Rotations use
// normalized slerp / normalized cubic spline as the glTF spec says.
glm::vec4 evalSampler(const AnimationSampler& sampler, float timeSec, bool isRotation);

// Evaluates a morph-weights sampler (AnimationSampler::weights) at timeSec
// (clamped): weightCount weights, each interpolated as a scalar track. A
// sampler whose weights do not fill its keys gives weightCount zeros.
std::vector<float> evalWeights(const AnimationSampler& sampler, float timeSec);

// Local transform of a node at timeSec: its TRS with every animation's channels
// that target it applied (its rest transform when none does).
glm::mat4 localFromNodeAt(const Scene& scene, int node, float timeSec);

// World transform of a node at timeSec, with every animation's channels applied
// to the node and its ancestors (animations drive lights, cameras and the meshes
// of pipeline/motion.h).
glm::mat4 worldFromNode(const Scene& scene, int node, float timeSec);

// Local transform of a node from its TRS or matrix, ignoring animation.
glm::mat4 localFromNodeRest(const Node& node);

// World transform of a node at the rest pose (its and its ancestors' TRS or matrix, no animation).
glm::mat4 worldFromNodeAtRest(const Scene& scene, int node);

}  // namespace vpl
