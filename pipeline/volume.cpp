#include "pipeline/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vpl {

namespace {

constexpr float kPi = 3.14159265358979f;

bool finiteMatrix(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

}  // namespace

float Volume::maxDensity() const {
    float m = 0.f;
    for (float d : density) m = std::max(m, d);
    return m;
}

bool Volume::constant() const {
    if (density.empty()) return true;
    for (float d : density)
        if (d != density[0]) return false;
    return true;
}

void Volume::worldBounds(glm::vec3& lo, glm::vec3& hi) const {
    lo = glm::vec3(std::numeric_limits<float>::max());
    hi = glm::vec3(-std::numeric_limits<float>::max());
    for (int c = 0; c < 8; ++c) {
        const glm::vec3 corner(c & 1 ? float(nx) : 0.f, c & 2 ? float(ny) : 0.f, c & 4 ? float(nz) : 0.f);
        const glm::vec3 w(worldFromGrid * glm::vec4(corner, 1.f));
        lo = glm::min(lo, w);
        hi = glm::max(hi, w);
    }
}

float Volume::voxelSizeWorld() const {
    const glm::mat3 m(worldFromGrid);
    return std::min({glm::length(m[0]), glm::length(m[1]), glm::length(m[2])});
}

void Volume::validate() const {
    auto bad = [&](const std::string& what) { throw std::invalid_argument("volume '" + name + "': " + what); };
    if (nx < 1 || ny < 1 || nz < 1)
        bad("grid " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) + " has no voxels");
    if (density.size() != voxelCount())
        bad(std::to_string(density.size()) + " densities for " + std::to_string(voxelCount()) + " voxels");
    for (float d : density)
        if (!std::isfinite(d) || d < 0.f) bad("density " + std::to_string(d) + " is not finite and >= 0");
    if (!finiteMatrix(worldFromGrid)) bad("worldFromGrid is not finite");
    const float det = glm::determinant(glm::mat3(worldFromGrid));
    if (!std::isfinite(det) || det == 0.f) bad("worldFromGrid is not invertible");
    if (!std::isfinite(sigmaS) || sigmaS < 0.f || !std::isfinite(sigmaA) || sigmaA < 0.f)
        bad("sigmaS " + std::to_string(sigmaS) + ", sigmaA " + std::to_string(sigmaA) + " must be finite and >= 0");
    if (!(g > -1.f && g < 1.f)) bad("anisotropy g " + std::to_string(g) + " is not in (-1, 1)");
}

void coefficientsFromAlbedo(float albedo, float densityScale, float& sigmaS, float& sigmaA) {
    sigmaS = albedo * densityScale;
    sigmaA = (1.f - albedo) * densityScale;
}

float densityAtGrid(const Volume& v, const glm::vec3& p) {
    if (!(p.x >= 0.f && p.y >= 0.f && p.z >= 0.f && p.x <= float(v.nx) && p.y <= float(v.ny) && p.z <= float(v.nz)))
        return 0.f;
    if (v.density.size() != v.voxelCount() || v.density.empty()) return 0.f;
    int i0[3], i1[3];
    float f[3];
    const int n[3] = {v.nx, v.ny, v.nz};
    for (int a = 0; a < 3; ++a) {
        const float x = p[a] - 0.5f;
        const float fl = std::floor(x);
        f[a] = x - fl;
        const int i = int(fl);
        i0[a] = std::clamp(i, 0, n[a] - 1);
        i1[a] = std::clamp(i + 1, 0, n[a] - 1);
    }
    auto at = [&](int x, int y, int z) { return v.density[(std::size_t(z) * v.ny + y) * v.nx + x]; };
    const float c00 = at(i0[0], i0[1], i0[2]) + (at(i1[0], i0[1], i0[2]) - at(i0[0], i0[1], i0[2])) * f[0];
    const float c10 = at(i0[0], i1[1], i0[2]) + (at(i1[0], i1[1], i0[2]) - at(i0[0], i1[1], i0[2])) * f[0];
    const float c01 = at(i0[0], i0[1], i1[2]) + (at(i1[0], i0[1], i1[2]) - at(i0[0], i0[1], i1[2])) * f[0];
    const float c11 = at(i0[0], i1[1], i1[2]) + (at(i1[0], i1[1], i1[2]) - at(i0[0], i1[1], i1[2])) * f[0];
    const float c0 = c00 + (c10 - c00) * f[1];
    const float c1 = c01 + (c11 - c01) * f[1];
    return c0 + (c1 - c0) * f[2];
}

float densityAt(const Volume& v, const glm::vec3& worldPos) {
    const glm::vec3 p(glm::inverse(v.worldFromGrid) * glm::vec4(worldPos, 1.f));
    return densityAtGrid(v, p);
}

bool clipToVolume(const Volume& v, const glm::vec3& origin, const glm::vec3& dir, float tmin, float tmax, float& t0,
                  float& t1) {
    const glm::mat4 gridFromWorld = glm::inverse(v.worldFromGrid);
    const glm::vec3 o(gridFromWorld * glm::vec4(origin, 1.f));
    const glm::vec3 d(glm::mat3(gridFromWorld) * dir);
    const float n[3] = {float(v.nx), float(v.ny), float(v.nz)};
    t0 = tmin;
    t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.f) {
            if (o[a] < 0.f || o[a] > n[a]) return false;
            continue;
        }
        float ta = (0.f - o[a]) / d[a], tb = (n[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t0 < t1 && std::isfinite(t0) && std::isfinite(t1);
}

float transmittance(const Volume& v, const glm::vec3& origin, const glm::vec3& dir, float tmin, float tmax,
                    float stepVoxels) {
    float t0, t1;
    if (v.sigmaT() <= 0.f || !clipToVolume(v, origin, dir, tmin, tmax, t0, t1)) return 1.f;
    const float length = t1 - t0;
    if (v.constant()) return std::exp(-v.sigmaT() * (v.density.empty() ? 0.f : v.density[0]) * length);
    const glm::mat4 gridFromWorld = glm::inverse(v.worldFromGrid);
    const glm::vec3 o(gridFromWorld * glm::vec4(origin, 1.f));
    const glm::vec3 d(glm::mat3(gridFromWorld) * dir);
    const float step = std::max(stepVoxels, 1e-3f) * v.voxelSizeWorld();
    // At most 2^20 steps whatever the ratio of segment to voxel (a bounded cost per ray).
    const int steps = std::clamp(int(std::ceil(length / step)), 1, 1 << 20);
    const float dt = length / float(steps);
    double opticalDepth = 0.0;
    for (int i = 0; i < steps; ++i) opticalDepth += densityAtGrid(v, o + d * (t0 + (float(i) + 0.5f) * dt));
    return float(std::exp(-double(v.sigmaT()) * opticalDepth * dt));
}

float transmittance(const std::vector<Volume>& volumes, const glm::vec3& origin, const glm::vec3& dir, float tmin,
                    float tmax, float stepVoxels) {
    float t = 1.f;
    for (const auto& v : volumes) t *= transmittance(v, origin, dir, tmin, tmax, stepVoxels);
    return t;
}

float hgPhase(float cosTheta, float g) {
    const float denom = 1.f + g * g - 2.f * g * std::clamp(cosTheta, -1.f, 1.f);
    return (1.f - g * g) / (4.f * kPi * denom * std::sqrt(denom));
}

Volume makeBoxVolume(const glm::vec3& boxMin, const glm::vec3& boxMax, float density, const glm::mat4& worldFromBox) {
    Volume v;
    v.name = "box";
    v.nx = v.ny = v.nz = 1;
    v.density = {density};
    glm::mat4 boxFromGrid(1.f);
    const glm::vec3 size = boxMax - boxMin;
    boxFromGrid[0][0] = size.x;
    boxFromGrid[1][1] = size.y;
    boxFromGrid[2][2] = size.z;
    boxFromGrid[3] = glm::vec4(boxMin, 1.f);
    v.worldFromGrid = worldFromBox * boxFromGrid;
    return v;
}

}  // namespace vpl
