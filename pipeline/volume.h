#pragma once
// Participating media: a dense density grid placed in the world, the
// coefficients that turn density into extinction and scattering, and the
// Henyey-Greenstein phase function. Plain C++: io/ fills a Volume (from an
// OpenVDB fog grid or the config's generated box), reference/ and gpu/ render
// it with the functions below, so both back ends read the same medium.
//
// The rules, in the order the code follows them:
// 1. Grid space. A grid of nx x ny x nz voxels covers [0,nx] x [0,ny] x [0,nz];
//    voxel (i,j,k) is centred at (i+.5, j+.5, k+.5) and stored at
//    density[(k * ny + j) * nx + i]. worldFromGrid (affine, invertible) places
//    it in the world. Every density is finite and >= 0.
// 2. Lookup. density(p) is the trilinear interpolation of the voxel centres,
//    clamped to the edge voxels, for p inside the grid's box, and 0 outside it
//    (what a GL 3D texture with CLAMP_TO_EDGE and a box test returns). A
//    1x1x1 grid is a constant-density box.
// 3. Coefficients. One canonical form: sigmaS and sigmaA are the scattering
//    and absorption coefficients per unit density, in 1/scene unit; at p the
//    medium scatters sigmaS * density(p), absorbs sigmaA * density(p) and
//    extinguishes sigmaT() * density(p). The config's albedo + density scale
//    is converted on reading (coefficientsFromAlbedo). Grey media: one value
//    for all three colour channels.
// 4. Majorant. majorant() = sigmaT() * the largest voxel density >= the
//    extinction anywhere (trilinear never exceeds its corners).
// 5. Transmittance T(a, b) = exp(-integral of extinction along the segment):
//    exact (closed form) for a constant grid; otherwise the midpoint rule
//    over the part of the segment inside the box, with steps of at most
//    `stepVoxels` voxels (of the smallest voxel side in world units).
// 6. Phase. hgPhase(cosTheta, g) is the Henyey-Greenstein density per
//    steradian, cosTheta = dot(direction light travels before, after)
//    (1 = straight on, forward); it integrates to 1 over the sphere and is
//    1/(4 pi) for g = 0. g lies in (-1, 1).
//
// Failures: validate() throws std::invalid_argument for a Volume that breaks
// rule 1 or 3 (a bug in whatever built it; readers report bad input as
// InputError before that). The lookups never throw and return 0 / 1 for
// rays that miss.
#include <glm/glm.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace vpl {

struct Volume {
    std::string name;               // for messages: "FILE:GRID" or "box"
    int nx = 0, ny = 0, nz = 0;
    std::vector<float> density;     // nx*ny*nz voxels, rule 1's order
    glm::mat4 worldFromGrid{1.f};
    float sigmaS = 1.f, sigmaA = 0.f;  // per unit density, 1/scene unit
    float g = 0.f;                  // Henyey-Greenstein anisotropy, (-1, 1)

    float sigmaT() const { return sigmaS + sigmaA; }
    float maxDensity() const;
    float majorant() const { return sigmaT() * maxDensity(); }
    bool constant() const;          // every voxel holds the same value
    std::size_t voxelCount() const { return std::size_t(nx) * ny * nz; }
    // World-space axis-aligned bounds of the grid box's eight corners.
    void worldBounds(glm::vec3& lo, glm::vec3& hi) const;
    // The shortest world-space length of a voxel's three edges.
    float voxelSizeWorld() const;
    // Throws std::invalid_argument when a rule above does not hold.
    void validate() const;
};

// sigmaS = albedo * densityScale, sigmaA = (1 - albedo) * densityScale.
void coefficientsFromAlbedo(float albedo, float densityScale, float& sigmaS, float& sigmaA);

// Rule 2, at a world position.
float densityAt(const Volume& v, const glm::vec3& worldPos);
// Rule 2, at a grid-space position.
float densityAtGrid(const Volume& v, const glm::vec3& gridPos);

// The parameters [t0, t1] (world distances along `dir`, which need not be
// unit: t is in units of |dir|) where origin + t dir lies inside the grid's
// box, intersected with [tmin, tmax]. Returns false when that is empty.
bool clipToVolume(const Volume& v, const glm::vec3& origin, const glm::vec3& dir, float tmin, float tmax,
                  float& t0, float& t1);

// Rule 5: transmittance along origin + t dir, t in [tmin, tmax], dir unit.
float transmittance(const Volume& v, const glm::vec3& origin, const glm::vec3& dir, float tmin, float tmax,
                    float stepVoxels = 0.5f);
// The product over every volume (media overlap by adding extinction).
float transmittance(const std::vector<Volume>& volumes, const glm::vec3& origin, const glm::vec3& dir, float tmin,
                    float tmax, float stepVoxels = 0.5f);

// Rule 6.
float hgPhase(float cosTheta, float g);

// A constant-density box: a 1x1x1 grid whose box is [boxMin, boxMax] (each
// boxMax component > boxMin's) under worldFromBox (identity: axis-aligned).
Volume makeBoxVolume(const glm::vec3& boxMin, const glm::vec3& boxMax, float density,
                     const glm::mat4& worldFromBox = glm::mat4(1.f));

}  // namespace vpl
