#pragma once
// Geometry that moves as the file says: glTF animations of translation,
// rotation and scale on the nodes that carry meshes (or on their ancestors)
// move those meshes rigidly. The loader bakes every primitive into world space
// at the rest pose (pipeline/scene.h); a primitive's motion at a time is the
// transform from that rest placement to its placement then,
//   worldFromNode(node, t) x inverse(worldFromNodeAtRest(node))  (pipeline/keyframes.h),
// the one pose both renderers apply: the GPU in its vertex shaders, the
// reference on a posed copy of the scene (posedScene). A scene without such
// animations has no motion at all, and renders as it always has.
//
// Skinned meshes are deformed instead (linear blend skinning: each vertex by
// the weighted sum of its joints' jointWorld x inverseBind, its node's own
// transform ignored, as glTF says), on the CPU, into the vertex buffers on the
// GPU and into the posed scene for the reference. Morph targets are added to a
// primitive's bind shape before its skin (if any) deforms it, with the weights
// a glTF animation's `weights` channel gives its node at that time, or its
// weights at rest. deformVertices, skinning and morphing in one, is the one
// deformation both renderers draw. Primitives whose node is
// singular at rest (scale 0: the baked shape is a point) are not moved; the
// loader names them.
#include "pipeline/scene.h"

#include <vector>

namespace vpl {

// Where the meshes are at one time (FrameSetup::pose): each primitive's rigid
// motion from the rest pose (empty when none moves), each skin's joint
// matrices, jointWorld x inverseBind (empty when the scene has no skin), and
// each primitive's morph weights (primitiveMorphWeights: empty when no
// animation drives weights).
struct GeometryPose {
    std::vector<glm::mat4> motion;
    std::vector<std::vector<glm::mat4>> skinning;
    std::vector<std::vector<float>> morphWeights;
    bool operator==(const GeometryPose&) const = default;
    bool empty() const { return motion.empty() && skinning.empty() && morphWeights.empty(); }
};

// The pose at `timeSec` (primitiveMotion, skinMatrices and primitiveMorphWeights).
GeometryPose geometryPose(const Scene& scene, float timeSec);

// Per primitive, the morph weights an animation's `weights` channel on its
// node gives it at `timeSec` (the last such channel of the last animation
// wins, as for the other paths), or no weights for a primitive none drives;
// empty when no primitive is driven.
std::vector<std::vector<float>> primitiveMorphWeights(const Scene& scene, float timeSec);

// Per primitive, whether a `weights` channel drives its morph targets.
std::vector<bool> primitivesMorphed(const Scene& scene);

// Every skin's joint matrices at `timeSec`, or at the rest pose (no animation) with `atRest`.
std::vector<std::vector<glm::mat4>> skinMatrices(const Scene& scene, float timeSec, bool atRest = false);

// Primitive p (p.deforms()) deformed: its bind shape plus its morph targets
// times `morphWeights` (empty: p.morphWeights, its weights at rest; a weight
// beyond the targets is ignored, a missing one is 0), then, for a skinned
// primitive, by its skin's `joints` matrices (normals and tangents by the
// blended matrix's linear part); normals and tangents are normalised. Joint
// weights are normalised by their sum; a vertex whose weights sum to 0 keeps
// its mesh-space place. Expects the primitive's arrays consistent (the loader
// checks them) and, when skinned, joint indices below joints.size().
void deformVertices(const Primitive& p, const std::vector<float>& morphWeights, const std::vector<glm::mat4>& joints,
                    std::vector<glm::vec3>& positions, std::vector<glm::vec3>& normals,
                    std::vector<glm::vec4>& tangents);

// Per primitive, whether an animation channel targets its node or one of the
// node's ancestors (and it may move: not skinned, invertible at rest).
std::vector<bool> primitivesMoved(const Scene& scene);

// Every primitive's motion at `timeSec` (identity for those that do not move),
// or empty when no primitive moves.
std::vector<glm::mat4> primitiveMotion(const Scene& scene, float timeSec);

// The scene in `pose`: each skinned or morphed primitive deformed
// (deformVertices) and each unskinned primitive i then moved by pose.motion[i]
// (positions and bounds by the matrix, normals by its inverse transpose,
// tangents by its linear part); scene.bounds is kept (boundsOverMotion covers
// every pose). An empty pose returns the scene as it is. Throws
// std::invalid_argument when pose.motion or pose.morphWeights is neither empty
// nor one entry per primitive, or pose.skinning neither empty nor one list per skin.
Scene posedScene(const Scene& scene, const GeometryPose& pose);

// The world bounds of the moving primitives over their animations: each one's
// rest bounds moved by its motion at every key time of every animation and at
// 8 steps between consecutive ones (at most 1024 times in all, spread over the
// animations' span), padded by 2% of each moved box's radius for the arcs of
// rotations between samples; and each skinned or morphed primitive's vertices
// deformed (and moved) at up to 64 of those times, padded likewise. Empty when
// nothing moves.
Bounds boundsOverMotion(const Scene& scene);

}  // namespace vpl
