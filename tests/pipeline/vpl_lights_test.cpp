// VPLs from every light (pipeline/vpl_lights.h): the budget's split, the pool's
// per-light rules (quotas, retirement of a moving light's own VPLs, a light
// turned off retiring only its VPLs), and each light's flux carried exactly,
// on synthetic RSMs (tests/synthetic_rsm.h).
#include "pipeline/vpl_lights.h"
#include "synthetic_rsm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

using namespace rsmtest;
using vpl::LightRsm;
using vpl::PoolBudget;
using vpl::PoolStep;
using vpl::PoolStepSettings;

namespace {

// A spot at `eye` over the floor, its flux scaled by `gain`.
RsmData spotRsm(const glm::vec3& eye, float gain, int size = 32) {
    const FluxFn base = spotFlux(eye);
    return castRsm({spot(eye, {0, 0, 0}, 70.f)}, size, {kFloor},
                   [&](const glm::vec3& p, const glm::vec3& n, const glm::vec3& r) { return gain * base(p, n, r); });
}

std::map<int, int> vplsPerLight(const std::vector<PooledVpl>& pool) {
    std::map<int, int> out;
    for (const auto& p : pool) ++out[p.vpl.light];
    return out;
}

double luminanceOfLight(const std::vector<PooledVpl>& pool, const std::vector<Vpl>& unpooled, int light) {
    double sum = 0;
    for (const auto& p : pool)
        if (p.vpl.light == light) sum += luminance(p.vpl.flux);
    for (const auto& v : unpooled)
        if (v.light == light) sum += luminance(v.flux);
    return sum;
}

std::set<std::uint64_t> idsOfLight(const std::vector<PooledVpl>& pool, int light) {
    std::set<std::uint64_t> out;
    for (const auto& p : pool)
        if (p.vpl.light == light) out.insert(p.id);
    return out;
}

}  // namespace

TEST(SplitBudget, SharesInProportionByLargestRemainderAndSumsToTheTotal) {
    EXPECT_EQ(vpl::splitBudget(10, {3, 1}), (std::vector<int>{8, 2}));  // 7.5, 2.5: the tie goes to the lower index
    EXPECT_EQ(vpl::splitBudget(7, {1, 1, 1}), (std::vector<int>{3, 2, 2}));
    EXPECT_EQ(vpl::splitBudget(5, {0, 2, -1}), (std::vector<int>{0, 5, 0}));
    EXPECT_EQ(vpl::splitBudget(5, {0, 0}), (std::vector<int>{0, 0}));
    EXPECT_EQ(vpl::splitBudget(0, {1, 2}), (std::vector<int>{0, 0}));
    EXPECT_EQ(vpl::splitBudget(4, {std::numeric_limits<double>::infinity(), 1}), (std::vector<int>{0, 4}));
    TestRng rng{5};
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<double> w(1 + rng.below(6));
        for (double& x : w) x = rng.uniform() < 0.2 ? 0.0 : rng.uniform();
        const int total = rng.below(300);
        const auto s = vpl::splitBudget(total, w);
        const bool any = std::any_of(w.begin(), w.end(), [](double x) { return x > 0; });
        EXPECT_EQ(std::accumulate(s.begin(), s.end(), 0), any ? total : 0);
        const double sum = std::accumulate(w.begin(), w.end(), 0.0);
        for (std::size_t i = 0; i < w.size() && any; ++i) EXPECT_LT(std::abs(s[i] - total * w[i] / sum), 1.0);
    }
}

// More lights than VPLs (an environment's many): the lights due less than one
// VPL share one entry of the split, their VPLs given by systematic sampling and
// scaled so that the group's whole flux is carried; lights due one or more keep
// splitBudget's counts and their own flux.
TEST(SplitKeepingFlux, CarriesEveryLightsFluxWhenThereAreMoreLightsThanVpls) {
    const auto same = vpl::splitKeepingFlux(10, {3, 1}, 7);
    EXPECT_EQ(same.counts, (std::vector<int>{8, 2}));
    EXPECT_EQ(same.scale, (std::vector<float>{1.f, 1.f}));
    TestRng rng{11};
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<double> w(1 + rng.below(40));
        for (double& x : w) x = rng.uniform() < 0.2 ? 0.0 : rng.uniform() * (rng.uniform() < 0.1 ? 20.0 : 1.0);
        const int total = 1 + rng.below(30);
        const auto s = vpl::splitKeepingFlux(total, w, std::uint64_t(trial));
        const double sum = std::accumulate(w.begin(), w.end(), 0.0);
        if (!(sum > 0)) continue;
        EXPECT_EQ(std::accumulate(s.counts.begin(), s.counts.end(), 0), total);
        // The flux the VPLs carry: each light's w over its count, times its scale, per VPL.
        double carried = 0;
        for (std::size_t i = 0; i < w.size(); ++i)
            if (s.counts[i] > 0) carried += w[i] * s.scale[i];
            else EXPECT_LT(total * w[i] / sum, 1.0) << "only a light due less than one VPL gets none";
        EXPECT_NEAR(carried, sum, 1e-6 * sum) << "trial " << trial;
    }
    // 64 equal lights, 16 VPLs: a quarter of them carry all the flux, 4x each.
    const auto env = vpl::splitKeepingFlux(16, std::vector<double>(64, 1.0), 3);
    EXPECT_EQ(std::count(env.counts.begin(), env.counts.end(), 1), 16);
    for (std::size_t i = 0; i < env.counts.size(); ++i)
        if (env.counts[i]) {
            EXPECT_FLOAT_EQ(env.scale[i], 4.f);
        }
}

TEST(VplLights, ThePoolIsSharedByFluxAndEveryLightsFluxIsCarried) {
    // Light 1 reflects three times light 0's flux; light 2 is off.
    const RsmData dim = spotRsm({0.4f, 0.1f, 2.f}, 1.f), bright = spotRsm({-0.5f, 0.2f, 2.2f}, 3.f);
    const double dimFlux = vpl::usableFlux(dim), brightFlux = vpl::usableFlux(bright);
    const std::vector<LightRsm> lights{{0, &dim, false}, {1, &bright, false}};
    PoolBudget budget;
    const std::vector<int> quota = budget.update(lights, 3, 80);
    EXPECT_EQ(quota, vpl::splitBudget(80, {dimFlux, brightFlux, 0.0}));
    EXPECT_NEAR(double(quota[1]) / quota[0], brightFlux / dimFlux, 0.1);
    EXPECT_EQ(quota[2], 0);

    VplPool pool({80, 2, 8, false});
    const PoolStep step = vpl::stepPoolOfLights(pool, lights, quota, 0, {20, 4, 3});
    auto held = vplsPerLight(pool.vpls());
    EXPECT_EQ(held[0], quota[0]);
    EXPECT_EQ(held[1], quota[1]);
    EXPECT_EQ(held.count(2), 0u);
    // Each light's pooled and unpooled VPLs carry its RSM's flux, and no more.
    EXPECT_NEAR(luminanceOfLight(pool.vpls(), step.unpooled, 0), dimFlux, 1e-5 * dimFlux);
    EXPECT_NEAR(luminanceOfLight(pool.vpls(), step.unpooled, 1), brightFlux, 1e-5 * brightFlux);
    EXPECT_NEAR(step.totalLuminance, dimFlux + brightFlux, 1e-5 * (dimFlux + brightFlux));
    // The unpooled VPLs go where the holes' flux is: each carries about the same
    // flux, whichever light it comes from (at most one VPL of rounding a light).
    ASSERT_EQ(step.unpooled.size(), 20u);
    const double mean = totalLuminance(step.unpooled) / 20.0;
    for (int light : {0, 1}) {
        int n = 0;
        double sum = 0;
        for (const auto& v : step.unpooled)
            if (v.light == light) ++n, sum += luminance(v.flux);
        ASSERT_GT(n, 1) << "light " << light;
        EXPECT_NEAR(sum / n / mean, 1.0, 1.0 / (n - 1)) << "light " << light << ", " << n << " unpooled VPLs";
    }
}

TEST(VplLights, ALightTurnedOffRetiresOnlyItsOwnVplsAndFreesItsShare) {
    const RsmData a = spotRsm({0.4f, 0.1f, 2.f}, 1.f), b = spotRsm({-0.5f, 0.2f, 2.2f}, 1.f);
    VplPool pool({64, 2, 8, false});
    PoolBudget budget;
    const PoolStepSettings settings{16, 4, 9};
    for (int f = 0; f < 3; ++f) {
        const std::vector<LightRsm> both{{0, &a, false}, {1, &b, false}};
        vpl::stepPoolOfLights(pool, both, budget.update(both, 2, 64), f, settings);
    }
    const auto before = pool.vpls();
    const auto idsA = idsOfLight(before, 0);
    const int heldB = vplsPerLight(before)[1];
    ASSERT_GT(heldB, 0);

    const std::vector<LightRsm> onlyA{{0, &a, false}};
    const std::vector<int> quota = budget.update(onlyA, 2, 64);
    EXPECT_EQ(quota, (std::vector<int>{64, 0}));  // the share freed goes to the light still on
    const PoolStep step = vpl::stepPoolOfLights(pool, onlyA, quota, 3, settings);
    EXPECT_EQ(step.report.removedOccluded, heldB);  // light 1's VPLs, all of them
    EXPECT_EQ(step.report.removedAged, 0);          // light 0 holds still: none of its own retire
    EXPECT_EQ(vplsPerLight(pool.vpls()).count(1), 0u);
    std::set<std::uint64_t> keptA;
    for (const auto& p : pool.vpls())
        if (idsA.count(p.id)) keptA.insert(p.id);
    EXPECT_EQ(keptA, idsA);
    // Its VPLs keep their slots (their shadow maps stay valid) and the pool refills at U.
    for (const auto& p : pool.vpls())
        for (const auto& q : before)
            if (p.id == q.id) EXPECT_EQ(p.slot, q.slot);
    EXPECT_EQ(int(step.report.addedSlots.size()), 8);
    EXPECT_NEAR(luminanceOfLight(pool.vpls(), step.unpooled, 0), vpl::usableFlux(a), 1e-5 * vpl::usableFlux(a));
}

TEST(VplLights, AMovingLightRetiresOnlyItsOwnVpls) {
    const RsmData still = spotRsm({0.4f, 0.1f, 2.f}, 1.f);
    VplPool pool({64, 3, 8, false});
    PoolBudget budget;
    const PoolStepSettings settings{16, 4, 2};
    std::set<std::uint64_t> stillIds;
    for (int f = 0; f < 8; ++f) {
        const RsmData moving = spotRsm({-0.5f + 0.03f * f, 0.2f, 2.2f}, 1.f);
        const std::vector<LightRsm> lights{{0, &still, false}, {1, &moving, f > 0}};
        const std::vector<int>& quota = budget.update(lights, 2, 64);
        if (f > 0) stillIds = idsOfLight(pool.vpls(), 0);
        const PoolStep step = vpl::stepPoolOfLights(pool, lights, quota, f, settings);
        if (f == 0) continue;
        const auto now = idsOfLight(pool.vpls(), 0);  // the still light lost none (it may add to its share)
        EXPECT_TRUE(std::includes(now.begin(), now.end(), stillIds.begin(), stillIds.end())) << "frame " << f;
        EXPECT_GE(step.report.removedAged + step.report.removedOccluded, 3) << "frame " << f;
        EXPECT_LE(vplsPerLight(pool.vpls())[1], quota[1]);
    }
}

TEST(VplLights, ALightTurnedOnTakesItsShareFromTheOthers) {
    const RsmData a = spotRsm({0.4f, 0.1f, 2.f}, 1.f), b = spotRsm({-0.5f, 0.2f, 2.2f}, 1.f);
    VplPool pool({64, 2, 8, false});
    PoolBudget budget;
    const PoolStepSettings settings{16, 4, 4};
    const std::vector<LightRsm> onlyA{{0, &a, false}};
    vpl::stepPoolOfLights(pool, onlyA, budget.update(onlyA, 2, 64), 0, settings);
    EXPECT_EQ(vplsPerLight(pool.vpls())[0], 64);

    const std::vector<LightRsm> both{{0, &a, false}, {1, &b, true}};
    const std::vector<int> quota = budget.update(both, 2, 64);
    EXPECT_EQ(quota[0] + quota[1], 64);
    const PoolStep step = vpl::stepPoolOfLights(pool, both, quota, 1, settings);
    EXPECT_EQ(vplsPerLight(pool.vpls())[0], quota[0]);  // light 0 gave back what exceeds its new share
    EXPECT_EQ(step.report.removedAged, 64 - quota[0]);
    EXPECT_EQ(vplsPerLight(pool.vpls())[1], 8);  // U a frame after the first fill
    EXPECT_NEAR(luminanceOfLight(pool.vpls(), step.unpooled, 1), vpl::usableFlux(b), 1e-5 * vpl::usableFlux(b));
}

TEST(VplLights, ALightSeenBlackAtFirstGetsAShareOnceItReflectsLight) {
    const RsmData lit = spotRsm({0.4f, 0.1f, 2.f}, 1.f), black = spotRsm({-0.5f, 0.2f, 2.2f}, 0.f);
    PoolBudget budget;
    EXPECT_EQ(budget.update({{0, &lit, false}, {1, &black, false}}, 2, 32), (std::vector<int>{32, 0}));
    const RsmData turned = spotRsm({-0.5f, 0.2f, 2.2f}, 1.f);
    const auto& quota = budget.update({{0, &lit, false}, {1, &turned, true}}, 2, 32);
    EXPECT_GT(quota[1], 0);
    EXPECT_EQ(quota[0] + quota[1], 32);
}

TEST(VplPool, QuotasCapEachLightAndAFullLightsCandidatesAreSkipped) {
    VplPool pool({10, 0, 10, false});
    std::vector<Vpl> candidates;
    for (int i = 0; i < 12; ++i) {
        Vpl v;
        v.texel = i;
        v.light = i % 2;
        candidates.push_back(v);
    }
    pool.update({}, candidates, std::vector<bool>{false, false}, {3, 7});
    const auto held = vplsPerLight(pool.vpls());
    EXPECT_EQ(held.at(0), 3);
    EXPECT_EQ(held.at(1), 6);  // six of light 1's candidates, then none left
    // Same texel, other light: not a duplicate.
    VplPool two({4, 0, 4, false});
    Vpl x;
    x.texel = 5;
    Vpl y = x;
    y.light = 1;
    two.update({}, {x, y, x}, std::vector<bool>{}, {});
    EXPECT_EQ(two.vpls().size(), 2u);
    EXPECT_THROW(two.update({true, true}, {}, std::vector<bool>{}, {-1}), std::invalid_argument);
    Vpl bad;
    bad.light = -2;
    EXPECT_THROW(two.update({true, true}, {bad}, std::vector<bool>{}, {}), std::invalid_argument);
}

TEST(VplLights, InconsistentLightsThrow) {
    const RsmData a = spotRsm({0.4f, 0.1f, 2.f}, 1.f);
    VplPool pool({8, 0, 8, false});
    EXPECT_THROW(vpl::stepPoolOfLights(pool, {{0, nullptr, false}}, {8}, 0, {}), std::invalid_argument);
    EXPECT_THROW(vpl::stepPoolOfLights(pool, {{1, &a, false}, {0, &a, false}}, {4, 4}, 0, {}), std::invalid_argument);
    EXPECT_THROW(vpl::sampleVplsOfLights({{0, nullptr, false}}, 2, 0), std::invalid_argument);
    const auto v = vpl::sampleVplsOfLights({{0, &a, false}, {3, &a, false}}, 7, 1);
    ASSERT_EQ(v.size(), 7u);
    EXPECT_EQ(v[0].light, 0);
    EXPECT_EQ(v[6].light, 3);
    EXPECT_NE(vpl::lightSeed(1, 3), 1u);
    EXPECT_EQ(vpl::lightSeed(1, 0), 1u);
}
