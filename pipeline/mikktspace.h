#pragma once
// MikkTSpace tangents (Morten Mikkelsen, "Simulation of wrinkled surfaces
// revisited", 2008): the tangent frame Blender, xNormal, Substance and glTF's
// own tools bake normal maps in, and the one glTF asks a client to compute for
// a primitive without TANGENT. This is the algorithm of the reference
// implementation (mikktspace.c, genTangSpaceDefault: angular threshold 180
// degrees), written anew for indexed triangle lists:
//   - vertices with identical position, normal and UV are one vertex;
//   - triangles with two equal positions are degenerate and take the frame of
//     a good triangle's corner at the same vertex;
//   - each good triangle gets its UV derivatives (dP/du, dP/dv, normalised,
//     signed by its UV orientation); one whose UV area or derivatives are zero
//     joins whichever group reaches it first;
//   - around each vertex, the triangles connected through shared edges with
//     the same UV orientation form a group, whose frame is the sum of its
//     triangles' derivatives projected onto the vertex normal, weighted by the
//     triangle's angle at the vertex.
// The handedness follows glTF (bitangent = cross(normal, tangent.xyz) * w
// points towards decreasing v, glTF's UV origin being the image's top-left
// corner): the reference's sign negated, as three.js negates it for glTF.
// A vertex whose corners fall in groups with different frames (a mirrored UV
// seam whose vertices the file shares) is split: one vertex per frame.
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace vpl {

struct MikkTSpaceResult {
    // One per output vertex: xyz unit and perpendicular to the vertex normal
    // (a corner no group reaches gets the reference's default, +X, made
    // perpendicular), w = +1 or -1.
    std::vector<glm::vec4> tangents;
    // Per output vertex, the input vertex whose attributes it copies: the
    // input vertices first (sourceVertex[i] == i), then the splits.
    std::vector<std::uint32_t> sourceVertex;
    // The triangle list over the output vertices (the input's, with the corners
    // of split vertices moved to their copies).
    std::vector<std::uint32_t> indices;
};

// MikkTSpace over `triangleIndices` (a triangle list into positions, normals
// and uvs, which have one entry per vertex; normals unit length). Indices out
// of range are left out of the computation and kept as they are.
MikkTSpaceResult mikkTSpaceTangents(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                    const std::vector<glm::vec2>& uvs,
                                    const std::vector<std::uint32_t>& triangleIndices);

}  // namespace vpl
