#pragma once
// Pure mesh math for indexed triangle lists: vertex normals, tangent frames and
// primitive-mode conversion. No file format, no GL. Every function accepts
// degenerate triangles, out-of-range indices and non-finite data and still
// returns finite, unit-length results (never throws, never divides by zero).
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace vpl {

// Normal used where nothing better can be derived (isolated vertices, only
// degenerate triangles, non-finite input).
inline constexpr glm::vec3 kFallbackNormal{0.f, 0.f, 1.f};

// True when every component is finite.
bool isFinite(const glm::vec2& v);
bool isFinite(const glm::vec3& v);
bool isFinite(const glm::vec4& v);

// A unit vector perpendicular to `n` (any length, not necessarily unit). For a
// zero or non-finite `n` it returns +X.
glm::vec3 anyPerpendicular(const glm::vec3& n);

// Area-weighted smooth vertex normals: each triangle adds its unnormalised face
// normal (|cross| = twice its area), counter-clockwise winding facing out.
// Triangles with an index >= positions.size(), repeated indices, zero area or
// non-finite positions contribute nothing; vertices left without a
// contribution get kFallbackNormal. Result has positions.size() entries.
std::vector<glm::vec3> generateSmoothNormals(const std::vector<glm::vec3>& positions,
                                             const std::vector<std::uint32_t>& triangleIndices);

// Per-vertex tangents from UV derivatives (Lengyel): each triangle's dP/du is
// accumulated per vertex weighted by the triangle's area, then Gram-Schmidt
// orthogonalised against the vertex normal. w is the handedness in the glTF
// (MikkTSpace) convention: bitangent = cross(normal, tangent.xyz) * w points
// towards decreasing v, because glTF's UV origin is the image's top-left
// corner. Where the UVs are degenerate (zero UV area, missing or non-finite)
// the tangent is anyPerpendicular(normal) with w = +1. `uvs` may be empty (all
// degenerate); `normals` must be unit length where finite (non-finite or zero
// normals are replaced by kFallbackNormal for the frame). Result has
// positions.size() entries; xyz unit and perpendicular to the normal used.
std::vector<glm::vec4> generateTangents(const std::vector<glm::vec3>& positions,
                                        const std::vector<glm::vec3>& normals,
                                        const std::vector<glm::vec2>& uvs,
                                        const std::vector<std::uint32_t>& triangleIndices);

// Makes `tangent` unit and perpendicular to unit `normal` (Gram-Schmidt),
// falling back to anyPerpendicular(normal) when it is parallel, zero or
// non-finite; w becomes +1 or -1 (its sign, +1 for 0 or non-finite).
glm::vec4 orthonormalizeTangent(const glm::vec3& normal, const glm::vec4& tangent);

// glTF TRIANGLE_STRIP vertex sequence -> triangle list. Triangle i is
// (v[i], v[i+1+i%2], v[i+2-i%2]), so every triangle keeps the first one's
// winding. Fewer than 3 vertices give no triangles.
std::vector<std::uint32_t> triangleListFromStrip(const std::vector<std::uint32_t>& strip);

// glTF TRIANGLE_FAN vertex sequence -> triangle list: (v[i+1], v[i+2], v[0]).
std::vector<std::uint32_t> triangleListFromFan(const std::vector<std::uint32_t>& fan);

// Reverses the winding of every triangle in place (swaps its 2nd and 3rd
// index); a trailing partial triangle is left alone.
void flipWinding(std::vector<std::uint32_t>& triangleIndices);

}  // namespace vpl
