#pragma once
// Pure mesh math for indexed triangle lists: vertex normals, tangent
// orthonormalisation and primitive-mode conversion (tangent frames:
// pipeline/mikktspace.h). No file format, no GL. Every function accepts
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
