#pragma once
// Triangle meshes built from a few parameters (boxes, rooms, quads, surfaces of
// revolution) for the project's own generated scenes. Pure math on GLM: no file
// format here; io/formats/glb_writer turns a MeshData into glTF.
//
// Every generator returns unit normals on the side a surface is meant to be
// seen from, and counter-clockwise triangles when seen from that side, i.e.
// cross(b - a, c - a) points along the stored normals (glTF's front face).
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace vpl {

// Indexed triangle list. positions, normals and uvs have the same length;
// indices.size() is a multiple of 3 and every index is < positions.size().
struct MeshData {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec2> uvs;
    std::vector<std::uint32_t> indices;

    std::size_t vertexCount() const { return positions.size(); }
    std::size_t triangleCount() const { return indices.size() / 3; }
};

// Which side of a box its faces look at: Outward for a solid, Inward for a
// room seen from inside.
enum class Facing { Outward, Inward };

// The six faces of an axis-aligned box, named by the axis direction of their
// outward normal.
enum class BoxFace { NegX, PosX, NegY, PosY, NegZ, PosZ };

// A rectangle with corners corner, corner+edgeU, corner+edgeU+edgeV,
// corner+edgeV, split into subdivU x subdivV cells (each >= 1). Its normal is
// normalize(cross(edgeU, edgeV)); uv runs 0..1 along edgeU and edgeV.
// edgeU and edgeV must not be parallel (a degenerate quad has no normal).
MeshData makeQuad(const glm::vec3& corner, const glm::vec3& edgeU, const glm::vec3& edgeV,
                  int subdivU = 1, int subdivV = 1);

// One face of the box [boxMin, boxMax] (4 vertices, 2 triangles). With
// Facing::Inward the face's normal points into the box (a room's wall).
MeshData makeBoxFace(const glm::vec3& boxMin, const glm::vec3& boxMax, BoxFace face,
                     Facing facing = Facing::Outward);

// All six faces of the box [boxMin, boxMax]: 24 vertices (flat normals per
// face), 12 triangles. Closed: every edge, compared by position, is shared by
// exactly two triangles.
MeshData makeBox(const glm::vec3& boxMin, const glm::vec3& boxMax,
                 Facing facing = Facing::Outward);

struct LatheOptions {
    int segments = 48;          // divisions around the axis (>= 3)
    bool capStart = true;       // close profile.front() with a flat disk (when its radius > 0)
    bool capEnd = false;        // close profile.back() with a flat disk (when its radius > 0)
    // Profile vertices where adjacent segments' normals differ by more than
    // this get two rings (a hard edge); smaller turns are shaded smooth.
    float creaseAngleRad = 1.0f;
};

// Surface of revolution around the +Y axis. profile[i] = (radius, height), in
// metres, radius >= 0, consecutive points distinct. The surface's outward side
// is to the right of the profile's direction in the (radius, height) plane:
// normal = (dHeight, -dRadius), so a profile that climbs upward at a positive
// radius faces away from the axis; walk the outside up and the inside down to
// make a hollow vessel. A profile point with radius 0 becomes a pole (a fan of
// triangles, no degenerate ones). The start cap always faces -Y and the end
// cap +Y: that is the orientation that agrees with the side's winding along the
// ring, so a climbing profile gives a solid (bottom cap down, top cap up) and a
// descending one an inside-out solid. Rings carry a seam: u = 0 and u = 1 are separate
// vertices at the same positions; v is the arc length along the profile
// normalised to 0..1.
//
// A profile that starts and ends on the axis, or is capped at its open ends,
// gives a closed surface (every edge shared by two triangles when compared by
// position). Throws std::invalid_argument for fewer than 2 points, segments < 3,
// a negative radius or repeated consecutive points (caller bugs).
MeshData makeLathe(const std::vector<glm::vec2>& profile, const LatheOptions& options = {});

// Profile (radius, height) of a hollow amphora-like vase 0.5 m tall and 0.3 m
// across the belly, base on y = 0: foot, stem, belly, shoulder, neck and a
// flared lip on the outside, then the inside walked back down (about 1 cm
// wall) to an inner floor that ends on the axis. Lathed with capStart it is a
// closed solid shell; used by the generated scenes.
std::vector<glm::vec2> amphoraProfile();

// Appends src to dst (indices offset by dst's vertex count).
void appendMesh(MeshData& dst, const MeshData& src);

// Applies worldFromLocal to positions and its inverse transpose to normals
// (renormalised). A mirroring transform (negative determinant) also flips the
// triangle winding so that it keeps agreeing with the normals.
void transformMesh(MeshData& mesh, const glm::mat4& worldFromLocal);

}  // namespace vpl
