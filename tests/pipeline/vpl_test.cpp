// The VPL rules without a GPU: sampling VPLs from a synthetic RSM
// (tests/synthetic_rsm.h), and the buffer pool's per-frame bookkeeping.
// Validation against the light's current RSM: rsm_texel_test.cpp; the
// stratified weights and a whole pooled frame: vpl_weights_test.cpp.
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

}  // namespace
