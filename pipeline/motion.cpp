#include "pipeline/motion.h"

#include "pipeline/keyframes.h"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vpl {

namespace {

bool invertible(const glm::mat4& m) {
    const float det = glm::determinant(glm::mat3(m));
    return std::abs(det) > 0.f && std::isfinite(det);
}

// Nodes an animation channel targets, and their descendants.
std::vector<bool> nodesMoved(const Scene& scene) {
    std::vector<bool> moved(scene.nodes.size(), false);
    std::vector<int> stack;
    for (const auto& a : scene.animations)
        for (const auto& c : a.channels)
            if (c.node >= 0 && std::size_t(c.node) < scene.nodes.size()) stack.push_back(c.node);
    while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        if (moved[std::size_t(n)]) continue;
        moved[std::size_t(n)] = true;
        for (int c : scene.nodes[std::size_t(n)].children)
            if (c >= 0 && std::size_t(c) < scene.nodes.size()) stack.push_back(c);
    }
    return moved;
}

}  // namespace

std::vector<bool> primitivesMoved(const Scene& scene) {
    std::vector<bool> out(scene.primitives.size(), false);
    if (scene.animations.empty()) return out;
    const std::vector<bool> nodes = nodesMoved(scene);
    for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
        const int n = scene.primitives[i].node;
        if (n < 0 || std::size_t(n) >= nodes.size() || !nodes[std::size_t(n)]) continue;
        if (scene.nodes[std::size_t(n)].skin >= 0) continue;
        out[i] = invertible(worldFromNodeAtRest(scene, n));
    }
    return out;
}

namespace {

// Every node's world transform at `timeSec` (animated: targets of a channel
// evaluated once each) or at rest; parents before children by memoised walk.
std::vector<glm::mat4> nodeWorlds(const Scene& scene, const std::vector<bool>& targets, bool atRest, float timeSec) {
    const std::size_t n = scene.nodes.size();
    std::vector<glm::mat4> world(n);
    std::vector<char> done(n, 0);
    std::vector<int> chain;
    for (std::size_t i = 0; i < n; ++i) {
        if (done[i]) continue;
        chain.clear();
        for (int k = int(i); k >= 0 && std::size_t(k) < n && !done[std::size_t(k)] && chain.size() <= n;
             k = scene.nodes[std::size_t(k)].parent)
            chain.push_back(k);
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            const int k = *it, parent = scene.nodes[std::size_t(k)].parent;
            const glm::mat4 local = !atRest && targets[std::size_t(k)] ? localFromNodeAt(scene, k, timeSec)
                                                                       : localFromNodeRest(scene.nodes[std::size_t(k)]);
            const bool hasParent = parent >= 0 && std::size_t(parent) < n && done[std::size_t(parent)];
            world[std::size_t(k)] = hasParent ? world[std::size_t(parent)] * local : local;
            done[std::size_t(k)] = 1;
        }
    }
    return world;
}

std::vector<bool> channelTargets(const Scene& scene) {
    std::vector<bool> out(scene.nodes.size(), false);
    for (const auto& a : scene.animations)
        for (const auto& c : a.channels)
            if (c.node >= 0 && std::size_t(c.node) < out.size()) out[std::size_t(c.node)] = true;
    return out;
}

// primitiveMotion with the moved primitives and the rest worlds already known.
std::vector<glm::mat4> motionAt(const Scene& scene, const std::vector<bool>& moved, const std::vector<bool>& targets,
                                const std::vector<glm::mat4>& restFromWorld, float timeSec) {
    const std::vector<glm::mat4> now = nodeWorlds(scene, targets, false, timeSec);
    std::vector<glm::mat4> out(scene.primitives.size(), glm::mat4(1.f));
    for (std::size_t i = 0; i < scene.primitives.size(); ++i)
        if (moved[i]) {
            const std::size_t node = std::size_t(scene.primitives[i].node);
            out[i] = now[node] * restFromWorld[node];
        }
    return out;
}

std::vector<glm::mat4> restFromWorldOf(const Scene& scene, const std::vector<bool>& targets) {
    std::vector<glm::mat4> rest = nodeWorlds(scene, targets, true, 0.f);
    for (auto& m : rest) m = invertible(m) ? glm::inverse(m) : glm::mat4(1.f);
    return rest;
}

}  // namespace

std::vector<glm::mat4> primitiveMotion(const Scene& scene, float timeSec) {
    const std::vector<bool> moved = primitivesMoved(scene);
    if (std::find(moved.begin(), moved.end(), true) == moved.end()) return {};
    const std::vector<bool> targets = channelTargets(scene);
    return motionAt(scene, moved, targets, restFromWorldOf(scene, targets), timeSec);
}

std::vector<std::vector<glm::mat4>> skinMatrices(const Scene& scene, float timeSec, bool atRest) {
    std::vector<std::vector<glm::mat4>> out;
    if (scene.skins.empty()) return out;
    const std::vector<glm::mat4> world = nodeWorlds(scene, channelTargets(scene), atRest, timeSec);
    for (const Skin& skin : scene.skins) {
        std::vector<glm::mat4> m(skin.joints.size(), glm::mat4(1.f));
        for (std::size_t j = 0; j < skin.joints.size(); ++j) {
            const int node = skin.joints[j];
            if (node >= 0 && std::size_t(node) < world.size())
                m[j] = world[std::size_t(node)] * (j < skin.inverseBind.size() ? skin.inverseBind[j] : glm::mat4(1.f));
        }
        out.push_back(std::move(m));
    }
    return out;
}

GeometryPose geometryPose(const Scene& scene, float timeSec) {
    GeometryPose pose;
    pose.motion = primitiveMotion(scene, timeSec);
    pose.skinning = skinMatrices(scene, timeSec);
    pose.morphWeights = primitiveMorphWeights(scene, timeSec);
    return pose;
}

namespace {

// Per node, the weights its `weights` channels give it at `timeSec` (empty where none does).
std::vector<std::vector<float>> nodeMorphWeights(const Scene& scene, float timeSec) {
    std::vector<std::vector<float>> out;
    for (const Animation& a : scene.animations)
        for (const MorphChannel& c : a.morphChannels) {
            if (c.node < 0 || std::size_t(c.node) >= scene.nodes.size() || c.sampler < 0 ||
                std::size_t(c.sampler) >= a.samplers.size())
                continue;
            if (out.empty()) out.resize(scene.nodes.size());
            out[std::size_t(c.node)] = evalWeights(a.samplers[std::size_t(c.sampler)], timeSec);
        }
    return out;
}

}  // namespace

std::vector<std::vector<float>> primitiveMorphWeights(const Scene& scene, float timeSec) {
    const std::vector<std::vector<float>> nodes = nodeMorphWeights(scene, timeSec);
    std::vector<std::vector<float>> out;
    for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
        const Primitive& p = scene.primitives[i];
        if (p.morphTargets.empty() || p.node < 0 || std::size_t(p.node) >= nodes.size() ||
            nodes[std::size_t(p.node)].empty())
            continue;
        if (out.empty()) out.resize(scene.primitives.size());
        out[i] = nodes[std::size_t(p.node)];
    }
    return out;
}

std::vector<bool> primitivesMorphed(const Scene& scene) {
    std::vector<bool> out(scene.primitives.size(), false);
    const std::vector<std::vector<float>> weights = primitiveMorphWeights(scene, 0.f);
    for (std::size_t i = 0; i < weights.size(); ++i) out[i] = !weights[i].empty();
    return out;
}

void deformVertices(const Primitive& p, const std::vector<float>& morphWeights, const std::vector<glm::mat4>& joints,
                    std::vector<glm::vec3>& positions, std::vector<glm::vec3>& normals,
                    std::vector<glm::vec4>& tangents) {
    const std::size_t n = p.bindPositions.size(), k = std::size_t(p.influences);
    positions = p.bindPositions;
    normals = p.bindNormals;
    tangents = p.bindTangents;
    // Morph targets first (glTF: the skin deforms the morphed mesh).
    const std::vector<float>& weights = morphWeights.empty() ? p.morphWeights : morphWeights;
    for (std::size_t t = 0; t < p.morphTargets.size() && t < weights.size(); ++t) {
        const float w = weights[t];
        if (w == 0.f || !std::isfinite(w)) continue;
        const MorphTarget& target = p.morphTargets[t];
        for (std::size_t v = 0; v < target.positions.size() && v < n; ++v) positions[v] += w * target.positions[v];
        for (std::size_t v = 0; v < target.normals.size() && v < normals.size(); ++v) normals[v] += w * target.normals[v];
        for (std::size_t v = 0; v < target.tangents.size() && v < tangents.size(); ++v)
            tangents[v] += glm::vec4(w * target.tangents[v], 0.f);
    }
    const bool skinned = p.skin >= 0 && !joints.empty();
    for (std::size_t v = 0; v < n; ++v) {
        glm::mat3 linear(1.f);
        if (skinned) {
            glm::mat4 m(0.f);
            float sum = 0.f;
            for (std::size_t i = 0; i < k; ++i) {
                const float w = p.jointWeights[v * k + i];
                const std::size_t j = p.jointIndices[v * k + i];
                if (w == 0.f || j >= joints.size()) continue;
                m += joints[j] * w;
                sum += w;
            }
            if (sum > 0.f) m /= sum;
            else m = glm::mat4(1.f);
            positions[v] = glm::vec3(m * glm::vec4(positions[v], 1.f));
            linear = glm::mat3(m);
        }
        if (v < normals.size()) {
            const glm::vec3 d = linear * normals[v];
            const float len = glm::length(d);
            normals[v] = len > 0.f && std::isfinite(len) ? d / len : p.bindNormals[v];
        }
        if (v < tangents.size()) {
            const glm::vec3 d = linear * glm::vec3(tangents[v]);
            const float len = glm::length(d);
            tangents[v] = len > 0.f && std::isfinite(len) ? glm::vec4(d / len, p.bindTangents[v].w) : p.bindTangents[v];
        }
    }
}

Scene posedScene(const Scene& scene, const GeometryPose& pose) {
    if (pose.empty()) return scene;
    const std::vector<glm::mat4>& motion = pose.motion;
    if (!motion.empty() && motion.size() != scene.primitives.size())
        throw std::invalid_argument("posedScene: " + std::to_string(motion.size()) + " motions for " +
                                    std::to_string(scene.primitives.size()) + " primitives");
    if (!pose.skinning.empty() && pose.skinning.size() != scene.skins.size())
        throw std::invalid_argument("posedScene: " + std::to_string(pose.skinning.size()) + " skins posed, the scene has " +
                                    std::to_string(scene.skins.size()));
    if (!pose.morphWeights.empty() && pose.morphWeights.size() != scene.primitives.size())
        throw std::invalid_argument("posedScene: " + std::to_string(pose.morphWeights.size()) +
                                    " primitives' morph weights for " + std::to_string(scene.primitives.size()) +
                                    " primitives");
    Scene out = scene;
    for (std::size_t i = 0; i < out.primitives.size(); ++i) {
        Primitive& p = out.primitives[i];
        const bool skinned = p.skin >= 0 && std::size_t(p.skin) < pose.skinning.size();
        const bool morphed = i < pose.morphWeights.size() && !pose.morphWeights[i].empty();
        if (skinned || morphed) {
            deformVertices(p, morphed ? pose.morphWeights[i] : std::vector<float>{},
                           skinned ? pose.skinning[std::size_t(p.skin)] : std::vector<glm::mat4>{}, p.positions,
                           p.normals, p.tangents);
            p.bounds = Bounds();
            for (const auto& v : p.positions) p.bounds.extend(v);
            if (p.skin >= 0) continue;  // a skin places its mesh; no node motion on top
        }
        if (motion.empty() || motion[i] == glm::mat4(1.f)) continue;
        const glm::mat4& m = motion[i];
        const glm::mat3 linear(m);
        const glm::mat3 normal = glm::inverseTranspose(linear);
        p.bounds = Bounds();
        for (auto& v : p.positions) {
            v = glm::vec3(m * glm::vec4(v, 1.f));
            p.bounds.extend(v);
        }
        for (auto& n : p.normals) {
            const glm::vec3 t = normal * n;
            const float len = glm::length(t);
            if (len > 0.f && std::isfinite(len)) n = t / len;
        }
        for (auto& t : p.tangents) {
            const glm::vec3 d = linear * glm::vec3(t);
            const float len = glm::length(d);
            if (len > 0.f && std::isfinite(len)) t = glm::vec4(d / len, t.w);
        }
    }
    return out;
}

Bounds boundsOverMotion(const Scene& scene) {
    Bounds out;
    // A pose's box, padded by 2% of its radius for what moves between the sampled times.
    const auto extendPadded = [&out](Bounds box) {
        if (box.empty()) return;
        const glm::vec3 pad(0.02f * box.radius());
        box.extend(box.min - pad);
        box.extend(box.max + pad);
        out.extend(box);
    };
    const std::vector<bool> moved = primitivesMoved(scene), morphed = primitivesMorphed(scene);
    // The primitives whose shape changes: skinned, or morphed by an animation.
    std::vector<std::size_t> deformed;
    for (std::size_t i = 0; i < scene.primitives.size(); ++i)
        if (scene.primitives[i].skin >= 0 || morphed[i]) deformed.push_back(i);
    if (deformed.empty() && std::find(moved.begin(), moved.end(), true) == moved.end()) return out;
    std::vector<float> keys;
    for (const auto& a : scene.animations)
        for (const auto& s : a.samplers)
            for (float t : s.timesSec)
                if (std::isfinite(t)) keys.push_back(t);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    constexpr std::size_t kMaxTimes = 1024;
    constexpr int kSteps = 8;
    std::vector<float> times;
    if (keys.empty()) times.push_back(0.f);
    else if (keys.size() * kSteps > kMaxTimes) {
        for (std::size_t k = 0; k < kMaxTimes; ++k)
            times.push_back(keys.front() + (keys.back() - keys.front()) * float(k) / float(kMaxTimes - 1));
    } else {
        for (std::size_t k = 0; k + 1 < keys.size(); ++k)
            for (int s = 0; s < kSteps; ++s) times.push_back(keys[k] + (keys[k + 1] - keys[k]) * float(s) / kSteps);
        times.push_back(keys.back());
    }
    const std::vector<bool> targets = channelTargets(scene);
    const std::vector<glm::mat4> restFromWorld = restFromWorldOf(scene, targets);
    const bool anyMoved = std::find(moved.begin(), moved.end(), true) != moved.end();
    if (!deformed.empty()) {
        // Their shapes without normals and tangents: the bounds need positions only.
        std::vector<Primitive> shapes;
        for (std::size_t i : deformed) {
            const Primitive& p = scene.primitives[i];
            Primitive& shape = shapes.emplace_back();
            shape.skin = p.skin;
            shape.bindPositions = p.bindPositions;
            shape.influences = p.influences;
            shape.jointIndices = p.jointIndices;
            shape.jointWeights = p.jointWeights;
            for (const MorphTarget& t : p.morphTargets) shape.morphTargets.push_back(MorphTarget{t.positions, {}, {}});
            shape.morphWeights = p.morphWeights;
        }
        constexpr std::size_t kDeformedTimes = 64;
        const std::size_t stride = std::max<std::size_t>(1, (times.size() + kDeformedTimes - 1) / kDeformedTimes);
        std::vector<glm::vec3> positions, normals;
        std::vector<glm::vec4> tangents;
        for (std::size_t k = 0; k < times.size(); k += stride) {
            // The pose's parts (geometryPose's), with what does not change over time computed once above.
            const auto skinning = skinMatrices(scene, times[k]);
            const auto weights = primitiveMorphWeights(scene, times[k]);
            const std::vector<glm::mat4> motion =
                anyMoved ? motionAt(scene, moved, targets, restFromWorld, times[k]) : std::vector<glm::mat4>{};
            for (std::size_t d = 0; d < deformed.size(); ++d) {
                const std::size_t i = deformed[d];
                const Primitive& shape = shapes[d];
                if (shape.skin >= 0 && std::size_t(shape.skin) >= skinning.size()) continue;
                deformVertices(shape, i < weights.size() ? weights[i] : std::vector<float>{},
                               shape.skin >= 0 ? skinning[std::size_t(shape.skin)] : std::vector<glm::mat4>{},
                               positions, normals, tangents);
                const glm::mat4 m = shape.skin < 0 && i < motion.size() ? motion[i] : glm::mat4(1.f);
                Bounds box;
                for (const auto& v : positions) {
                    const glm::vec3 w(m * glm::vec4(v, 1.f));
                    if (std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z)) box.extend(w);
                }
                extendPadded(box);
            }
        }
    }
    for (float t : anyMoved ? times : std::vector<float>{}) {
        const std::vector<glm::mat4> motion = motionAt(scene, moved, targets, restFromWorld, t);
        for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
            const Bounds& b = scene.primitives[i].bounds;
            if (!moved[i] || morphed[i] || b.empty()) continue;  // morphed: bounded with the deformed above
            Bounds box;
            for (int c = 0; c < 8; ++c) {
                const glm::vec3 corner(c & 1 ? b.max.x : b.min.x, c & 2 ? b.max.y : b.min.y, c & 4 ? b.max.z : b.min.z);
                const glm::vec3 w(motion[i] * glm::vec4(corner, 1.f));
                if (std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z)) box.extend(w);
            }
            extendPadded(box);
        }
    }
    return out;
}

}  // namespace vpl
