// The VPL rules without a GPU: sampling from a synthetic RSM, the buffer
// pool's per-frame bookkeeping, validation of pooled VPLs against the light's
// current RSM, and the stratified weights. The RSMs here are "rendered" by
// ray casting axis-aligned rectangles through the texel centres of views built
// with glm::ortho/perspective/lookAt, so every texel's position is known in
// closed form and the tests can tell a right answer from a near miss.
#include "pipeline/vpl.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

namespace {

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
RsmData castRsm(const std::vector<glm::mat4>& clipFromWorld, int size, const std::vector<Rect>& rects,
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
const Rect kFloor{2, 0.0, {-50, -50}, {50, 50}};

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
FluxFn spotFlux(const glm::vec3& eye) {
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

double totalLuminance(const RsmData& rsm, const std::vector<std::uint8_t>& mask = {}) {
    double sum = 0;
    for (int t = 0; t < rsm.texelCount(); ++t)
        if (rsm.position[t].w == 1.f && (mask.empty() || mask[t])) sum += luminance(rsm.flux[t]);
    return sum;
}

double totalLuminance(const std::vector<Vpl>& vpls) {
    double sum = 0;
    for (const auto& v : vpls) sum += luminance(v.flux);
    return sum;
}

double totalLuminance(const std::vector<PooledVpl>& pool) {
    double sum = 0;
    for (const auto& p : pool) sum += luminance(p.vpl.flux);
    return sum;
}

// An RSM whose texels all hold a surface facing +z at (x, y, 0), with flux
// from `flux(texel)`; no view matrices (sampling does not look at them).
RsmData flatRsm(int size, int layers, const std::function<glm::vec3(int)>& flux) {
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

void expectSameColour(const glm::vec3& a, const glm::vec3& b, float relEps = 1e-5f) {
    // a = s * b for some s > 0: compare after scaling b by the luminance ratio.
    const float s = float(luminance(a) / luminance(b));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], s * b[c], relEps * (std::abs(a[c]) + 1e-6f)) << "channel " << c;
}

// ---------------------------------------------------------------------------
// sampleVpls

// 16x16 x 2 layers of varied flux: enough texels that systematic resampling
// has real choices to make, small enough to check by brute force.
TEST(SampleVpls, ReturnsExactlyCountAndNothingForNonPositiveCount) {
    RsmData rsm = flatRsm(16, 2, variedFlux);
    for (int count : {1, 7, 100, 512, 2000}) EXPECT_EQ(vpl::sampleVpls(rsm, count, 3).size(), std::size_t(count));
    EXPECT_TRUE(vpl::sampleVpls(rsm, 0, 3).empty());
    EXPECT_TRUE(vpl::sampleVpls(rsm, -4, 3).empty());
}

TEST(SampleVpls, DeterministicForASeedAndDifferentAcrossSeeds) {
    RsmData rsm = flatRsm(16, 2, variedFlux);
    auto texels = [&](std::uint64_t seed) {
        std::vector<int> out;
        for (const auto& v : vpl::sampleVpls(rsm, 50, seed)) out.push_back(v.texel);
        return out;
    };
    auto a = vpl::sampleVpls(rsm, 50, 42), b = vpl::sampleVpls(rsm, 50, 42);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].texel, b[i].texel);
        EXPECT_EQ(a[i].flux, b[i].flux);
        EXPECT_EQ(a[i].position, b[i].position);
    }
    // Seeds next to each other (the common case: seed = frame index) differ.
    EXPECT_NE(texels(1), texels(2));
    EXPECT_NE(texels(2), texels(3));
    EXPECT_NE(texels(0), texels(1));
}

TEST(SampleVpls, LuminanceSumsToTheTotalAndEachKeepsItsTexelsColour) {
    RsmData rsm = flatRsm(16, 2, variedFlux);
    const double total = totalLuminance(rsm);
    for (int count : {1, 33, 600}) {
        auto vpls = vpl::sampleVpls(rsm, count, 9);
        EXPECT_NEAR(totalLuminance(vpls), total, 1e-5 * total) << count;
        for (const auto& v : vpls) {
            ASSERT_GE(v.texel, 0);
            EXPECT_NEAR(luminance(v.flux), total / count, 1e-5 * total / count);
            expectSameColour(v.flux, rsm.flux[v.texel]);
            EXPECT_EQ(v.position, glm::vec3(rsm.position[v.texel]));
            EXPECT_EQ(v.normal, glm::vec3(rsm.normal[v.texel]));
        }
    }
}

// Empty texels, NaN data and black texels must never become VPLs; an RSM with
// nothing lit gives none at all (a light pointing at the sky).
TEST(SampleVpls, SkipsEmptyNonFiniteAndBlackTexelsAndGivesNoneForZeroFlux) {
    RsmData black = flatRsm(8, 1, [](int) { return glm::vec3(0.f); });
    EXPECT_TRUE(vpl::sampleVpls(black, 64, 1).empty());

    RsmData rsm = flatRsm(8, 1, [](int) { return glm::vec3(1.f); });
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::set<int> bad;
    for (int t = 0; t < 64; t += 3) {
        bad.insert(t);
        switch (t % 4) {
            case 0: rsm.position[t].w = 0.f; break;                    // empty texel with stale flux
            case 1: rsm.flux[t] = glm::vec3(nan, 1, 1); break;         // non-finite flux
            case 2: rsm.position[t].x = nan; break;                    // non-finite position
            default: rsm.flux[t] = glm::vec3(-1.f, -1.f, -1.f); break;  // negative: not light
        }
    }
    auto vpls = vpl::sampleVpls(rsm, 500, 5);
    ASSERT_EQ(vpls.size(), 500u);
    for (const auto& v : vpls) EXPECT_FALSE(bad.count(v.texel)) << v.texel;
    EXPECT_NEAR(totalLuminance(vpls), 64.0 - bad.size(), 1e-4);
}

// Left half allowed: the holes mask of the pooled mode.
TEST(SampleVpls, AllowedTexelsRestrictSamplingAndTheTotal) {
    RsmData rsm = flatRsm(16, 1, variedFlux);
    std::vector<std::uint8_t> mask(256, 0);
    for (int t = 0; t < 256; ++t) mask[t] = (t % 16) < 8;
    auto vpls = vpl::sampleVpls(rsm, 100, 11, mask);
    ASSERT_EQ(vpls.size(), 100u);
    for (const auto& v : vpls) EXPECT_TRUE(mask[v.texel]) << v.texel;
    EXPECT_NEAR(totalLuminance(vpls), totalLuminance(rsm, mask), 1e-5 * totalLuminance(rsm));
    EXPECT_TRUE(vpl::sampleVpls(rsm, 100, 11, std::vector<std::uint8_t>(256, 0)).empty());
    EXPECT_THROW(vpl::sampleVpls(rsm, 100, 11, std::vector<std::uint8_t>(255, 1)), std::invalid_argument);
}

// Two lit texels, luminance 3 and 1: systematic resampling puts exactly the
// expected count (+-1) on each for every seed, not just on average.
TEST(SampleVpls, ImportanceTexelWithThreeTimesTheFluxGetsThreeTimesTheVpls) {
    RsmData rsm = flatRsm(4, 1, [](int t) {
        if (t == 5) return glm::vec3(3.f, 0.f, 0.f) / 0.2126f;  // red, luminance 3
        if (t == 10) return glm::vec3(0.f, 1.f, 0.f) / 0.7152f;  // green, luminance 1
        return glm::vec3(0.f);
    });
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
        int a = 0, b = 0;
        for (const auto& v : vpl::sampleVpls(rsm, 400, seed)) (v.texel == 5 ? a : b)++;
        EXPECT_NEAR(a, 300, 1) << seed;
        EXPECT_NEAR(b, 100, 1) << seed;
    }
}

// The pool takes candidates from the front: any prefix of the order must be
// spread evenly, and the whole order must be a permutation.
TEST(SampleVpls, SpreadOrderIsAPermutationWhosePrefixesAreEven) {
    EXPECT_TRUE(vpl::spreadOrder(0).empty());
    EXPECT_EQ(vpl::spreadOrder(1), std::vector<int>{0});
    EXPECT_EQ(vpl::spreadOrder(8), (std::vector<int>{0, 4, 2, 6, 1, 5, 3, 7}));
    for (int count : {5, 100, 192, 1000}) {
        std::vector<int> order = vpl::spreadOrder(count);
        std::vector<int> sorted = order;
        std::sort(sorted.begin(), sorted.end());
        std::vector<int> all(static_cast<std::size_t>(count));
        for (int i = 0; i < count; ++i) all[i] = i;
        ASSERT_EQ(sorted, all) << count;
        for (int m = 1; m <= count; ++m) {
            std::vector<int> perPart(std::size_t(m), 0);
            for (int i = 0; i < m; ++i) perPart[std::size_t(std::int64_t(order[i]) * m / count)]++;
            EXPECT_LE(*std::max_element(perPart.begin(), perPart.end()), 2) << count << " prefix " << m;
        }
    }
}

// On an evenly lit 16x16 RSM, the first 8 of 64 VPLs land in 8 different
// pairs of rows: the pool's first candidates cover the whole light view.
TEST(SampleVpls, APrefixOfTheVplsCoversTheWholeRsm) {
    RsmData rsm = flatRsm(16, 1, [](int) { return glm::vec3(1.f); });
    auto vpls = vpl::sampleVpls(rsm, 64, 3);
    std::set<int> bands;
    for (int i = 0; i < 8; ++i) bands.insert(vpls[i].texel / 32);
    EXPECT_EQ(bands.size(), 8u);
}

// Over random offsets, the estimate of a linear functional (here a random
// weight per texel) averages to its exact value: the sampler is unbiased.
TEST(SampleVpls, EstimateOfALinearFunctionalIsUnbiasedOverSeeds) {
    RsmData rsm = flatRsm(16, 1, variedFlux);
    std::vector<double> g(256);
    TestRng r{77};
    for (auto& x : g) x = r.uniform();
    double exact = 0;
    for (int t = 0; t < 256; ++t) exact += luminance(rsm.flux[t]) * g[t];
    double mean = 0;
    const int seeds = 4000;
    for (int s = 0; s < seeds; ++s) {
        double est = 0;
        for (const auto& v : vpl::sampleVpls(rsm, 16, std::uint64_t(s))) est += luminance(v.flux) * g[v.texel];
        mean += est / seeds;
    }
    EXPECT_NEAR(mean, exact, 0.005 * exact);
}

TEST(SampleVpls, InconsistentRsmThrows) {
    RsmData rsm = flatRsm(4, 1, variedFlux);
    rsm.flux.pop_back();
    EXPECT_THROW(vpl::sampleVpls(rsm, 4, 0), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// VplPool

// `n` candidates on texels first, first + 1, ...
std::vector<Vpl> candidates(int n, int first) {
    std::vector<Vpl> out;
    for (int i = 0; i < n; ++i) {
        Vpl v;
        v.texel = first + i;
        v.position = glm::vec3(float(first + i), 0.f, 0.f);
        v.flux = glm::vec3(1.f);
        out.push_back(v);
    }
    return out;
}

std::vector<bool> allValid(const VplPool& pool) { return std::vector<bool>(pool.vpls().size(), true); }

std::vector<std::uint64_t> ids(const VplPool& pool) {
    std::vector<std::uint64_t> out;
    for (const auto& p : pool.vpls()) out.push_back(p.id);
    return out;
}

// Pre-process: the pool starts full, whatever U is.
TEST(VplPool, FirstCallFillsCompletelyIgnoringMaxAdded) {
    VplPool pool({64, 2, 4, false});
    auto r = pool.update({}, candidates(100, 0), true);
    EXPECT_EQ(r.size, 64);
    ASSERT_EQ(r.addedSlots.size(), 64u);
    for (int i = 0; i < 64; ++i) {
        EXPECT_EQ(r.addedSlots[i], i);
        EXPECT_EQ(pool.vpls()[i].id, std::uint64_t(i));
        EXPECT_EQ(pool.vpls()[i].ageFrames, 0);
        EXPECT_EQ(pool.vpls()[i].vpl.texel, i);  // candidate order kept
    }
    EXPECT_EQ(r.removedOccluded + r.removedAged, 0);
    EXPECT_EQ(r.meanAge, 0.0);
}

// Too few candidates on the first frame (the light sees little): later frames
// refill at U per frame like after any sudden change.
// A sequence that starts with the light off: the complete fill happens on the
// first frame that has light, not at U per frame from then on.
TEST(VplPool, FirstFillWaitsForTheFirstFrameWithCandidates) {
    VplPool pool({16, 2, 4, false});
    EXPECT_EQ(pool.update({}, {}, false).size, 0);
    EXPECT_EQ(pool.update({}, {}, true).size, 0);
    std::vector<Vpl> candidates;
    for (int i = 0; i < 20; ++i) {
        Vpl v;
        v.texel = i;
        candidates.push_back(v);
    }
    EXPECT_EQ(pool.update({}, candidates, true).size, 16);
}

TEST(VplPool, FirstCallWithFewCandidatesThenRefillsAtMaxAdded) {
    VplPool pool({20, 1, 3, false});
    EXPECT_EQ(pool.update({}, candidates(5, 0), true).size, 5);
    auto r = pool.update(allValid(pool), candidates(50, 100), false);  // static: no retirement
    EXPECT_EQ(r.addedSlots.size(), 3u);
    EXPECT_EQ(r.size, 8);
}

// Systematic resampling repeats bright texels; one VPL per texel in the pool
// (two shadow maps from the same point would be wasted work).
TEST(VplPool, SkipsCandidatesWhoseTexelIsAlreadyPooled) {
    VplPool pool({10, 0, 10, false});
    std::vector<Vpl> c = candidates(4, 0);
    c.insert(c.begin() + 2, c[1]);  // texel 1 twice in one frame
    auto r = pool.update({}, c, true);
    EXPECT_EQ(r.size, 4);
    r = pool.update(allValid(pool), candidates(8, 2), true);  // texels 2, 3 already pooled
    EXPECT_EQ(r.addedSlots.size(), 6u);
    std::set<int> texels;
    for (const auto& p : pool.vpls()) EXPECT_TRUE(texels.insert(p.vpl.texel).second) << p.vpl.texel;
    // Unknown texel (-1) never counts as a duplicate.
    VplPool loose({10, 0, 10, false});
    EXPECT_EQ(loose.update({}, std::vector<Vpl>(3, Vpl{}), true).size, 3);
}

TEST(VplPool, OccludedAreAlwaysRemovedAndCountTowardsTheMinimum) {
    VplPool pool({16, 3, 5, false});
    pool.update({}, candidates(16, 0), true);
    std::vector<bool> valid = allValid(pool);
    valid[4] = false;
    auto r = pool.update(valid, candidates(16, 100), true);
    EXPECT_EQ(r.removedOccluded, 1);
    EXPECT_EQ(r.removedAged, 2);  // 3 in total
    for (const auto& p : pool.vpls()) EXPECT_NE(p.vpl.texel, 4);

    valid = allValid(pool);
    for (int i = 0; i < 5; ++i) valid[i * 3] = false;
    std::set<std::uint64_t> gone;
    for (int i = 0; i < 5; ++i) gone.insert(pool.vpls()[i * 3].id);
    r = pool.update(valid, candidates(16, 200), true);
    EXPECT_EQ(r.removedOccluded, 5);
    EXPECT_EQ(r.removedAged, 0);  // already more than L
    for (const auto& p : pool.vpls()) EXPECT_FALSE(gone.count(p.id));

    // Occluded VPLs go even when the light is static.
    valid = allValid(pool);
    valid[0] = false;
    const std::uint64_t id0 = pool.vpls()[0].id;
    r = pool.update(valid, {}, false);
    EXPECT_EQ(r.removedOccluded, 1);
    EXPECT_EQ(r.removedAged, 0);
    for (const auto& p : pool.vpls()) EXPECT_NE(p.id, id0);
}

// Ages built up frame by frame so that the order of retirement is forced:
// oldest first, equal ages by id.
TEST(VplPool, LongestResidentRetiredFirstTiesBySmallerId) {
    VplPool pool({6, 2, 2, false});
    pool.update({}, candidates(6, 0), true);  // ids 0..5, age 0
    pool.update(allValid(pool), candidates(2, 10), true);
    EXPECT_EQ(ids(pool), (std::vector<std::uint64_t>{2, 3, 4, 5, 6, 7}));  // 0, 1: ties, smaller ids
    pool.update(allValid(pool), candidates(2, 20), true);
    EXPECT_EQ(ids(pool), (std::vector<std::uint64_t>{4, 5, 6, 7, 8, 9}));  // 2, 3: age 1 beat 6, 7
    for (const auto& p : pool.vpls()) EXPECT_EQ(p.ageFrames, p.id <= 5 ? 2 : p.id <= 7 ? 1 : 0) << p.id;
    // id 6 occluded: one more to retire, the oldest (id 4, age 2).
    std::vector<bool> valid = allValid(pool);
    valid[2] = false;
    auto r = pool.update(valid, candidates(2, 30), true);
    EXPECT_EQ(r.removedOccluded, 1);
    EXPECT_EQ(r.removedAged, 1);
    EXPECT_EQ(ids(pool), (std::vector<std::uint64_t>{5, 7, 8, 9, 10, 11}));
    EXPECT_EQ(r.maxAge, 3.0);
}

// The method's "static light": same VPLs, same slots, same flux, no shadow
// maps to render, however many fresh candidates are offered.
TEST(VplPool, StaticLightCausesNoChurn) {
    VplPool pool({32, 4, 8, false});
    pool.update({}, candidates(40, 0), true);
    const auto before = pool.vpls();
    for (int f = 1; f <= 10; ++f) {
        auto r = pool.update(allValid(pool), candidates(40, 1000 * f), false);
        EXPECT_EQ(r.removedOccluded + r.removedAged, 0);
        EXPECT_TRUE(r.addedSlots.empty());
        EXPECT_EQ(r.size, 32);
        ASSERT_EQ(pool.vpls().size(), before.size());
        for (std::size_t i = 0; i < before.size(); ++i) {
            EXPECT_EQ(pool.vpls()[i].id, before[i].id);
            EXPECT_EQ(pool.vpls()[i].slot, before[i].slot);
            EXPECT_EQ(pool.vpls()[i].vpl.texel, before[i].vpl.texel);
            EXPECT_EQ(pool.vpls()[i].vpl.position, before[i].vpl.position);
            EXPECT_EQ(pool.vpls()[i].vpl.flux, before[i].vpl.flux);
            EXPECT_EQ(pool.vpls()[i].ageFrames, f);  // ages count frames resident
        }
    }
    // With churnWhenStatic the same frames do retire and add.
    VplPool churn({32, 4, 8, true});
    churn.update({}, candidates(40, 0), true);
    auto r = churn.update(allValid(churn), candidates(40, 1000), false);
    EXPECT_EQ(r.removedAged, 4);
    EXPECT_EQ(r.addedSlots.size(), 4u);
}

// The light jumps: every VPL is occluded at once. The pool drains in that
// frame and refills at U per frame (net U - L, as L are retired each moving
// frame), never rendering more than U shadow maps.
TEST(VplPool, JumpDrainsThePoolAndItRefillsAtMaxAddedPerFrame) {
    const int cap = 32, L = 2, U = 6;
    VplPool pool({cap, L, U, false});
    pool.update({}, candidates(cap, 0), true);
    auto r = pool.update(std::vector<bool>(cap, false), candidates(100, 1000), true);
    EXPECT_EQ(r.removedOccluded, cap);
    EXPECT_EQ(r.removedAged, 0);
    EXPECT_EQ(r.addedSlots, (std::vector<int>{0, 1, 2, 3, 4, 5}));
    int size = r.size, frames = 0;
    EXPECT_EQ(size, U);
    while (size < cap) {
        r = pool.update(allValid(pool), candidates(100, 2000 + 100 * frames), true);
        ++frames;
        EXPECT_EQ(r.removedAged, L);
        EXPECT_EQ(int(r.addedSlots.size()), std::min(U, cap - size + L));
        EXPECT_EQ(r.size, std::min(cap, size - L + U));
        size = r.size;
        ASSERT_LT(frames, 100);
    }
    EXPECT_EQ(frames, (cap - U + (U - L) - 1) / (U - L));  // ceil((cap - U) / (U - L)) = 7
    // Full and moving: L out, L in.
    r = pool.update(allValid(pool), candidates(100, 9000), true);
    EXPECT_EQ(r.removedAged, L);
    EXPECT_EQ(int(r.addedSlots.size()), L);
}

TEST(VplPool, MismatchedValidAndNegativeSettingsThrow) {
    VplPool pool({8, 1, 2, false});
    pool.update({}, candidates(8, 0), true);
    EXPECT_THROW(pool.update(std::vector<bool>(7, true), {}, true), std::invalid_argument);
    EXPECT_THROW(VplPool({-1, 1, 1, false}), std::invalid_argument);
    EXPECT_THROW(VplPool({8, -1, 1, false}), std::invalid_argument);
    EXPECT_THROW(VplPool({8, 1, -1, false}), std::invalid_argument);
}

// A long random sequence mixing everything (occlusion bursts, static and
// moving frames, duplicate candidate texels, candidate shortages), checking
// every invariant after every frame. Returns the frame reports so that two
// runs can be compared for determinism.
std::vector<vpl::PoolFrameReport> runRandomSequence(std::uint64_t seed, const PoolSettings& s, int frames,
                                                   std::vector<std::vector<PooledVpl>>* pools = nullptr) {
    TestRng rng{seed};
    VplPool pool(s);
    std::vector<vpl::PoolFrameReport> reports;
    std::map<std::uint64_t, int> slotOf;
    std::uint64_t maxIdSeen = 0;
    bool anyId = false, first = true;
    for (int f = 0; f < frames; ++f) {
        const std::vector<PooledVpl> before = pool.vpls();
        std::vector<bool> valid(before.size());
        const double pInvalid = rng.below(10) == 0 ? 0.7 : 0.05;  // occasional bursts
        for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = rng.uniform() >= pInvalid;
        const bool moved = rng.below(4) != 0;
        std::vector<Vpl> cand;
        const int nc = rng.below(3) == 0 ? rng.below(4) : 4 + rng.below(40);
        for (int i = 0; i < nc; ++i) {
            Vpl v;
            v.texel = rng.below(300);  // small range: many duplicates
            v.position = glm::vec3(float(v.texel), float(f), 0.f);
            cand.push_back(v);
        }
        auto r = pool.update(valid, cand, moved);
        const auto& now = pool.vpls();
        EXPECT_LE(int(now.size()), s.capacity);
        EXPECT_EQ(r.size, int(now.size()));
        std::set<int> slots, texels;
        std::set<std::uint64_t> idsNow;
        for (const auto& p : now) {
            EXPECT_GE(p.slot, 0);
            EXPECT_LT(p.slot, s.capacity);
            EXPECT_TRUE(slots.insert(p.slot).second) << "slot " << p.slot << " twice, frame " << f;
            EXPECT_TRUE(texels.insert(p.vpl.texel).second) << "texel " << p.vpl.texel << " twice";
            idsNow.insert(p.id);
            auto it = slotOf.find(p.id);
            if (it != slotOf.end()) {
                EXPECT_EQ(it->second, p.slot) << "slot of id " << p.id << " moved";
            }
            slotOf[p.id] = p.slot;
        }
        // Occluded ones are gone; survivors are a prefix-ordered subset.
        std::set<int> survivorSlots;
        int survivors = 0, oldestRetiredAge = -1, youngestKeptAge = std::numeric_limits<int>::max();
        for (std::size_t i = 0; i < before.size(); ++i) {
            const bool kept = idsNow.count(before[i].id) != 0;
            if (!valid[i]) {
                EXPECT_FALSE(kept) << "occluded id " << before[i].id << " kept";
            }
            if (kept) {
                ++survivors;
                survivorSlots.insert(before[i].slot);
                youngestKeptAge = std::min(youngestKeptAge, before[i].ageFrames);
            } else if (valid[i]) {
                oldestRetiredAge = std::max(oldestRetiredAge, before[i].ageFrames);
            }
        }
        // Aged retirement takes the oldest: no survivor older than a retired one.
        if (oldestRetiredAge >= 0 && survivors > 0) {
            EXPECT_LE(youngestKeptAge, oldestRetiredAge);
        }
        const int removed = int(before.size()) - survivors;
        EXPECT_EQ(removed, r.removedOccluded + r.removedAged);
        int occluded = 0;
        for (bool v : valid) occluded += !v;
        EXPECT_EQ(r.removedOccluded, occluded);
        if (moved) {
            EXPECT_GE(removed, std::min(s.minRemoved, int(before.size())));
        } else {
            EXPECT_EQ(r.removedAged, 0);
        }
        if (!first) {
            EXPECT_LE(int(r.addedSlots.size()), s.maxAdded);
        }
        EXPECT_EQ(int(now.size()), survivors + int(r.addedSlots.size()));
        // New ones: appended, fresh increasing ids, age 0, lowest free slots.
        std::vector<int> expectSlots;
        for (int k = 0; int(expectSlots.size()) < int(r.addedSlots.size()) && k < s.capacity; ++k)
            if (!survivorSlots.count(k)) expectSlots.push_back(k);
        EXPECT_EQ(r.addedSlots, expectSlots) << "frame " << f;
        for (std::size_t i = now.size() - r.addedSlots.size(); i < now.size(); ++i) {
            EXPECT_EQ(now[i].ageFrames, 0);
            if (anyId) {
                EXPECT_GT(now[i].id, maxIdSeen);
            }
            maxIdSeen = std::max(maxIdSeen, now[i].id);
            anyId = true;
        }
        // Pool is never left short while usable candidates remain.
        if (int(now.size()) < s.capacity && (first || int(r.addedSlots.size()) < s.maxAdded)) {
            for (const auto& c : cand) EXPECT_TRUE(texels.count(c.texel)) << "candidate texel " << c.texel << " skipped";
        }
        reports.push_back(r);
        if (pools) pools->push_back(now);
        first = false;
    }
    return reports;
}

TEST(VplPool, RandomSequenceKeepsEveryInvariant) {
    runRandomSequence(1, {48, 3, 7, false}, 1500);
    runRandomSequence(2, {16, 0, 16, true}, 500);
    runRandomSequence(3, {5, 4, 2, false}, 500);  // L > U: shrinks but stays consistent
    EXPECT_FALSE(HasFailure());
}

TEST(VplPool, DeterministicForASeed) {
    std::vector<std::vector<PooledVpl>> a, b;
    auto ra = runRandomSequence(9, {48, 3, 7, false}, 300, &a);
    auto rb = runRandomSequence(9, {48, 3, 7, false}, 300, &b);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t f = 0; f < a.size(); ++f) {
        EXPECT_EQ(ra[f].addedSlots, rb[f].addedSlots);
        EXPECT_EQ(ra[f].meanAge, rb[f].meanAge);
        ASSERT_EQ(a[f].size(), b[f].size());
        for (std::size_t i = 0; i < a[f].size(); ++i) {
            EXPECT_EQ(a[f][i].id, b[f][i].id);
            EXPECT_EQ(a[f][i].slot, b[f][i].slot);
            EXPECT_EQ(a[f][i].vpl.position, b[f][i].vpl.position);
        }
    }
}

// ---------------------------------------------------------------------------
// rsmTexelOf

// Every lit texel's own point maps back to that texel, for an orthographic
// (directional) and a perspective (spot) light: the pool's VPLs drawn this
// frame are valid this frame.
TEST(RsmTexelOf, EveryTexelsOwnPointMapsBackToIt) {
    for (const glm::mat4& view : {orthoTopDown(), spot({0.3f, -0.2f, 3.f}, {0, 0, 0}, 70.f)}) {
        RsmData rsm = castRsm({view}, 32, {kFloor}, whiteFlux);
        for (int t = 0; t < rsm.texelCount(); ++t) {
            ASSERT_EQ(rsm.position[t].w, 1.f);
            EXPECT_EQ(vpl::rsmTexelOf(rsm, glm::vec3(rsm.position[t]), glm::vec3(rsm.normal[t])), t);
        }
    }
}

// Points on the floor at arbitrary positions (not texel centres), seen by a
// spot, including a grazing one (light 0.6 above the floor, 4 away: 8 degrees
// at the centre), where a texel's footprint on the floor is long and thin.
TEST(RsmTexelOf, ArbitraryPointsOnTheLitPlaneAreValidEvenAtGrazingAngles) {
    struct Case {
        glm::mat4 view;
        const char* name;
    } cases[] = {{orthoTopDown(), "ortho"},
                 {spot({0.3f, -0.2f, 3.f}, {0, 0, 0}, 70.f), "spot"},
                 {spot({0.f, -4.f, 0.6f}, {0, 0, 0}, 40.f, {0, 0, 1}), "grazing"}};
    for (const Case& c : cases) {
        RsmData rsm = castRsm({c.view}, 64, {kFloor}, whiteFlux);
        TestRng rng{5};
        int inside = 0;
        for (int i = 0; i < 2000; ++i) {
            glm::vec3 p(float(rng.uniform() * 4 - 2), float(rng.uniform() * 4 - 2), 0.f);
            glm::vec4 clip = c.view * glm::vec4(p, 1.f);
            // Skip the outermost texel ring, where the point's texel may lie outside.
            const float m = clip.w * (1.f - 2.f / 64.f);
            if (!(clip.w > 0 && std::abs(clip.x) < m && std::abs(clip.y) < m)) continue;
            ++inside;
            int t = vpl::rsmTexelOf(rsm, p, {0, 0, 1});
            ASSERT_GE(t, 0) << c.name << " point " << p.x << " " << p.y;
        }
        EXPECT_GT(inside, 100) << c.name;
    }
}

// VPLs drawn under one pose stay valid under another that still lights their
// points (the pool's normal case), across a spot and a directional light.
TEST(RsmTexelOf, VplsFromAnEarlierPoseStayValidWhenStillLit) {
    glm::vec3 eyeA(0.5f, -0.5f, 2.5f), eyeB(-0.4f, 0.3f, 3.f);
    RsmData a = castRsm({spot(eyeA, {0, 0, 0}, 60.f)}, 64, {kFloor}, spotFlux(eyeA));
    RsmData b = castRsm({spot(eyeB, {0.1f, 0.f, 0.f}, 100.f)}, 64, {kFloor}, spotFlux(eyeB));
    int checked = 0;
    for (const Vpl& v : vpl::sampleVpls(a, 300, 1)) {
        glm::vec4 clip = b.clipFromWorld[0] * glm::vec4(v.position, 1.f);
        if (!(std::abs(clip.x) < 0.95f * clip.w && std::abs(clip.y) < 0.95f * clip.w)) continue;
        ++checked;
        int t = vpl::rsmTexelOf(b, v.position, v.normal);
        ASSERT_GE(t, 0);
        // The texel found is near the point (a texel of B at 3 units is ~0.1 wide).
        EXPECT_LT(glm::distance(glm::vec3(b.position[t]), v.position), 0.2f);
    }
    EXPECT_GT(checked, 250);
}

// An occluder (a 0.6 x 0.6 square at height 0.5) over the floor: floor points
// under it are hidden from the light, points on it and beside it are lit, and
// a point on its underside (a thin sheet's back face) is not lit.
TEST(RsmTexelOf, RejectsPointsHiddenBehindAnOccluder) {
    const Rect occluder{2, 0.5, {-0.3, -0.3}, {0.3, 0.3}};
    const glm::vec3 eye(0, 0, 3);
    for (const glm::mat4& view : {orthoTopDown(), spot(eye, {0, 0, 0}, 60.f)}) {
        RsmData rsm = castRsm({view}, 64, {kFloor, occluder}, whiteFlux);
        for (float x : {-0.25f, -0.1f, 0.f, 0.12f, 0.28f})
            for (float y : {-0.27f, 0.f, 0.2f}) {
                EXPECT_EQ(vpl::rsmTexelOf(rsm, {x, y, 0.f}, {0, 0, 1}), -1) << "floor under occluder " << x << " " << y;
                EXPECT_GE(vpl::rsmTexelOf(rsm, {x, y, 0.5f}, {0, 0, 1}), 0) << "occluder top " << x << " " << y;
                EXPECT_EQ(vpl::rsmTexelOf(rsm, {x, y, 0.5f}, {0, 0, -1}), -1) << "occluder underside";
            }
        // Beside the shadow (the perspective shadow reaches 0.36).
        for (glm::vec3 p : {glm::vec3(0.6f, 0, 0), glm::vec3(-0.5f, 0.5f, 0), glm::vec3(0, -0.8f, 0)})
            EXPECT_GE(vpl::rsmTexelOf(rsm, p, {0, 0, 1}), 0) << p.x << " " << p.y;
        // Slightly above the floor (0.5 texel) is still the floor; a point 0.05 below is not seen.
        EXPECT_GE(vpl::rsmTexelOf(rsm, {0.7f, 0.1f, 0.015f}, {0, 0, 1}), 0);
        EXPECT_EQ(vpl::rsmTexelOf(rsm, {0.7f, 0.1f, -0.2f}, {0, 0, 1}), -1);
    }
}

TEST(RsmTexelOf, RejectsPointsOutsideTheViewsAndUnlitPoints) {
    const glm::vec3 eye(0, 0, 3);
    // Lit only where x < 0.5: the spot's cone edge, or a black floor beyond it.
    FluxFn cone = [](const glm::vec3& p, const glm::vec3&, const glm::vec3&) {
        return p.x < 0.5f ? glm::vec3(1.f) : glm::vec3(0.f);
    };
    RsmData rsm = castRsm({spot(eye, {0, 0, 0}, 60.f)}, 64, {kFloor}, cone);
    EXPECT_GE(vpl::rsmTexelOf(rsm, {0.2f, 0.3f, 0.f}, {0, 0, 1}), 0);
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {0.9f, 0.3f, 0.f}, {0, 0, 1}), -1) << "zero flux";
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {5.f, 0.f, 0.f}, {0, 0, 1}), -1) << "outside the frustum";
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {0.f, 0.f, 4.f}, {0, 0, 1}), -1) << "behind the light";
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(vpl::rsmTexelOf(rsm, {nan, 0.f, 0.f}, {0, 0, 1}), -1);

    RsmData ortho = castRsm({orthoTopDown()}, 32, {kFloor}, whiteFlux);
    EXPECT_EQ(vpl::rsmTexelOf(ortho, {1.5f, 0.f, 0.f}, {0, 0, 1}), -1) << "outside the ortho box";
    // A facing-away normal is unlit by this texel (back of a sheet).
    EXPECT_EQ(vpl::rsmTexelOf(ortho, {0.1f, 0.1f, 0.f}, {0, 0, -1}), -1);
    // A zero normal skips the normal checks.
    EXPECT_GE(vpl::rsmTexelOf(ortho, {0.1f, 0.1f, 0.f}, {0, 0, 0}), 0);
}

// A point light inside a box, as a 6-face cube RSM: points anywhere on the
// walls (edges and corners included, where faces meet) are valid and map to
// a texel near them; points beyond a wall are hidden by it.
TEST(RsmTexelOf, CubeRsmFindsTheFaceThatSeesThePoint) {
    RsmData rsm = castRsm(cubeFaces({0.1f, -0.2f, 0.05f}), 32, boxWalls(), whiteFlux);
    for (int t = 0; t < rsm.texelCount(); ++t) ASSERT_EQ(rsm.position[t].w, 1.f) << t;
    TestRng rng{8};
    std::vector<int> hitsPerLayer(6, 0);
    for (int i = 0; i < 3000; ++i) {
        const int axis = rng.below(3);
        const float side = rng.below(2) ? 1.f : -1.f;
        glm::vec3 p(float(rng.uniform() * 2 - 1), float(rng.uniform() * 2 - 1), float(rng.uniform() * 2 - 1));
        if (i % 10 == 0) p[(axis + 1) % 3] = rng.below(2) ? 1.f : -1.f;  // on an edge
        p[axis] = side;
        glm::vec3 n(0.f);
        n[axis] = -side;  // inward
        int t = vpl::rsmTexelOf(rsm, p, n);
        ASSERT_GE(t, 0) << p.x << " " << p.y << " " << p.z;
        EXPECT_LT(glm::distance(glm::vec3(rsm.position[t]), p), 0.3f);
        hitsPerLayer[t / (32 * 32)]++;
        // Beyond the wall: hidden.
        glm::vec3 beyond = p;
        beyond[axis] = side * 1.3f;
        EXPECT_EQ(vpl::rsmTexelOf(rsm, beyond, n), -1);
    }
    for (int l = 0; l < 6; ++l) EXPECT_GT(hitsPerLayer[l], 100) << "layer " << l;
    for (const glm::vec3& corner : {glm::vec3(1, 1, 1), glm::vec3(-1, 1, -1), glm::vec3(1, -1, -1)})
        EXPECT_GE(vpl::rsmTexelOf(rsm, corner * 0.999f, {0, 0, 0}), 0) << "corner";
}

// The light moves: a pooled VPL's point is now seen by another texel index.
// validatePool rewrites vpl.texel to it (and marks lost points invalid), so
// update's duplicate check skips a candidate on that texel instead of
// comparing indices of two different RSMs.
TEST(RsmTexelOf, ValidatePoolMakesTexelsCurrentForTheDuplicateCheck) {
    RsmData a = castRsm({orthoTopDown()}, 16, {kFloor}, whiteFlux);
    glm::mat4 shifted = glm::ortho(-1.f, 1.f, -1.f, 1.f, 1.f, 20.f) *
                        glm::lookAt(glm::vec3(0.5f, 0, 10), glm::vec3(0.5f, 0, 0), glm::vec3(0, 1, 0));
    RsmData b = castRsm({shifted}, 16, {kFloor}, whiteFlux);
    VplPool pool({8, 0, 8, false});
    std::vector<Vpl> c;
    for (int t : {0, 100, 200}) c.push_back(Vpl{glm::vec3(a.position[t]), {0, 0, 1}, glm::vec3(1.f), t});
    pool.update({}, c, true);
    std::vector<bool> valid = vpl::validatePool(b, pool.vpls());
    // Texel 0 (x = -0.94) is outside the shifted view; the others moved 4 columns left.
    EXPECT_EQ(valid, (std::vector<bool>{false, true, true}));
    EXPECT_EQ(pool.vpls()[0].vpl.texel, -1);
    EXPECT_EQ(pool.vpls()[1].vpl.texel, 96);
    EXPECT_EQ(pool.vpls()[2].vpl.texel, 196);
    std::vector<Vpl> again = {Vpl{glm::vec3(b.position[96]), {0, 0, 1}, glm::vec3(1.f), 96},
                              Vpl{glm::vec3(b.position[100]), {0, 0, 1}, glm::vec3(1.f), 100}};
    auto r = pool.update(valid, again, true);
    EXPECT_EQ(r.addedSlots.size(), 1u);  // 96 is held; 100 is a new point
    EXPECT_EQ(pool.vpls().back().vpl.texel, 100);
}

TEST(RsmTexelOf, InconsistentRsmThrows) {
    RsmData rsm = castRsm({orthoTopDown()}, 8, {kFloor}, whiteFlux);
    rsm.clipFromWorld.clear();
    EXPECT_THROW(vpl::rsmTexelOf(rsm, {0, 0, 0}, {0, 0, 1}), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// reweightPool

// Per-stratum luminance and coverage, computed here without the library's
// helpers beyond the documented stratum layout.
struct Strata {
    std::vector<double> lum;
    std::vector<int> pooled;
};

Strata strataOf(const RsmData& rsm, const std::vector<int>& texels, int cells) {
    Strata s;
    s.lum.assign(std::size_t(rsm.layers * cells * cells), 0.0);
    s.pooled.assign(s.lum.size(), 0);
    auto stratum = [&](int t) {
        int l = t / (rsm.size * rsm.size), y = (t / rsm.size) % rsm.size, x = t % rsm.size;
        return (l * cells + y * cells / rsm.size) * cells + x * cells / rsm.size;
    };
    for (int t = 0; t < rsm.texelCount(); ++t)
        if (rsm.position[t].w == 1.f) s.lum[stratum(t)] += luminance(rsm.flux[t]);
    for (int t : texels)
        if (t >= 0) s.pooled[stratum(t)]++;
    for (int t = 0; t < rsm.texelCount(); ++t) EXPECT_EQ(vpl::stratumOf(rsm, t, cells), stratum(t));
    return s;
}

// A pool drawn under one spot pose with few VPLs (so many strata are empty),
// validated and reweighted under another.
struct TwoPoses {
    RsmData a, b;
    std::vector<PooledVpl> pool;
};

TwoPoses twoPoses(int vpls, int size = 64) {
    TwoPoses out;
    glm::vec3 eyeA(0.5f, -0.5f, 2.5f), eyeB(-0.2f, 0.4f, 2.f);
    out.a = castRsm({spot(eyeA, {0, 0, 0}, 70.f)}, size, {kFloor}, spotFlux(eyeA));
    out.b = castRsm({spot(eyeB, {0.2f, 0.f, 0.f}, 70.f)}, size, {kFloor}, spotFlux(eyeB));
    VplPool pool({vpls, 0, vpls, false});
    pool.update({}, vpl::sampleVpls(out.a, vpls, 4), true);
    out.pool = pool.vpls();
    return out;
}

TEST(ReweightPool, PoolCarriesExactlyTheCoveredStrataAndTheMaskIsTheRest) {
    for (int cells : {1, 4, 8, 64}) {
        TwoPoses s = twoPoses(40);
        std::vector<int> texels = vpl::rsmTexelsOf(s.b, s.pool);
        int validCount = 0;
        for (int t : texels) validCount += t >= 0;
        ASSERT_GT(validCount, 10) << "poses must share lit floor";
        ASSERT_LT(validCount, 40) << "some VPLs must fall outside the new view";
        auto holes = vpl::reweightPool(s.b, s.pool, texels, cells);
        Strata st = strataOf(s.b, texels, cells);
        double covered = 0;
        for (std::size_t k = 0; k < st.lum.size(); ++k)
            if (st.pooled[k]) covered += st.lum[k];
        const double total = totalLuminance(s.b);
        EXPECT_NEAR(totalLuminance(s.pool), covered, 1e-5 * total) << cells;
        ASSERT_EQ(holes.size(), std::size_t(s.b.texelCount()));
        for (int t = 0; t < s.b.texelCount(); ++t) {
            const int k = vpl::stratumOf(s.b, t, cells);
            EXPECT_EQ(holes[t], st.pooled[k] == 0 && st.lum[k] > 0 ? 1 : 0) << "texel " << t;
        }
        // Pool plus unpooled VPLs drawn in the holes carry the whole RSM.
        auto fresh = vpl::sampleVpls(s.b, 16, 2, holes);
        EXPECT_NEAR(totalLuminance(s.pool) + totalLuminance(fresh), total, 1e-5 * total) << cells;
        for (std::size_t i = 0; i < s.pool.size(); ++i) {
            EXPECT_EQ(s.pool[i].vpl.texel, texels[i]);
            if (texels[i] < 0) {
                EXPECT_EQ(s.pool[i].vpl.flux, glm::vec3(0.f));
            }
            else expectSameColour(s.pool[i].vpl.flux, s.b.flux[texels[i]]);
        }
    }
}

// One stratum, all VPLs valid (same pose): the weights reproduce the RSM's
// total and each VPL's share follows its texel's current luminance.
TEST(ReweightPool, SharesWithinAStratumFollowCurrentTexelFlux) {
    RsmData rsm = flatRsm(4, 1, [](int t) { return glm::vec3(float(t + 1)); });
    std::vector<PooledVpl> pool(2);
    std::vector<int> texels = {3, 12};  // luminance 4 and 13; total 136
    auto holes = vpl::reweightPool(rsm, pool, texels, 1);
    EXPECT_NEAR(luminance(pool[0].vpl.flux), 136.0 * 4 / 17, 1e-4);
    EXPECT_NEAR(luminance(pool[1].vpl.flux), 136.0 * 13 / 17, 1e-4);
    for (auto h : holes) EXPECT_EQ(h, 0);
    // No pooled VPL at all: everything is a hole, nothing to weight.
    std::vector<PooledVpl> none;
    holes = vpl::reweightPool(rsm, none, {}, 2);
    for (auto h : holes) EXPECT_EQ(h, 1);
}

TEST(ReweightPool, BadArgumentsThrow) {
    RsmData rsm = flatRsm(4, 1, [](int) { return glm::vec3(1.f); });
    std::vector<PooledVpl> pool(2);
    EXPECT_THROW(vpl::reweightPool(rsm, pool, {0}, 2), std::invalid_argument);
    EXPECT_THROW(vpl::reweightPool(rsm, pool, {0, 16}, 2), std::invalid_argument);
    EXPECT_THROW(vpl::reweightPool(rsm, pool, {0, 1}, 0), std::invalid_argument);
}

// Irradiance at x (normal n) from a VPL by the method's formula with the
// Lambertian 1/pi, no visibility (the floor cannot occlude itself).
double irradiance(const glm::dvec3& x, const glm::dvec3& n, const glm::dvec3& xp, const glm::dvec3& np, double lum) {
    glm::dvec3 d = x - xp;
    double d2 = glm::dot(d, d);
    return lum * std::max(0.0, glm::dot(np, d)) * std::max(0.0, glm::dot(n, -d)) / (3.14159265358979 * d2 * d2);
}

// The full pooled frame loop over a spot circling the scene for 60 frames:
// the indirect light the pool plus unpooled VPLs estimate at probe points
// above the floor stays close to the exact sum over all RSM texels as the
// pool ages (the image does not brighten or darken), with an error within
// twice that of drawing the same number of VPLs fresh each frame (measured:
// rms 7.4% vs 4.7%, mean ratio 1.011; the pool trades some noise for its
// VPLs' visibility). Probes sit 0.6-0.9 above
// the floor, more than the VPL spacing (~0.35), so single VPLs passing under
// a probe do not dominate; 8 independent runs average out the pool's
// frame-to-frame correlation. Sensitivity (100 runs): cells 1 and 2 drift to
// 1.12 and 1.16; 8 cells, 1.012; 16 cells, 1.004.
TEST(ReweightPool, AgingPoolKeepsTheEnergyOfTheCurrentRsm) {
    const int size = 64, cells = 8, pooled = 96, unpooled = 32, frames = 60, runs = 8;
    const glm::dvec3 probes[] = {{0, 0, 0.6}, {0.5, -0.4, 0.7}, {-0.6, 0.5, 0.9}};
    const glm::dvec3 down(0, 0, -1);
    double sumPool = 0, sumFresh = 0, meanRatio = 0, meanFresh = 0;
    const double samples = double(runs) * frames * 3;
    for (int run = 0; run < runs; ++run) {
        VplPool pool({pooled, 2, 8, false});
        const std::uint64_t seed = std::uint64_t(run) * 100000u;
        for (int f = 0; f < frames; ++f) {
            const float a = 0.05f * float(f);
            glm::vec3 eye(0.8f * std::cos(a), 0.8f * std::sin(a), 2.2f);
            RsmData rsm = castRsm({spot(eye, {0, 0, 0}, 80.f)}, size, {kFloor}, spotFlux(eye));
            std::vector<bool> valid = vpl::validatePool(rsm, pool.vpls());
            pool.update(valid, vpl::sampleVpls(rsm, 2 * pooled, seed + 1000 + f), f > 0);
            std::vector<int> texels = vpl::rsmTexelsOf(rsm, pool.vpls());
            for (std::size_t i = 0; i < texels.size(); ++i) ASSERT_EQ(texels[i], pool.vpls()[i].vpl.texel);
            auto holes = vpl::reweightPool(rsm, pool.vpls(), texels, cells);
            auto fresh = vpl::sampleVpls(rsm, unpooled, seed + 5000 + f, holes);
            auto plain = vpl::sampleVpls(rsm, pooled + unpooled, seed + 9000 + f);
            ASSERT_NEAR(totalLuminance(pool.vpls()) + totalLuminance(fresh), totalLuminance(rsm),
                        1e-5 * totalLuminance(rsm));
            for (const auto& x : probes) {
                double exact = 0, est = 0, plainEst = 0;
                for (int t = 0; t < rsm.texelCount(); ++t)
                    if (rsm.position[t].w == 1.f)
                        exact += irradiance(x, down, glm::vec3(rsm.position[t]), glm::vec3(rsm.normal[t]),
                                            luminance(rsm.flux[t]));
                for (const auto& p : pool.vpls())
                    est += irradiance(x, down, p.vpl.position, p.vpl.normal, luminance(p.vpl.flux));
                for (const auto& v : fresh) est += irradiance(x, down, v.position, v.normal, luminance(v.flux));
                for (const auto& v : plain) plainEst += irradiance(x, down, v.position, v.normal, luminance(v.flux));
                sumPool += (est / exact - 1) * (est / exact - 1);
                sumFresh += (plainEst / exact - 1) * (plainEst / exact - 1);
                meanRatio += est / exact / samples;
                meanFresh += plainEst / exact / samples;
            }
        }
    }
    const double rmsPool = std::sqrt(sumPool / samples), rmsFresh = std::sqrt(sumFresh / samples);
    std::printf("aging pool: rms error %.4f (fresh sampling %.4f), mean ratio %.4f (fresh %.4f)\n", rmsPool,
                rmsFresh, meanRatio, meanFresh);
    EXPECT_NEAR(meanRatio, 1.0, 0.03) << "the pool brightens or darkens as it ages";
    EXPECT_LT(rmsPool, 2 * rmsFresh);
}

// ---------------------------------------------------------------------------
// stepPool: one pooled frame as the renderer runs it

TEST(StepPool, UncoveredTexelsAreTheStrataWithoutAValidPooledVpl) {
    RsmData rsm = flatRsm(8, 1, [](int) { return glm::vec3(1.f); });
    std::vector<PooledVpl> pool(2);
    pool[0].vpl.texel = 0;           // stratum (0, 0) of 2 x 2
    pool[1].vpl.texel = 8 * 8 - 1;   // stratum (1, 1), but invalid below
    const auto mask = vpl::uncoveredTexels(rsm, pool, {true, false}, 2);
    for (int t = 0; t < rsm.texelCount(); ++t)
        EXPECT_EQ(mask[t], vpl::stratumOf(rsm, t, 2) == 0 ? 0 : 1) << "texel " << t;
    EXPECT_THROW(vpl::uncoveredTexels(rsm, pool, {true}, 2), std::invalid_argument);
    EXPECT_THROW(vpl::uncoveredTexels(rsm, pool, {true, true}, 0), std::invalid_argument);
}

TEST(StepPool, StaticLightGivesIdenticalFramesAndAllLightIsCarried) {
    const glm::vec3 eye(0.3f, -0.2f, 2.f);
    RsmData rsm = castRsm({spot(eye, {0, 0, 0}, 70.f)}, 32, {kFloor}, spotFlux(eye));
    VplPool pool({64, 2, 8, false});
    const vpl::PoolStepSettings settings{16, 4, 7};
    vpl::PoolStep first = vpl::stepPool(pool, rsm, false, 0, settings);
    EXPECT_EQ(int(first.report.addedSlots.size()), 64);
    EXPECT_NEAR(first.pooledLuminance + totalLuminance(first.unpooled), totalLuminance(rsm), 1e-5 * totalLuminance(rsm));
    const auto before = pool.vpls();
    vpl::PoolStep second = vpl::stepPool(pool, rsm, false, 1, settings);
    EXPECT_TRUE(second.report.addedSlots.empty());
    EXPECT_EQ(second.report.removedAged + second.report.removedOccluded, 0);
    ASSERT_EQ(pool.vpls().size(), before.size());
    for (std::size_t i = 0; i < before.size(); ++i) {
        EXPECT_EQ(pool.vpls()[i].id, before[i].id);
        EXPECT_EQ(pool.vpls()[i].vpl.flux, before[i].vpl.flux);
    }
    ASSERT_EQ(second.unpooled.size(), first.unpooled.size());
    for (std::size_t i = 0; i < first.unpooled.size(); ++i) EXPECT_EQ(second.unpooled[i].position, first.unpooled[i].position);
}

// The spot of the aging test above circles for 60 frames. Without drawing
// candidates from uncovered strata first, retirement thins the pool where the
// light has been longest and the unpooled VPLs (no visibility) carry a
// growing share: measured here, the pooled VPLs' share of the light falls to
// 0.66 by frame 59 with candidates drawn from the whole RSM, and stays above
// 0.91 with stepPool (printed below). Energy is carried exactly either way,
// and the irradiance at the aging test's probes stays unbiased (mean ratio
// to the exact sum 1.007 here; drawing strata first does not change the
// distribution inside a stratum).
TEST(StepPool, MovingLightKeepsThePoolCoveringTheLight) {
    const int size = 64, pooled = 96, unpooled = 32, frames = 60, cells = 8;
    const glm::dvec3 probes[] = {{0, 0, 0.6}, {0.5, -0.4, 0.7}, {-0.6, 0.5, 0.9}};
    VplPool pool({pooled, 2, 8, false});
    VplPool plainPool({pooled, 2, 8, false});
    double minShare = 1, plainLast = 0, meanRatio = 0;
    for (int f = 0; f < frames; ++f) {
        const float a = 0.05f * float(f);
        glm::vec3 eye(0.8f * std::cos(a), 0.8f * std::sin(a), 2.2f);
        RsmData rsm = castRsm({spot(eye, {0, 0, 0}, 80.f)}, size, {kFloor}, spotFlux(eye));
        const vpl::PoolStep step = vpl::stepPool(pool, rsm, f > 0, f, {unpooled, cells, 11});
        ASSERT_NEAR(step.pooledLuminance + totalLuminance(step.unpooled), totalLuminance(rsm), 1e-5 * totalLuminance(rsm));
        ASSERT_LE(int(step.report.addedSlots.size()), f == 0 ? pooled : 8);
        if (f >= 10) minShare = std::min(minShare, step.pooledLuminance / step.totalLuminance);
        for (const auto& x : probes) {
            double exact = 0, est = 0;
            for (int t = 0; t < rsm.texelCount(); ++t)
                if (rsm.position[t].w == 1.f)
                    exact += irradiance(x, {0, 0, -1}, glm::vec3(rsm.position[t]), glm::vec3(rsm.normal[t]),
                                        luminance(rsm.flux[t]));
            for (const auto& p : pool.vpls()) est += irradiance(x, {0, 0, -1}, p.vpl.position, p.vpl.normal, luminance(p.vpl.flux));
            for (const auto& v : step.unpooled) est += irradiance(x, {0, 0, -1}, v.position, v.normal, luminance(v.flux));
            meanRatio += est / exact / (3.0 * frames);
        }

        // The same frame with candidates from the whole RSM only.
        const auto valid = vpl::validatePool(rsm, plainPool.vpls());
        plainPool.update(valid, vpl::sampleVpls(rsm, pooled, 11 + 1000 * std::uint64_t(f)), f > 0);
        std::vector<int> texels;
        for (const auto& p : plainPool.vpls()) texels.push_back(p.vpl.texel);
        vpl::reweightPool(rsm, plainPool.vpls(), texels, cells);
        plainLast = totalLuminance(plainPool.vpls()) / totalLuminance(rsm);
    }
    std::printf("pooled share of the light, frames 10-59: min %.3f (whole-RSM candidates at frame 59: %.3f); "
                "probe irradiance mean ratio %.4f\n", minShare, plainLast, meanRatio);
    EXPECT_NEAR(meanRatio, 1.0, 0.03);
    EXPECT_GT(minShare, 0.85);
    EXPECT_GT(minShare, plainLast + 0.2);
}

// A spot sliding across the inside of a box with a red floor and grey walls:
// probes near the walls and the floor see light from surfaces of both
// colours and orientations, which a floor-only scene cannot show. Averaged
// over 40 runs, pooled plus unpooled VPLs stay within 1% of the exact sum at
// every frame (measured 0.991-1.003 at every 4th frame). Without birthDensity
// (weights by current texel flux alone) this setup stays within 1% too; in a
// paired GPU experiment on two_rooms (12 seeds) an aged pool's green and blue
// fell to 0.91 of a fresh pool's after 20 frames without it and 0.94 with it,
// both within that experiment's noise of a few percent.
TEST(StepPool, SweepInsideAColouredBoxStaysUnbiased) {
    const int size = 64, pooled = 112, unpooled = 16, frames = 40, runs = 40;
    struct Probe {
        glm::dvec3 x, n;
    };
    const Probe probes[] = {{{-0.9, 0.2, -0.3}, {1, 0, 0}}, {{0.9, -0.4, 0.1}, {-1, 0, 0}}, {{0.1, 0.9, -0.5}, {0, -1, 0}},
                            {{0.3, -0.2, 0.9}, {0, 0, -1}}, {{-0.4, 0.3, -0.6}, {0, 0, 1}}};
    auto boxFlux = [](const glm::vec3& eye) -> FluxFn {
        return [eye](const glm::vec3& p, const glm::vec3& n, const glm::vec3&) {
            const glm::vec3 toLight = eye - p;
            const float cosine = std::max(0.f, glm::dot(n, glm::normalize(toLight)));
            const glm::vec3 albedo = p.z < -0.999f ? glm::vec3(0.8f, 0.1f, 0.1f) : glm::vec3(0.6f);
            return albedo * cosine / glm::dot(toLight, toLight);
        };
    };
    std::vector<double> ratio(frames, 0.0);
    for (int run = 0; run < runs; ++run) {
        VplPool pool({pooled, 2, 8, false});
        for (int f = 0; f < frames; ++f) {
            const glm::vec3 eye(-0.5f + 0.025f * float(f), 0.1f, 0.9f);
            RsmData rsm = castRsm({spot(eye, eye - glm::vec3(0, 0, 1), 110.f)}, size, boxWalls(), boxFlux(eye));
            const vpl::PoolStep step = vpl::stepPool(pool, rsm, f > 0, f, {unpooled, 8, std::uint64_t(run) * 1000});
            double exact = 0, est = 0;
            for (const Probe& pr : probes) {
                for (int t = 0; t < rsm.texelCount(); ++t)
                    if (rsm.position[t].w == 1.f)
                        exact += irradiance(pr.x, pr.n, glm::vec3(rsm.position[t]), glm::vec3(rsm.normal[t]),
                                            luminance(rsm.flux[t]));
                for (const auto& p : pool.vpls())
                    est += irradiance(pr.x, pr.n, p.vpl.position, p.vpl.normal, luminance(p.vpl.flux));
                for (const auto& v : step.unpooled) est += irradiance(pr.x, pr.n, v.position, v.normal, luminance(v.flux));
            }
            ratio[f] += est / exact / runs;
        }
    }
    for (int f = 0; f < frames; ++f) EXPECT_NEAR(ratio[f], 1.0, 0.015) << "frame " << f;
}

// texelArea: a top-down orthographic view of the floor sees (2 / size)^2 per
// texel; a perspective view at an angle sees footprint^2 / cos.
TEST(RsmTexelOf, TexelAreaMatchesTheGeometry) {
    RsmData ortho = castRsm({orthoTopDown()}, 16, {kFloor}, whiteFlux);
    EXPECT_NEAR(vpl::texelArea(ortho, 5 * 16 + 7), (2.0 / 16) * (2.0 / 16), 1e-6);
    const glm::vec3 eye(0, -2, 2);  // 45 degrees above the floor, looking at the origin
    RsmData persp = castRsm({spot(eye, {0, 0, 0}, 20.f)}, 32, {kFloor}, whiteFlux);
    const int centre = 16 * 32 + 16;
    const double dist = glm::length(glm::vec3(persp.position[centre]) - eye);
    const double footprint = 2.0 * dist * std::tan(glm::radians(10.0)) / 32;
    EXPECT_NEAR(vpl::texelArea(persp, centre), footprint * footprint / std::cos(glm::radians(45.0)),
                0.05 * footprint * footprint);
    RsmData empty = castRsm({orthoTopDown()}, 4, {}, whiteFlux);
    EXPECT_EQ(vpl::texelArea(empty, 3), 0.0);
}

}  // namespace
