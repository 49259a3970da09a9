// VPLs from every light that is on: the budget's split, and one pooled step
// over the lights' RSMs. See vpl_lights.h for the contracts.
#include "pipeline/vpl_lights.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace vpl {

namespace {

constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ull;

void checkLights(const std::vector<LightRsm>& lights, const char* who) {
    int last = -1;
    for (const LightRsm& l : lights) {
        if (!l.rsm) throw std::invalid_argument(std::string(who) + ": light " + std::to_string(l.light) + " has no RSM");
        if (l.light <= last)
            throw std::invalid_argument(std::string(who) + ": light " + std::to_string(l.light) +
                                        " is negative, repeated or out of increasing order");
        last = l.light;
    }
}

// Entries of lists[0], lists[1], ... in turn: the first of each, then the second of each, ...
std::vector<Vpl> inTurn(const std::vector<std::vector<Vpl>>& lists) {
    std::vector<Vpl> out;
    std::size_t longest = 0;
    for (const auto& l : lists) longest = std::max(longest, l.size());
    for (std::size_t i = 0; i < longest; ++i)
        for (const auto& l : lists)
            if (i < l.size()) out.push_back(l[i]);
    return out;
}

std::vector<Vpl> tagged(std::vector<Vpl> vpls, int light) {
    for (Vpl& v : vpls) v.light = light;
    return vpls;
}

}  // namespace

std::vector<int> splitBudget(int total, const std::vector<double>& weights) {
    std::vector<int> out(weights.size(), 0);
    double sum = 0;
    for (double w : weights)
        if (w > 0 && std::isfinite(w)) sum += w;
    if (total <= 0 || !(sum > 0) || !std::isfinite(sum)) return out;
    std::vector<double> remainder(weights.size(), -1.0);
    int given = 0;
    for (std::size_t i = 0; i < weights.size(); ++i) {
        if (!(weights[i] > 0 && std::isfinite(weights[i]))) continue;
        const double exact = double(total) * weights[i] / sum;
        out[i] = int(std::floor(exact));
        remainder[i] = exact - out[i];
        given += out[i];
    }
    std::vector<std::size_t> order(weights.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return remainder[a] > remainder[b]; });
    for (std::size_t k = 0; given < total && k < order.size(); ++k)
        if (remainder[order[k]] >= 0) {
            ++out[order[k]];
            ++given;
        }
    return out;
}

BudgetSplit splitKeepingFlux(int total, const std::vector<double>& weights, std::uint64_t seed) {
    BudgetSplit out;
    out.scale.assign(weights.size(), 1.f);
    double sum = 0;
    for (double w : weights)
        if (w > 0 && std::isfinite(w)) sum += w;
    if (total <= 0 || !(sum > 0) || !std::isfinite(sum)) {
        out.counts.assign(weights.size(), 0);
        return out;
    }
    // The lights due less than one VPL become one entry (the last) of the split.
    std::vector<double> entries;
    std::vector<std::size_t> small;
    double smallSum = 0;
    for (std::size_t i = 0; i < weights.size(); ++i) {
        const bool positive = weights[i] > 0 && std::isfinite(weights[i]);
        const bool due = positive && double(total) * weights[i] / sum >= 1.0;
        entries.push_back(due ? weights[i] : 0.0);
        if (positive && !due) {
            small.push_back(i);
            smallSum += weights[i];
        }
    }
    if (small.empty()) {
        out.counts = splitBudget(total, weights);
        return out;
    }
    entries.push_back(smallSum);
    std::vector<int> counts = splitBudget(total, entries);
    int group = counts.back();
    counts.pop_back();
    if (group == 0) {
        // Due less than one VPL in all: it takes one from the light that has the
        // most (which still carries its own flux with the rest).
        const auto most = std::max_element(counts.begin(), counts.end());
        if (most == counts.end() || *most < 2) {
            out.counts = counts;
            return out;
        }
        --*most;
        group = 1;
    }
    out.counts = counts;
    // Systematic sampling: `group` evenly spaced points, offset u in [0, 1),
    // along the small lights' cumulative weight.
    const double u = double(splitmix64(seed ^ 0x5157u) >> 11) * 0x1p-53;
    double acc = 0;
    std::size_t k = 0;
    for (int j = 0; j < group; ++j) {
        const double at = (double(j) + u) / double(group) * smallSum;
        while (k + 1 < small.size() && acc + weights[small[k]] <= at) acc += weights[small[k++]];
        ++out.counts[small[k]];
    }
    for (std::size_t i : small)
        if (out.counts[i] > 0)
            out.scale[i] = float(smallSum * double(out.counts[i]) / (double(group) * weights[i]));
    return out;
}

std::uint64_t lightSeed(std::uint64_t seed, int light) {
    return light == 0 ? seed : splitmix64(seed ^ (kGolden * std::uint64_t(light)));
}

std::vector<int> shareByFlux(int total, const std::vector<LightRsm>& lights) {
    checkLights(lights, "shareByFlux");
    std::vector<double> flux;
    for (const LightRsm& l : lights) flux.push_back(usableFlux(*l.rsm));
    return splitBudget(total, flux);
}

std::vector<Vpl> sampleVplsOfLights(const std::vector<LightRsm>& lights, int total, std::uint64_t seed) {
    checkLights(lights, "sampleVplsOfLights");
    std::vector<double> flux;
    for (const LightRsm& l : lights) flux.push_back(usableFlux(*l.rsm));
    const BudgetSplit split = splitKeepingFlux(total, flux, seed);
    std::vector<Vpl> out;
    for (std::size_t k = 0; k < lights.size(); ++k) {
        auto vpls = tagged(sampleVpls(*lights[k].rsm, split.counts[k], lightSeed(seed, lights[k].light)), lights[k].light);
        for (Vpl& v : vpls) v.flux *= split.scale[k];
        out.insert(out.end(), vpls.begin(), vpls.end());
    }
    return out;
}

const std::vector<int>& PoolBudget::update(const std::vector<LightRsm>& lights, int lightCount, int capacity) {
    checkLights(lights, "PoolBudget::update");
    std::vector<int> on;
    for (const LightRsm& l : lights) on.push_back(l.light);
    // A light that is on with no share, whose RSM now reflects light (a spot that
    // turns into the scene, a light seen black at first), takes part again.
    bool unshared = false;
    for (const LightRsm& l : lights)
        unshared = unshared || ((l.light >= int(quota_.size()) || quota_[std::size_t(l.light)] == 0) &&
                                usableFlux(*l.rsm) > 0);
    if (on != on_ || capacity != capacity_ || int(quota_.size()) != lightCount || unshared) {
        quota_.assign(std::size_t(std::max(lightCount, 0)), 0);
        const std::vector<int> shares = shareByFlux(capacity, lights);
        for (std::size_t k = 0; k < lights.size(); ++k)
            if (lights[k].light < lightCount) quota_[std::size_t(lights[k].light)] = shares[k];
        on_ = on;
        capacity_ = capacity;
    }
    return quota_;
}

PoolStep stepPool(VplPool& pool, const RsmData& rsm, bool lightMoved, int frame, const PoolStepSettings& settings) {
    return stepPoolOfLights(pool, {{0, &rsm, lightMoved}}, {pool.settings().capacity}, frame, settings);
}

PoolStep stepPoolOfLights(VplPool& pool, const std::vector<LightRsm>& lights, const std::vector<int>& quota,
                          int frame, const PoolStepSettings& settings) {
    checkLights(lights, "stepPoolOfLights");
    int lightCount = int(quota.size());
    for (const LightRsm& l : lights) lightCount = std::max(lightCount, l.light + 1);
    for (const auto& p : pool.vpls()) lightCount = std::max(lightCount, p.vpl.light + 1);
    std::vector<int> entry(std::size_t(lightCount), -1);  // light -> its index in `lights`
    for (std::size_t k = 0; k < lights.size(); ++k) entry[std::size_t(lights[k].light)] = int(k);
    const auto quotaOf = [&](int light) { return std::size_t(light) < quota.size() ? quota[std::size_t(light)] : 0; };

    // Validate every pooled VPL against its own light's RSM (vpl.h's validatePool,
    // per light); the VPLs of a light that is off are lit no more.
    std::vector<PooledVpl>& vpls = pool.vpls();
    std::vector<bool> valid(vpls.size(), false);
    for (std::size_t i = 0; i < vpls.size(); ++i) {
        const int e = entry[std::size_t(vpls[i].vpl.light)];
        vpls[i].vpl.texel = e < 0 ? -1 : rsmTexelOf(*lights[std::size_t(e)].rsm, vpls[i].vpl.position, vpls[i].vpl.normal);
        valid[i] = vpls[i].vpl.texel >= 0;
    }
    // The valid VPLs of one light, for its strata.
    const auto validOf = [&](int light) {
        std::vector<bool> v(vpls.size());
        for (std::size_t i = 0; i < vpls.size(); ++i) v[i] = valid[i] && vpls[i].vpl.light == light;
        return v;
    };

    PoolStep step;
    const std::uint64_t frameSeed = settings.seed + kGolden * std::uint64_t(frame + 1);
    std::vector<std::vector<Vpl>> uncovered, anywhere;
    std::vector<bool> moved(std::size_t(lightCount), false);
    for (const LightRsm& l : lights) {
        const std::uint64_t seed = lightSeed(frameSeed, l.light);
        const std::vector<std::uint8_t> holes = uncoveredTexels(*l.rsm, vpls, validOf(l.light), settings.cells);
        uncovered.push_back(tagged(sampleVpls(*l.rsm, pool.settings().maxAdded, splitmix64(seed), holes), l.light));
        anywhere.push_back(tagged(sampleVpls(*l.rsm, quotaOf(l.light), seed), l.light));
        moved[std::size_t(l.light)] = l.moved;
    }
    std::vector<Vpl> candidates = inTurn(uncovered);
    const std::vector<Vpl> rest = inTurn(anywhere);
    candidates.insert(candidates.end(), rest.begin(), rest.end());
    std::vector<int> quotas(std::size_t(lightCount), 0);
    for (int l = 0; l < lightCount; ++l) quotas[std::size_t(l)] = quotaOf(l);
    step.report = pool.update(valid, candidates, moved, quotas);

    // Each light's VPLs re-weighted on its own RSM (survivors hold their current
    // texel, new VPLs the texel they were drawn from), and its unpooled VPLs
    // drawn from the holes its pooled ones leave.
    std::vector<std::vector<std::uint8_t>> holes(lights.size());
    std::vector<double> holeFlux(lights.size(), 0.0);
    for (std::size_t k = 0; k < lights.size(); ++k) {
        const LightRsm& l = lights[k];
        std::vector<std::size_t> mine;
        std::vector<PooledVpl> own;
        std::vector<int> texels;
        for (std::size_t i = 0; i < vpls.size(); ++i)
            if (vpls[i].vpl.light == l.light) {
                mine.push_back(i);
                own.push_back(vpls[i]);
                texels.push_back(vpls[i].vpl.texel);
            }
        holes[k] = reweightPool(*l.rsm, own, texels, settings.cells);
        for (std::size_t j = 0; j < mine.size(); ++j) vpls[mine[j]].vpl = own[j].vpl;
        holeFlux[k] = usableFlux(*l.rsm, holes[k]);
        step.totalLuminance += usableFlux(*l.rsm);
    }
    // The unpooled VPLs go where the holes' flux is, so that each carries about
    // as much as the others whichever light it comes from, as one draw over all
    // the lights' holes would (a share by the lights' whole flux gave one light's
    // unpooled VPLs twice another's flux on configs/sweeps/three_lights.yaml at
    // 64 VPLs; the images' errors differed within the seeds' spread:
    // docs/accuracy.md, "Every light bounces").
    // A light whose holes are due less than one VPL still has them lit
    // (splitKeepingFlux): with many lights (an environment's), a share by largest
    // remainder left most of them dark, and half the bounce was lost.
    const BudgetSplit unpooled = splitKeepingFlux(settings.unpooled, holeFlux, settings.seed);
    for (std::size_t k = 0; k < lights.size(); ++k) {
        const LightRsm& l = lights[k];
        auto fresh = tagged(sampleVpls(*l.rsm, unpooled.counts[k], lightSeed(settings.seed, l.light), holes[k]), l.light);
        for (Vpl& v : fresh) v.flux *= unpooled.scale[k];
        step.unpooled.insert(step.unpooled.end(), fresh.begin(), fresh.end());
    }
    for (const auto& p : vpls) step.pooledLuminance += luminance(p.vpl.flux);
    return step;
}

}  // namespace vpl
