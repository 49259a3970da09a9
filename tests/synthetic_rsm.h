#pragma once
// Synthetic RSMs for the VPL rules' tests (tests/pipeline/vpl_*_test.cpp):
// "rendered" by ray casting axis-aligned rectangles through the texel centres
// of views built with glm::ortho/perspective/lookAt, so every texel's position
// is known in closed form and the tests can tell a right answer from a near
// miss; a small PRNG of the tests' own; luminance sums.
#include "pipeline/vpl.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace rsmtest {

using vpl::luminance;
using vpl::PooledVpl;
using vpl::PoolSettings;
using vpl::RsmData;
using vpl::Vpl;
using vpl::VplPool;

// A small PRNG of the tests' own, so sequences do not depend on the library.
struct TestRng {
    std::uint64_t s;
    std::uint64_t next() {
        std::uint64_t x = (s += 0x9E3779B97F4A7C15ull);
        x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
        x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
        return x ^ (x >> 31);
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
    int below(int n) { return int(next() % std::uint64_t(n)); }
};

// ---------------------------------------------------------------------------
// Synthetic RSMs

// Axis-aligned rectangle: points with p[axis] == coord and (p[u], p[v]) in
// [lo, hi], u = (axis + 1) % 3, v = (axis + 2) % 3.
struct Rect {
    int axis;
    double coord;
    glm::dvec2 lo, hi;
};

// Flux a texel's surface reflects, given its point, its normal (facing the
// light) and the light ray's unit direction.
using FluxFn = std::function<glm::vec3(const glm::vec3& p, const glm::vec3& n, const glm::vec3& ray)>;

glm::vec3 whiteFlux(const glm::vec3&, const glm::vec3&, const glm::vec3&) { return glm::vec3(1.f); }

// Ray casts every texel centre of every layer against the rectangles.
inline RsmData castRsm(const std::vector<glm::mat4>& clipFromWorld, int size, const std::vector<Rect>& rects,
                const FluxFn& flux) {
    RsmData rsm;
    rsm.size = size;
    rsm.layers = int(clipFromWorld.size());
    rsm.clipFromWorld = clipFromWorld;
    const std::size_t n = std::size_t(rsm.texelCount());
    rsm.position.assign(n, glm::vec4(0.f));
    rsm.normal.assign(n, glm::vec4(0.f));
    rsm.flux.assign(n, glm::vec3(0.f));
    for (int l = 0; l < rsm.layers; ++l) {
        const glm::dmat4 worldFromClip = glm::inverse(glm::dmat4(clipFromWorld[l]));
        auto unproject = [&](double x, double y, double z) {
            glm::dvec4 w = worldFromClip * glm::dvec4(x, y, z, 1.0);
            return glm::dvec3(w) / w.w;
        };
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double cx = (x + 0.5) / size * 2.0 - 1.0, cy = (y + 0.5) / size * 2.0 - 1.0;
                const glm::dvec3 o = unproject(cx, cy, -1.0);
                const glm::dvec3 d = unproject(cx, cy, 1.0) - o;
                double best = std::numeric_limits<double>::infinity();
                int bestAxis = -1;
                for (const Rect& r : rects) {
                    if (std::abs(d[r.axis]) < 1e-15) continue;
                    const double t = (r.coord - o[r.axis]) / d[r.axis];
                    if (t < 0.0 || t > 1.0 || t >= best) continue;
                    const glm::dvec3 p = o + t * d;
                    const int u = (r.axis + 1) % 3, v = (r.axis + 2) % 3;
                    if (p[u] < r.lo.x || p[u] > r.hi.x || p[v] < r.lo.y || p[v] > r.hi.y) continue;
                    best = t;
                    bestAxis = r.axis;
                }
                if (bestAxis < 0) continue;
                const std::size_t i = (std::size_t(l) * size + y) * size + x;
                const glm::dvec3 p = o + best * d;
                glm::dvec3 nrm(0.0);
                nrm[bestAxis] = d[bestAxis] > 0 ? -1.0 : 1.0;  // facing the light
                rsm.position[i] = glm::vec4(glm::vec3(p), 1.f);
                rsm.normal[i] = glm::vec4(glm::vec3(nrm), 0.f);
                rsm.flux[i] = flux(glm::vec3(p), glm::vec3(nrm), glm::vec3(glm::normalize(d)));
            }
    }
    return rsm;
}

// The floor z = 0 (large enough that every view below sees only floor).
inline const Rect kFloor{2, 0.0, {-50, -50}, {50, 50}};

// Directional light straight down over [-1, 1]^2.
glm::mat4 orthoTopDown() {
    return glm::ortho(-1.f, 1.f, -1.f, 1.f, 1.f, 20.f) *
           glm::lookAt(glm::vec3(0, 0, 10), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
}

glm::mat4 spot(const glm::vec3& eye, const glm::vec3& at, float fovDeg, const glm::vec3& up = {0, 1, 0}) {
    return glm::perspective(glm::radians(fovDeg), 1.f, 0.05f, 50.f) * glm::lookAt(eye, at, up);
}

// A spot light at `eye`: inverse square, cosine at the surface, a colour that
// changes across the floor so "keeps its colour" means something.
inline FluxFn spotFlux(const glm::vec3& eye) {
    return [eye](const glm::vec3& p, const glm::vec3& n, const glm::vec3&) {
        glm::vec3 toLight = eye - p;
        float d2 = glm::dot(toLight, toLight);
        float cosine = std::max(0.f, glm::dot(n, glm::normalize(toLight)));
        glm::vec3 albedo = (int(std::floor(p.x * 2)) + int(std::floor(p.y * 2))) % 2 ? glm::vec3(0.8f, 0.2f, 0.1f)
                                                                                       : glm::vec3(0.2f, 0.5f, 0.9f);
        return albedo * cosine / d2;
    };
}

// The six cube faces of a point light at `c` (90 degree views).
std::vector<glm::mat4> cubeFaces(const glm::vec3& c) {
    const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    std::vector<glm::mat4> out;
    for (int f = 0; f < 6; ++f)
        out.push_back(glm::perspective(glm::radians(90.f), 1.f, 0.05f, 50.f) * glm::lookAt(c, c + dirs[f], ups[f]));
    return out;
}

// The inside of the box [-1, 1]^3.
std::vector<Rect> boxWalls() {
    std::vector<Rect> out;
    for (int a = 0; a < 3; ++a)
        for (double s : {-1.0, 1.0}) out.push_back({a, s, {-1, -1}, {1, 1}});
    return out;
}

inline double totalLuminance(const RsmData& rsm, const std::vector<std::uint8_t>& mask = {}) {
    double sum = 0;
    for (int t = 0; t < rsm.texelCount(); ++t)
        if (rsm.position[t].w == 1.f && (mask.empty() || mask[t])) sum += luminance(rsm.flux[t]);
    return sum;
}

inline double totalLuminance(const std::vector<Vpl>& vpls) {
    double sum = 0;
    for (const auto& v : vpls) sum += luminance(v.flux);
    return sum;
}

inline double totalLuminance(const std::vector<PooledVpl>& pool) {
    double sum = 0;
    for (const auto& p : pool) sum += luminance(p.vpl.flux);
    return sum;
}

// An RSM whose texels all hold a surface facing +z at (x, y, 0), with flux
// from `flux(texel)`; no view matrices (sampling does not look at them).
inline RsmData flatRsm(int size, int layers, const std::function<glm::vec3(int)>& flux) {
    RsmData rsm;
    rsm.size = size;
    rsm.layers = layers;
    for (int t = 0; t < rsm.texelCount(); ++t) {
        rsm.position.push_back(glm::vec4(float(t % size), float(t / size), 0.f, 1.f));
        rsm.normal.push_back(glm::vec4(0, 0, 1, 0));
        rsm.flux.push_back(flux(t));
    }
    return rsm;
}

// Varied colours and magnitudes (a smooth ramp times a hash), so importance
// and colour are both visible.
glm::vec3 variedFlux(int t) {
    TestRng r{std::uint64_t(t) * 7919u + 1};
    return glm::vec3(float(r.uniform()), float(r.uniform()), float(r.uniform())) * (0.1f + 0.01f * float(t % 37));
}

inline void expectSameColour(const glm::vec3& a, const glm::vec3& b, float relEps = 1e-5f) {
    // a = s * b for some s > 0: compare after scaling b by the luminance ratio.
    const float s = float(luminance(a) / luminance(b));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], s * b[c], relEps * (std::abs(a[c]) + 1e-6f)) << "channel " << c;
}

}  // namespace rsmtest
