#pragma once
// Shared pieces of the hard suite: scenes built directly from procedural
// meshes, a context fixture per back end, and the checks every hard case
// makes on what it reads back (no NaN/Inf anywhere, the pool's invariants,
// identical output when the same frames are rendered again).
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/frame.h"
#include "pipeline/procedural.h"
#include "gl_fixture.h"
#include "test_util.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace vplhard {

using namespace vpl;

constexpr int kSize = 64;
constexpr double kPi = 3.14159265358979323846;

// --- scenes ---------------------------------------------------------------

inline int addMaterial(Scene& s, const glm::vec3& albedo, const std::string& name = "m") {
    Material m;
    m.name = name;
    m.baseColorFactor = glm::vec4(albedo, 1.f);
    s.materials.push_back(m);
    return int(s.materials.size()) - 1;
}

// Adds `mesh` as one primitive (world space, as the loader bakes it) and grows the bounds.
inline Primitive& addMesh(Scene& s, const MeshData& mesh, int material, const std::string& name = "p") {
    Primitive p;
    p.name = name;
    p.material = material;
    p.positions = mesh.positions;
    p.normals = mesh.normals;
    p.uv0 = mesh.uvs;
    p.indices = mesh.indices;
    for (const auto& v : p.positions) p.bounds.extend(v);
    s.bounds.extend(p.bounds);
    s.primitives.push_back(std::move(p));
    return s.primitives.back();
}

inline void recomputeBounds(Scene& s) {
    s.bounds = Bounds();
    for (auto& p : s.primitives) {
        p.bounds = Bounds();
        for (const auto& v : p.positions) p.bounds.extend(v);
        s.bounds.extend(p.bounds);
    }
}

// A closed room [lo, hi] of inward faces, one primitive per face, every face
// the same grey `albedo` unless `colours` are given (NegX, PosX, NegY, PosY, NegZ, PosZ).
inline Scene closedRoom(const glm::vec3& lo, const glm::vec3& hi, const glm::vec3& albedo,
                        const std::vector<glm::vec3>& colours = {}) {
    Scene s;
    s.sourcePath = "hard:room";
    const BoxFace faces[6] = {BoxFace::NegX, BoxFace::PosX, BoxFace::NegY, BoxFace::PosY, BoxFace::NegZ, BoxFace::PosZ};
    for (int f = 0; f < 6; ++f) {
        const int m = addMaterial(s, colours.empty() ? albedo : colours[std::size_t(f)], "wall" + std::to_string(f));
        addMesh(s, makeBoxFace(lo, hi, faces[f], Facing::Inward), m, "wall" + std::to_string(f));
    }
    return s;
}

// A config with a look-at camera and no glTF lights; lights are added by the caller.
inline Config lookAtConfig(const glm::vec3& eye, const glm::vec3& target, float fovDeg = 60.f) {
    Config cfg;
    cfg.width = cfg.height = kSize;
    cfg.camera.kind = CameraSpec::Kind::LookAt;
    cfg.camera.position = eye;
    cfg.camera.target = target;
    cfg.camera.yfovRad = glm::radians(fovDeg);
    cfg.gltfLights = false;
    cfg.render.toneMap = ToneMap::Clamp;
    cfg.render.shadowMapSize = 256;
    cfg.render.rsmSize = 64;
    cfg.render.vplCount = 128;
    cfg.render.unpooledVpls = 16;
    cfg.render.vplShadowMapSize = 32;
    return cfg;
}

inline LightSpec pointLight(const glm::vec3& position, float intensity) {
    LightSpec l;
    l.name = "point";
    l.type = LightType::Point;
    l.position = position;
    l.intensity = intensity;
    return l;
}

inline LightSpec spotLight(const glm::vec3& position, const glm::vec3& target, float intensity, float innerDeg,
                           float outerDeg) {
    LightSpec l;
    l.name = "spot";
    l.type = LightType::Spot;
    l.position = position;
    l.target = target;
    l.intensity = intensity;
    l.innerConeRad = glm::radians(innerDeg);
    l.outerConeRad = glm::radians(outerDeg);
    return l;
}

inline LightSpec directionalLight(const glm::vec3& direction, float lux) {
    LightSpec l;
    l.name = "sun";
    l.type = LightType::Directional;
    l.direction = direction;
    l.intensity = lux;
    return l;
}

// Integral over directions of s(w)^2 dw for glTF's spot falloff s(c) =
// clamp((c - cos outer) * scale), scale = 1 / max(1e-3, cos inner - cos outer),
// c the cosine to the axis (midpoint rule in c): times rho I, the flux a
// closed room of albedo rho reflects. A point light is 4 pi.
inline double spotSolidAngleIntegral(double innerRad, double outerRad) {
    const double co = std::cos(outerRad), scale = 1.0 / std::max(1e-3, std::cos(innerRad) - co);
    const int n = 200000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const double c = co + (1 - co) * (i + 0.5) / n;
        const double s = std::clamp((c - co) * scale, 0.0, 1.0);
        sum += s * s;
    }
    return 2 * kPi * sum * (1 - co) / n;
}

// --- rendering and checks -------------------------------------------------

struct Frame {
    gpu::RenderedFrame img;
    std::vector<float> positions;  // world xyzw per pixel, top row first
};

inline bool allFinite(const std::vector<float>& v) {
    for (float x : v)
        if (!std::isfinite(x)) return false;
    return true;
}

inline double imageSum(const gpu::RenderedFrame& f) {
    double s = 0;
    for (float v : f.linearRgb) s += v;
    return s;
}

// sum |a - b| / sum |b| over the linear images.
inline double relativeL1(const gpu::RenderedFrame& a, const gpu::RenderedFrame& b) {
    double diff = 0, ref = 0;
    for (std::size_t i = 0; i < a.linearRgb.size(); ++i) {
        diff += std::abs(a.linearRgb[i] - b.linearRgb[i]);
        ref += std::abs(b.linearRgb[i]);
    }
    return diff / ref;
}

inline double luminanceAt(const gpu::RenderedFrame& f, int pixel) {
    return 0.2126 * f.linearRgb[std::size_t(pixel) * 3] + 0.7152 * f.linearRgb[std::size_t(pixel) * 3 + 1] +
           0.0722 * f.linearRgb[std::size_t(pixel) * 3 + 2];
}

// Everything read back is finite: the linear image, world positions, every statistic.
inline void expectFinite(const Frame& f, const std::string& what) {
    SCOPED_TRACE(what);
    EXPECT_TRUE(allFinite(f.img.linearRgb)) << "non-finite radiance";
    EXPECT_TRUE(allFinite(f.positions)) << "non-finite world position";
    EXPECT_TRUE(std::isfinite(f.img.pool.totalFlux) && f.img.pool.totalFlux >= 0) << f.img.pool.totalFlux;
    EXPECT_TRUE(std::isfinite(f.img.pool.meanAge) && f.img.pool.meanAge >= 0) << f.img.pool.meanAge;
    EXPECT_TRUE(std::isfinite(f.img.pool.maxAge) && f.img.pool.maxAge >= f.img.pool.meanAge) << f.img.pool.maxAge;
    EXPECT_TRUE(std::isfinite(f.img.frameMs) && f.img.frameMs >= 0);
    for (const auto& [name, ms] : f.img.passMs) EXPECT_TRUE(std::isfinite(ms) && ms >= 0) << name << " " << ms;
}

// What RenderedFrame's pool statistics must satisfy, frame after frame.
inline void expectPoolInvariants(const std::vector<Frame>& frames, const RenderSettings& rs) {
    const int capacity = rs.mode == RenderMode::Pooled ? rs.poolCapacity() : 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        SCOPED_TRACE("frame " + std::to_string(k));
        const gpu::RenderedFrame& f = frames[k].img;
        EXPECT_GE(f.pool.size, 0);
        EXPECT_LE(f.pool.size, capacity);
        EXPECT_GE(f.pool.unpooled, 0);
        EXPECT_GE(f.pool.added, 0);
        EXPECT_GE(f.pool.removedOccluded, 0);
        EXPECT_GE(f.pool.removedAged, 0);
        EXPECT_LE(f.pool.maxAge, double(k));
        switch (rs.mode) {
            case RenderMode::Direct:
                EXPECT_EQ(f.pool.size + f.pool.added + f.pool.unpooled + f.pool.shadowMaps, 0);
                EXPECT_EQ(f.pool.totalFlux, 0.0);
                break;
            case RenderMode::Rsm:
                EXPECT_EQ(f.pool.size, 0);
                EXPECT_EQ(f.pool.shadowMaps, 0);
                EXPECT_TRUE(f.pool.unpooled == 0 || f.pool.unpooled == rs.vplCount) << f.pool.unpooled;
                break;
            case RenderMode::AllSm:
                EXPECT_EQ(f.pool.size, 0);
                EXPECT_TRUE(f.pool.shadowMaps == 0 || f.pool.shadowMaps == rs.vplCount) << f.pool.shadowMaps;
                break;
            case RenderMode::Pooled: {
                EXPECT_EQ(f.pool.shadowMaps, f.pool.added);
                EXPECT_LE(f.pool.unpooled, rs.unpooledVpls);
                const int before = k == 0 ? 0 : frames[k - 1].img.pool.size;
                EXPECT_LE(f.pool.removedOccluded + f.pool.removedAged, before);
                EXPECT_EQ(f.pool.size, before - f.pool.removedOccluded - f.pool.removedAged + f.pool.added)
                    << "pool size does not follow from last frame's and this frame's removals and additions";
                // U bounds the additions after the pre-process fill of the first frame that has VPLs.
                bool filledBefore = false;
                for (std::size_t j = 0; j < k; ++j) filledBefore |= frames[j].img.pool.added > 0;
                if (filledBefore) {
                    EXPECT_LE(f.pool.added, rs.poolMaxAdded);
                }
                break;
            }
        }
    }
}

// Renders `setups` in order with one renderer.
inline std::vector<Frame> renderFrames(const Scene& scene, const RenderSettings& rs, const std::vector<FrameSetup>& setups) {
    gpu::Renderer r(scene, rs, kSize, kSize);
    std::vector<Frame> out;
    for (const auto& s : setups) {
        Frame f;
        f.img = r.render(s);
        f.positions = r.readWorldPositions();
        out.push_back(std::move(f));
    }
    return out;
}

// Renders the frames twice with fresh renderers, checks that both runs agree
// bit for bit (image, positions, pool statistics), that everything is finite
// and that the pool's invariants hold; returns the first run.
inline std::vector<Frame> renderChecked(const Scene& scene, const RenderSettings& rs,
                                        const std::vector<FrameSetup>& setups) {
    std::vector<Frame> a = renderFrames(scene, rs, setups);
    std::vector<Frame> b = renderFrames(scene, rs, setups);
    for (std::size_t k = 0; k < a.size(); ++k) {
        SCOPED_TRACE(std::string("mode ") + toString(rs.mode) + " frame " + std::to_string(k));
        expectFinite(a[k], "first run");
        EXPECT_TRUE(a[k].img.linearRgb == b[k].img.linearRgb) << "two runs differ";
        EXPECT_TRUE(a[k].img.displayRgba8 == b[k].img.displayRgba8) << "two runs differ (display)";
        EXPECT_TRUE(a[k].positions == b[k].positions) << "two runs differ (positions)";
        EXPECT_EQ(a[k].img.pool.size, b[k].img.pool.size);
        EXPECT_EQ(a[k].img.pool.added, b[k].img.pool.added);
        EXPECT_EQ(a[k].img.pool.totalFlux, b[k].img.pool.totalFlux);
    }
    expectPoolInvariants(a, rs);
    return a;
}

inline std::vector<FrameSetup> resolveFrames(const Scene& scene, const Config& cfg, int count) {
    std::vector<FrameSetup> out;
    for (int f = 0; f < count; ++f) out.push_back(resolveFrame(scene, cfg, f));
    return out;
}

inline RenderSettings withMode(RenderSettings rs, RenderMode mode) {
    rs.mode = mode;
    return rs;
}

// `mode` with maps and VPLs small enough for a test frame on llvmpipe: 256^2
// shadow maps, a 64^2 RSM, 64 VPLs of which 8 unpooled.
inline RenderSettings smallIndirect(RenderSettings rs, RenderMode mode) {
    rs.mode = mode;
    rs.shadowMapSize = 256;
    rs.rsmSize = 64;
    rs.vplCount = 64;
    rs.unpooledVpls = 8;
    return rs;
}

// One context per test; a back end that cannot open skips the test.
using HardTest = vpltest::GlBackendTest;

}  // namespace vplhard

// Both back ends where a case is cheap; the default (auto) alone otherwise.
#define VPL_HARD_BOTH_BACKENDS(Suite) VPL_ON_BOTH_BACKENDS(Suite)
#define VPL_HARD_DEFAULT_BACKEND(Suite) VPL_ON_DEFAULT_BACKEND(Suite)
