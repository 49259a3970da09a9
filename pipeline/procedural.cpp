#include "pipeline/procedural.h"

#include <glm/gtc/constants.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vpl {
namespace {

// Caller bugs (a malformed profile) are reported with the offending values.
[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("procedural: " + what); }

std::string str(const glm::vec2& v) {
    std::ostringstream s;
    s << "(" << v.x << ", " << v.y << ")";
    return s.str();
}

}  // namespace

MeshData makeQuad(const glm::vec3& corner, const glm::vec3& edgeU, const glm::vec3& edgeV,
                  int subdivU, int subdivV) {
    if (subdivU < 1 || subdivV < 1)
        fail("makeQuad subdivisions must be >= 1, got " + std::to_string(subdivU) + " x " +
             std::to_string(subdivV));
    const glm::vec3 cross = glm::cross(edgeU, edgeV);
    const float crossLen = glm::length(cross);
    if (!(crossLen > 1e-12f)) fail("makeQuad edges are parallel or zero (no normal)");
    const glm::vec3 normal = cross / crossLen;

    MeshData mesh;
    const int columns = subdivU + 1;
    for (int j = 0; j <= subdivV; ++j) {
        for (int i = 0; i <= subdivU; ++i) {
            const float u = float(i) / float(subdivU);
            const float v = float(j) / float(subdivV);
            mesh.positions.push_back(corner + edgeU * u + edgeV * v);
            mesh.normals.push_back(normal);
            mesh.uvs.push_back({u, v});
        }
    }
    for (int j = 0; j < subdivV; ++j) {
        for (int i = 0; i < subdivU; ++i) {
            const auto a = std::uint32_t(j * columns + i);
            const auto b = a + 1;
            const auto d = a + std::uint32_t(columns);
            const auto c = d + 1;
            // cross(b - a, c - a) is along cross(edgeU, edgeV): CCW seen from the normal.
            mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
        }
    }
    return mesh;
}

MeshData makeBoxFace(const glm::vec3& boxMin, const glm::vec3& boxMax, BoxFace face, Facing facing) {
    const glm::vec3 lo = glm::min(boxMin, boxMax);
    const glm::vec3 hi = glm::max(boxMin, boxMax);
    const glm::vec3 s = hi - lo;
    // Corner and edges chosen so that cross(edgeU, edgeV) is the outward normal
    // and edgeV is "up" (+Y) on the side faces.
    glm::vec3 corner, edgeU, edgeV;
    switch (face) {
        case BoxFace::PosX: corner = {hi.x, lo.y, hi.z}; edgeU = {0, 0, -s.z}; edgeV = {0, s.y, 0}; break;
        case BoxFace::NegX: corner = {lo.x, lo.y, lo.z}; edgeU = {0, 0, s.z}; edgeV = {0, s.y, 0}; break;
        case BoxFace::PosY: corner = {lo.x, hi.y, hi.z}; edgeU = {s.x, 0, 0}; edgeV = {0, 0, -s.z}; break;
        case BoxFace::NegY: corner = {lo.x, lo.y, lo.z}; edgeU = {s.x, 0, 0}; edgeV = {0, 0, s.z}; break;
        case BoxFace::PosZ: corner = {lo.x, lo.y, hi.z}; edgeU = {s.x, 0, 0}; edgeV = {0, s.y, 0}; break;
        case BoxFace::NegZ: corner = {hi.x, lo.y, lo.z}; edgeU = {-s.x, 0, 0}; edgeV = {0, s.y, 0}; break;
    }
    if (facing == Facing::Inward) {
        // Mirror u: the face turns round and reads left-to-right from inside.
        corner += edgeU;
        edgeU = -edgeU;
    }
    return makeQuad(corner, edgeU, edgeV);
}

MeshData makeBox(const glm::vec3& boxMin, const glm::vec3& boxMax, Facing facing) {
    MeshData mesh;
    for (BoxFace f : {BoxFace::NegX, BoxFace::PosX, BoxFace::NegY, BoxFace::PosY, BoxFace::NegZ,
                      BoxFace::PosZ})
        appendMesh(mesh, makeBoxFace(boxMin, boxMax, f, facing));
    return mesh;
}

MeshData makeLathe(const std::vector<glm::vec2>& profile, const LatheOptions& options) {
    const std::size_t n = profile.size();
    if (n < 2) fail("makeLathe needs >= 2 profile points, got " + std::to_string(n));
    if (options.segments < 3) fail("makeLathe needs >= 3 segments, got " + std::to_string(options.segments));
    for (std::size_t i = 0; i < n; ++i) {
        if (!(profile[i].x >= 0.f) || !std::isfinite(profile[i].y))
            fail("makeLathe profile[" + std::to_string(i) + "] = " + str(profile[i]) +
                 " (radius must be >= 0 and finite)");
        if (i > 0 && glm::length(profile[i] - profile[i - 1]) <= 1e-9f)
            fail("makeLathe profile[" + std::to_string(i - 1) + "] and [" + std::to_string(i) +
                 "] coincide at " + str(profile[i]));
    }
    const int segs = options.segments;

    // Per profile segment: its 2D outward normal (radial, height).
    std::vector<glm::vec2> segNormal(n - 1);
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const glm::vec2 d = profile[k + 1] - profile[k];
        segNormal[k] = glm::normalize(glm::vec2(d.y, -d.x));
    }
    // Arc length for v.
    std::vector<float> arc(n, 0.f);
    for (std::size_t i = 1; i < n; ++i) arc[i] = arc[i - 1] + glm::length(profile[i] - profile[i - 1]);
    const float totalArc = arc.back();

    const float cosCrease = std::cos(options.creaseAngleRad);
    std::vector<float> cosTheta(segs + 1), sinTheta(segs + 1);
    for (int j = 0; j <= segs; ++j) {
        // j == segs repeats j == 0 exactly so that the seam closes bit for bit.
        const float theta = glm::two_pi<float>() * float(j % segs) / float(segs);
        cosTheta[j] = std::cos(theta);
        sinTheta[j] = std::sin(theta);
    }

    MeshData mesh;
    struct Ring {
        std::uint32_t first = 0;  // index of the ring's first vertex
        bool pole = false;        // segs vertices, one per wedge, instead of segs + 1
    };
    // Emits the ring of profile point i with 2D normal nrm and returns where it lives.
    auto emitRing = [&](std::size_t i, glm::vec2 nrm) {
        Ring ring{std::uint32_t(mesh.positions.size()), profile[i].x == 0.f};
        const float r = profile[i].x, h = profile[i].y;
        const float v = totalArc > 0.f ? arc[i] / totalArc : 0.f;
        if (ring.pole) {
            for (int j = 0; j < segs; ++j) {
                // A wedge's pole vertex takes the normal at the wedge's middle angle.
                const float theta = glm::two_pi<float>() * (float(j) + 0.5f) / float(segs);
                const glm::vec3 er(std::cos(theta), 0.f, std::sin(theta));
                mesh.positions.push_back({0.f, h, 0.f});
                mesh.normals.push_back(glm::normalize(er * nrm.x + glm::vec3(0, nrm.y, 0)));
                mesh.uvs.push_back({(float(j) + 0.5f) / float(segs), v});
            }
        } else {
            for (int j = 0; j <= segs; ++j) {
                const glm::vec3 er(cosTheta[j], 0.f, sinTheta[j]);
                mesh.positions.push_back(er * r + glm::vec3(0, h, 0));
                mesh.normals.push_back(glm::normalize(er * nrm.x + glm::vec3(0, nrm.y, 0)));
                mesh.uvs.push_back({float(j) / float(segs), v});
            }
        }
        return ring;
    };

    // ringStart[k] / ringEnd[k]: the rings segment k starts and ends on. Interior
    // profile points share one ring unless the turn there exceeds the crease angle.
    std::vector<Ring> ringStart(n - 1), ringEnd(n - 1);
    for (std::size_t i = 0; i < n; ++i) {
        if (i == 0) {
            ringStart[0] = emitRing(0, segNormal[0]);
        } else if (i == n - 1) {
            ringEnd[n - 2] = emitRing(i, segNormal[n - 2]);
        } else {
            const glm::vec2 a = segNormal[i - 1], b = segNormal[i];
            const glm::vec2 sum = a + b;
            if (glm::dot(a, b) < cosCrease || glm::length(sum) < 1e-6f) {
                ringEnd[i - 1] = emitRing(i, a);
                ringStart[i] = emitRing(i, b);
            } else {
                ringEnd[i - 1] = ringStart[i] = emitRing(i, glm::normalize(sum));
            }
        }
    }

    for (std::size_t k = 0; k + 1 < n; ++k) {
        const Ring& A = ringStart[k];
        const Ring& B = ringEnd[k];
        if (A.pole && B.pole) continue;  // a segment along the axis sweeps no area
        for (int j = 0; j < segs; ++j) {
            const auto uj = std::uint32_t(j);
            // a = A[j], b = B[j], c = A[j+1], d = B[j+1]: cross(b - a, c - a) is
            // along (dHeight * radial - dRadius * up), the profile's outward side.
            if (B.pole) {
                mesh.indices.insert(mesh.indices.end(), {A.first + uj, B.first + uj, A.first + uj + 1});
            } else if (A.pole) {
                mesh.indices.insert(mesh.indices.end(), {A.first + uj, B.first + uj, B.first + uj + 1});
            } else {
                const std::uint32_t a = A.first + uj, c = a + 1, b = B.first + uj, d = b + 1;
                mesh.indices.insert(mesh.indices.end(), {a, b, c, c, b, d});
            }
        }
    }

    // Flat caps: the side walks the start ring towards decreasing angle and the
    // end ring towards increasing angle, so the start cap must face -Y and the
    // end cap +Y for every edge to be walked once each way.
    auto emitCap = [&](std::size_t i, float normalY) {
        const float r = profile[i].x, h = profile[i].y;
        const auto center = std::uint32_t(mesh.positions.size());
        mesh.positions.push_back({0.f, h, 0.f});
        mesh.normals.push_back({0.f, normalY, 0.f});
        mesh.uvs.push_back({0.5f, 0.5f});
        for (int j = 0; j < segs; ++j) {
            mesh.positions.push_back(glm::vec3(cosTheta[j] * r, h, sinTheta[j] * r));
            mesh.normals.push_back({0.f, normalY, 0.f});
            mesh.uvs.push_back({0.5f + 0.5f * cosTheta[j], 0.5f + 0.5f * sinTheta[j]});
        }
        for (int j = 0; j < segs; ++j) {
            const std::uint32_t q0 = center + 1 + std::uint32_t(j);
            const std::uint32_t q1 = center + 1 + std::uint32_t((j + 1) % segs);
            if (normalY < 0.f)
                mesh.indices.insert(mesh.indices.end(), {center, q0, q1});
            else
                mesh.indices.insert(mesh.indices.end(), {center, q1, q0});
        }
    };
    if (options.capStart && profile.front().x > 0.f) emitCap(0, -1.f);
    if (options.capEnd && profile.back().x > 0.f) emitCap(n - 1, 1.f);
    return mesh;
}

std::vector<glm::vec2> amphoraProfile() {
    return {
        // Outside, bottom to top.
        {0.070f, 0.000f},  // foot, resting edge
        {0.075f, 0.010f},
        {0.072f, 0.025f},  // top of the foot
        {0.050f, 0.045f},  // stem
        {0.070f, 0.080f},
        {0.110f, 0.130f},
        {0.140f, 0.190f},
        {0.150f, 0.240f},  // widest point of the belly
        {0.142f, 0.290f},
        {0.118f, 0.340f},
        {0.080f, 0.385f},  // shoulder
        {0.052f, 0.420f},  // base of the neck
        {0.046f, 0.450f},
        {0.050f, 0.475f},
        {0.064f, 0.492f},  // lip flares out
        {0.068f, 0.500f},
        // Across the rim, then the inside, top to bottom.
        {0.056f, 0.500f},
        {0.040f, 0.478f},
        {0.036f, 0.450f},
        {0.040f, 0.420f},
        {0.066f, 0.385f},
        {0.104f, 0.340f},
        {0.128f, 0.290f},
        {0.136f, 0.240f},
        {0.126f, 0.190f},
        {0.096f, 0.130f},
        {0.056f, 0.085f},
        {0.000f, 0.070f},  // inner floor, on the axis
    };
}

void appendMesh(MeshData& dst, const MeshData& src) {
    const auto offset = std::uint32_t(dst.positions.size());
    dst.positions.insert(dst.positions.end(), src.positions.begin(), src.positions.end());
    dst.normals.insert(dst.normals.end(), src.normals.begin(), src.normals.end());
    dst.uvs.insert(dst.uvs.end(), src.uvs.begin(), src.uvs.end());
    dst.indices.reserve(dst.indices.size() + src.indices.size());
    for (std::uint32_t i : src.indices) dst.indices.push_back(i + offset);
}

void transformMesh(MeshData& mesh, const glm::mat4& worldFromLocal) {
    const glm::mat3 normalFromLocal = glm::transpose(glm::inverse(glm::mat3(worldFromLocal)));
    for (auto& p : mesh.positions) p = glm::vec3(worldFromLocal * glm::vec4(p, 1.f));
    for (auto& nrm : mesh.normals) nrm = glm::normalize(normalFromLocal * nrm);
    if (glm::determinant(glm::mat3(worldFromLocal)) < 0.f)
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
}

}  // namespace vpl
