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
// Skinned meshes are not moved (a skin, not its node, would place them; they
// stay at rest, warned by the loader), and neither are primitives whose node
// is singular at rest (scale 0: the baked shape is a point), which the loader
// names.
#include "pipeline/scene.h"

#include <vector>

namespace vpl {

// Per primitive, whether an animation channel targets its node or one of the
// node's ancestors (and it may move: not skinned, invertible at rest).
std::vector<bool> primitivesMoved(const Scene& scene);

// Every primitive's motion at `timeSec` (identity for those that do not move),
// or empty when no primitive moves.
std::vector<glm::mat4> primitiveMotion(const Scene& scene, float timeSec);

// The scene with each primitive i moved by motion[i] (positions and bounds by
// the matrix, normals by its inverse transpose, tangents by its linear part);
// scene.bounds is kept (sceneBoundsOverMotion covers every pose). An empty
// `motion` returns the scene as it is. Throws std::invalid_argument when
// `motion` is neither empty nor one matrix per primitive.
Scene posedScene(const Scene& scene, const std::vector<glm::mat4>& motion);

// The world bounds of the moving primitives over their animations: each one's
// rest bounds moved by its motion at every key time of every animation and at
// 8 steps between consecutive ones (at most 1024 times in all, spread over the
// animations' span), padded by 2% of each moved box's radius for the arcs of
// rotations between samples. Empty when nothing moves.
Bounds boundsOverMotion(const Scene& scene);

}  // namespace vpl
