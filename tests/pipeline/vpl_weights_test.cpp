// reweightPool and stepPool: the stratified weights that keep a pool's energy
// equal to the current RSM's, and one pooled frame as the renderer runs it,
// on synthetic RSMs (tests/synthetic_rsm.h).
#include "pipeline/vpl_lights.h"
#include "synthetic_rsm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

using namespace rsmtest;

namespace {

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

}  // namespace
