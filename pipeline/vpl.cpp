// VPL sampling from the RSM, the buffer pool's per-frame rules, validation of
// pooled VPLs against the light's current RSM, and their stratified weights.
// See vpl.h for the contracts and ../shared/docs/method.md for the method.
#include "pipeline/vpl.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace vpl {

std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

namespace {

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite4(const glm::vec4& v) { return finite3(glm::vec3(v)) && std::isfinite(v.w); }

// Uniform in [0, 1) from the top 53 bits.
double unitFromSeed(std::uint64_t seed) { return double(splitmix64(seed) >> 11) * 0x1.0p-53; }

void checkRsm(const RsmData& rsm, const char* who) {
    if (rsm.size < 0 || rsm.layers < 0)
        throw std::invalid_argument(std::string(who) + ": RsmData size " + std::to_string(rsm.size) +
                                    " or layers " + std::to_string(rsm.layers) + " negative");
    const std::size_t n = std::size_t(rsm.texelCount());
    if (rsm.position.size() != n || rsm.normal.size() != n || rsm.flux.size() != n)
        throw std::invalid_argument(std::string(who) + ": RsmData holds " + std::to_string(rsm.position.size()) +
                                    " positions, " + std::to_string(rsm.normal.size()) + " normals, " +
                                    std::to_string(rsm.flux.size()) + " fluxes; expected " + std::to_string(n) +
                                    " (size " + std::to_string(rsm.size) + "^2 x " + std::to_string(rsm.layers) +
                                    " layers)");
}

// Luminance of texel t when it is a usable VPL source, else 0: a seen surface
// (w != 0), finite data, positive luminance.
double usableLuminance(const RsmData& rsm, std::size_t t) {
    const glm::vec4& p = rsm.position[t];
    if (p.w == 0.f || !finite4(p) || !finite4(rsm.normal[t]) || !finite3(rsm.flux[t])) return 0.0;
    double lum = luminance(rsm.flux[t]);
    return lum > 0.0 && std::isfinite(lum) ? lum : 0.0;
}

}  // namespace

std::vector<int> spreadOrder(int count) {
    std::vector<int> out;
    if (count <= 0) return out;
    out.reserve(std::size_t(count));
    int bits = 0;
    while ((1ll << bits) < count) ++bits;
    for (std::uint64_t i = 0; i < (std::uint64_t(1) << bits); ++i) {
        std::uint64_t r = 0;
        for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1u) << (bits - 1 - b);
        if (r < std::uint64_t(count)) out.push_back(int(r));
    }
    return out;
}

double usableFlux(const RsmData& rsm, const std::vector<std::uint8_t>& allowedTexels) {
    checkRsm(rsm, "usableFlux");
    const std::size_t n = std::size_t(rsm.texelCount());
    if (!allowedTexels.empty() && allowedTexels.size() != n)
        throw std::invalid_argument("usableFlux: allowedTexels has " + std::to_string(allowedTexels.size()) +
                                    " entries, RSM has " + std::to_string(n) + " texels");
    double total = 0;
    for (std::size_t t = 0; t < n; ++t)
        if (allowedTexels.empty() || allowedTexels[t]) total += usableLuminance(rsm, t);
    return total;
}

double luminance(const glm::vec3& rgb) { return 0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z; }

std::vector<Vpl> sampleVpls(const RsmData& rsm, int count, std::uint64_t seed,
                            const std::vector<std::uint8_t>& allowedTexels) {
    checkRsm(rsm, "sampleVpls");
    const std::size_t n = std::size_t(rsm.texelCount());
    if (!allowedTexels.empty() && allowedTexels.size() != n)
        throw std::invalid_argument("sampleVpls: allowedTexels has " + std::to_string(allowedTexels.size()) +
                                    " entries, RSM has " + std::to_string(n) + " texels");
    if (count <= 0) return {};

    // CDF over the usable texels only (double: 6 x 128^2 texels sum without drift).
    std::vector<std::size_t> texels;
    std::vector<double> cdf;
    double total = 0.0;
    for (std::size_t t = 0; t < n; ++t) {
        if (!allowedTexels.empty() && allowedTexels[t] == 0) continue;
        double lum = usableLuminance(rsm, t);
        if (lum <= 0.0) continue;
        total += lum;
        texels.push_back(t);
        cdf.push_back(total);
    }
    if (texels.empty() || !(total > 0.0) || !std::isfinite(total)) return {};

    // Systematic resampling: one offset, count evenly spaced points on the CDF.
    const double offset = unitFromSeed(seed);
    const double share = total / double(count);  // luminance each VPL carries
    std::vector<Vpl> inCdfOrder;
    inCdfOrder.reserve(std::size_t(count));
    std::size_t j = 0;
    for (int k = 0; k < count; ++k) {
        const double u = (double(k) + offset) * share;
        while (j + 1 < cdf.size() && cdf[j] <= u) ++j;
        const std::size_t t = texels[j];
        const double lum = usableLuminance(rsm, t);
        Vpl v;
        v.position = glm::vec3(rsm.position[t]);
        glm::vec3 nrm(rsm.normal[t]);
        float len = glm::length(nrm);
        v.normal = len > 0.f ? nrm / len : nrm;
        v.flux = rsm.flux[t] * float(share / lum);
        v.texel = int(t);
        const double area = texelArea(rsm, int(t));
        v.birthDensity = area > 0.0 ? lum / (area * total) : 0.0;
        inCdfOrder.push_back(v);
    }
    // Returned in bit-reversed (van der Corput) order of k, so that every
    // prefix is itself spread evenly over the CDF: the pool takes the first
    // few candidates, which in CDF order would all come from the first rows.
    std::vector<Vpl> out;
    out.reserve(inCdfOrder.size());
    for (int k : spreadOrder(count)) out.push_back(inCdfOrder[std::size_t(k)]);
    return out;
}

// ---------------------------------------------------------------------------

VplPool::VplPool(PoolSettings settings) : settings_(settings) {
    if (settings_.capacity < 0 || settings_.minRemoved < 0 || settings_.maxAdded < 0)
        throw std::invalid_argument("VplPool: capacity " + std::to_string(settings_.capacity) + ", minRemoved " +
                                    std::to_string(settings_.minRemoved) + ", maxAdded " +
                                    std::to_string(settings_.maxAdded) + " must not be negative");
    // Descending, so back() is always the lowest free slot.
    freeSlots_.resize(std::size_t(settings_.capacity));
    std::iota(freeSlots_.rbegin(), freeSlots_.rend(), 0);
}

void VplPool::releaseSlot(int slot) {
    // Keep freeSlots_ descending: insert before the first element smaller than slot.
    auto it = std::lower_bound(freeSlots_.begin(), freeSlots_.end(), slot, std::greater<int>());
    freeSlots_.insert(it, slot);
}

PoolFrameReport VplPool::update(const std::vector<bool>& valid, const std::vector<Vpl>& candidates,
                                bool lightMoved) {
    return update(valid, candidates, std::vector<bool>{lightMoved}, {});
}

PoolFrameReport VplPool::update(const std::vector<bool>& valid, const std::vector<Vpl>& candidates,
                                const std::vector<bool>& lightMoved, const std::vector<int>& quota) {
    if (valid.size() != vpls_.size())
        throw std::invalid_argument("VplPool::update: valid has " + std::to_string(valid.size()) +
                                    " entries, pool holds " + std::to_string(vpls_.size()) + " VPLs");
    for (std::size_t l = 0; l < quota.size(); ++l)
        if (quota[l] < 0)
            throw std::invalid_argument("VplPool::update: quota[" + std::to_string(l) + "] = " +
                                        std::to_string(quota[l]) + " is negative");
    const auto checkLight = [](const Vpl& v, const char* what) {
        if (v.light < 0)
            throw std::invalid_argument(std::string("VplPool::update: a ") + what + " has light " +
                                        std::to_string(v.light));
    };
    for (const auto& p : vpls_) checkLight(p.vpl, "pooled VPL");
    for (const auto& c : candidates) checkLight(c, "candidate");
    PoolFrameReport report;
    // The complete fill waits for the first frame that offers candidates (a
    // sequence may start with the light off).
    const bool firstCall = !filled_;
    if (!candidates.empty()) filled_ = true;
    const auto quotaOf = [&](int light) -> std::size_t {
        if (quota.empty()) return std::size_t(settings_.capacity);
        return std::size_t(light) < quota.size() ? std::size_t(quota[std::size_t(light)]) : 0;
    };
    const auto moves = [&](int light) {
        return settings_.churnWhenStatic || (std::size_t(light) < lightMoved.size() && lightMoved[std::size_t(light)]);
    };

    // Removes the VPLs marked gone (order of the rest kept), counting them in `counter`.
    const auto removeMarked = [&](const std::vector<char>& gone, int& counter) {
        std::size_t kept = 0;
        for (std::size_t i = 0; i < vpls_.size(); ++i) {
            if (!gone[i]) {
                if (kept != i) vpls_[kept] = vpls_[i];
                ++kept;
            } else {
                releaseSlot(vpls_[i].slot);
                ++counter;
            }
        }
        vpls_.resize(kept);
    };

    // Rule 1 (vpl.h). Validate: drop VPLs the light no longer reaches.
    std::vector<char> gone(vpls_.size(), 0);
    int lights = int(std::max(lightMoved.size(), quota.size()));
    for (const auto& p : vpls_) lights = std::max(lights, p.vpl.light + 1);
    std::vector<int> goneOfLight(std::size_t(lights), 0);
    for (std::size_t i = 0; i < vpls_.size(); ++i)
        if (!valid[i]) {
            gone[i] = 1;
            ++goneOfLight[std::size_t(vpls_[i].vpl.light)];
        }
    removeMarked(gone, report.removedOccluded);

    // Rules 1b and 2, per light, over its VPLs longest-resident first.
    std::vector<std::size_t> order(vpls_.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (vpls_[a].ageFrames != vpls_[b].ageFrames) return vpls_[a].ageFrames > vpls_[b].ageFrames;
        return vpls_[a].id < vpls_[b].id;
    });
    std::vector<std::size_t> held(std::size_t(lights), 0);
    for (const auto& p : vpls_) ++held[std::size_t(p.vpl.light)];
    std::vector<std::size_t> retire(std::size_t(lights), 0);
    for (int l = 0; l < lights; ++l) {
        const std::size_t overQuota = held[std::size_t(l)] > quotaOf(l) ? held[std::size_t(l)] - quotaOf(l) : 0;
        const int needMoving = moves(l) ? settings_.minRemoved - goneOfLight[std::size_t(l)] - int(overQuota) : 0;
        retire[std::size_t(l)] = std::min(held[std::size_t(l)], overQuota + std::size_t(std::max(needMoving, 0)));
    }
    gone.assign(vpls_.size(), 0);
    for (std::size_t i : order) {
        std::size_t& r = retire[std::size_t(vpls_[i].vpl.light)];
        if (r > 0) {
            gone[i] = 1;
            --r;
        }
    }
    removeMarked(gone, report.removedAged);

    // Rule 3. Survivors age by one frame; VPLs added below start at 0, so
    // ageFrames = frames survived after the frame of addition.
    for (auto& p : vpls_) ++p.ageFrames;

    // Rule 4. Add candidates in order, one VPL per light and RSM texel, up to capacity, U and the quotas.
    const auto key = [](const Vpl& v) { return (std::int64_t(v.light) << 32) | std::uint32_t(v.texel); };
    std::unordered_set<std::int64_t> texelsInPool;
    std::vector<std::size_t> count(std::size_t(lights), 0);
    for (const auto& p : vpls_) {
        if (p.vpl.texel >= 0) texelsInPool.insert(key(p.vpl));
        ++count[std::size_t(p.vpl.light)];
    }
    const std::size_t capacity = std::size_t(settings_.capacity);
    const int maxAdded = firstCall ? settings_.capacity : settings_.maxAdded;
    int added = 0;
    for (const Vpl& c : candidates) {
        if (vpls_.size() >= capacity || added >= maxAdded) break;
        if (std::size_t(c.light) >= count.size()) count.resize(std::size_t(c.light) + 1, 0);
        if (count[std::size_t(c.light)] >= quotaOf(c.light)) continue;
        if (c.texel >= 0 && !texelsInPool.insert(key(c)).second) continue;
        PooledVpl p;
        p.vpl = c;
        p.id = nextId_++;
        p.slot = freeSlots_.back();
        freeSlots_.pop_back();
        p.ageFrames = 0;
        vpls_.push_back(p);
        report.addedSlots.push_back(p.slot);
        ++count[std::size_t(c.light)];
        ++added;
    }

    report.size = int(vpls_.size());
    if (!vpls_.empty()) {
        double sum = 0;
        int maxAge = 0;
        for (const auto& p : vpls_) {
            sum += p.ageFrames;
            maxAge = std::max(maxAge, p.ageFrames);
        }
        report.meanAge = sum / double(vpls_.size());
        report.maxAge = maxAge;
    }
    return report;
}

// ---------------------------------------------------------------------------

namespace {

// Clip-space coordinates of world point p through a layer's matrix (double:
// the far-plane end of a perspective matrix loses float precision).
glm::dvec4 toClip(const glm::dmat4& clipFromWorld, const glm::dvec3& p) { return clipFromWorld * glm::dvec4(p, 1.0); }

glm::dvec3 fromNdc(const glm::dmat4& worldFromClip, const glm::dvec3& ndc) {
    glm::dvec4 w = worldFromClip * glm::dvec4(ndc, 1.0);
    return glm::dvec3(w) / w.w;
}

}  // namespace

int rsmTexelOf(const RsmData& rsm, const glm::vec3& position, const glm::vec3& normal) {
    checkRsm(rsm, "rsmTexelOf");
    if (rsm.size <= 0 || rsm.layers <= 0 || !finite3(position)) return -1;
    if (int(rsm.clipFromWorld.size()) != rsm.layers)
        throw std::invalid_argument("rsmTexelOf: RsmData has " + std::to_string(rsm.clipFromWorld.size()) +
                                    " clipFromWorld matrices for " + std::to_string(rsm.layers) + " layers");
    const glm::dvec3 p(position);
    const float nlen = glm::length(normal);
    const bool haveNormal = std::isfinite(nlen) && nlen > 0.f;
    const glm::dvec3 n = haveNormal ? glm::dvec3(normal / nlen) : glm::dvec3(0.0);

    // Layers whose view contains p, most interior first (cube faces share
    // their borders; either face's texel is a correct answer there).
    struct Hit {
        int layer;
        double margin;
        glm::dvec3 ndc;
    };
    std::vector<Hit> hits;
    for (int l = 0; l < rsm.layers; ++l) {
        glm::dvec4 c = toClip(glm::dmat4(rsm.clipFromWorld[l]), p);
        if (!(c.w > 0.0) || std::abs(c.x) > c.w || std::abs(c.y) > c.w) continue;
        glm::dvec3 ndc = glm::dvec3(c) / c.w;
        hits.push_back({l, 1.0 - std::max(std::abs(ndc.x), std::abs(ndc.y)), ndc});
    }
    std::stable_sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.margin > b.margin; });

    const int size = rsm.size;
    for (const Hit& h : hits) {
        // Texel rows in GL read-back order: row 0 at NDC y = -1.
        int tx = std::clamp(int(std::floor((h.ndc.x * 0.5 + 0.5) * size)), 0, size - 1);
        int ty = std::clamp(int(std::floor((h.ndc.y * 0.5 + 0.5) * size)), 0, size - 1);
        const std::size_t t = (std::size_t(h.layer) * size + ty) * size + tx;
        if (!(rsm.position[t].w > 0.5f) || usableLuminance(rsm, t) <= 0.0) continue;

        // Texel footprint at p's depth from the clip matrix (not from the
        // neighbours, which jump at depth discontinuities), and the light's
        // ray direction through p.
        const glm::dmat4 worldFromClip = glm::inverse(glm::dmat4(rsm.clipFromWorld[h.layer]));
        const double step = 2.0 / size;
        const glm::dvec3 at = fromNdc(worldFromClip, h.ndc);
        const double footprint =
            std::max(glm::length(fromNdc(worldFromClip, h.ndc + glm::dvec3(step, 0, 0)) - at),
                     glm::length(fromNdc(worldFromClip, h.ndc + glm::dvec3(0, step, 0)) - at));
        glm::dvec3 ray = fromNdc(worldFromClip, {h.ndc.x, h.ndc.y, 1.0}) -
                         fromNdc(worldFromClip, {h.ndc.x, h.ndc.y, -1.0});
        const double rayLen = glm::length(ray);
        if (!(rayLen > 0.0) || !std::isfinite(footprint)) continue;
        ray /= rayLen;
        // A few footprints, plus float round-off at p's magnitude.
        const double tol = kTexelTolerance * footprint + 1e-5 * std::max(1.0, glm::length(p));

        const glm::dvec3 texelPos(rsm.position[t]);
        glm::dvec3 texelN(rsm.normal[t]);
        const double tnlen = glm::length(texelN);
        if (tnlen > 0.0) texelN /= tnlen;
        const double agree = haveNormal && tnlen > 0.0 ? glm::dot(n, texelN) : 1.0;
        const double dist = glm::length(p - texelPos);

        // Same point: near the texel's surface point and not facing the other
        // way (a thin sheet's back face is not lit by its front's texel; at a
        // concave edge the texel may be the neighbouring wall's, dot 0).
        if (dist <= tol && agree > -0.5) return int(t);
        // Grazing: the texel's surface point can lie many footprints from p
        // along the surface; accept p on the texel's tangent plane with
        // agreeing normals, within the texel's elongated footprint there.
        if (haveNormal && tnlen > 0.0 && agree > 0.5) {
            const double planeDist = std::abs(glm::dot(p - texelPos, texelN));
            const double cosView = std::max(std::abs(glm::dot(ray, texelN)), 1.0 / 16.0);
            if (planeDist <= tol && dist <= tol / cosView) return int(t);
        }
    }
    return -1;
}

double texelArea(const RsmData& rsm, int texel) {
    const int size = rsm.size;
    const std::size_t t = std::size_t(texel);
    if (size <= 0 || rsm.position[t].w == 0.f || int(rsm.clipFromWorld.size()) != rsm.layers) return 0.0;
    const int layer = texel / (size * size);
    const glm::dmat4 clipFromWorld(rsm.clipFromWorld[std::size_t(layer)]);
    const glm::dmat4 worldFromClip = glm::inverse(clipFromWorld);
    const glm::dvec3 p(rsm.position[t]);
    const glm::dvec4 c = toClip(clipFromWorld, p);
    if (!(c.w > 0.0)) return 0.0;
    const glm::dvec3 ndc = glm::dvec3(c) / c.w;
    const double step = 2.0 / size;
    const glm::dvec3 at = fromNdc(worldFromClip, ndc);
    const double wx = glm::length(fromNdc(worldFromClip, ndc + glm::dvec3(step, 0, 0)) - at);
    const double wy = glm::length(fromNdc(worldFromClip, ndc + glm::dvec3(0, step, 0)) - at);
    glm::dvec3 ray = fromNdc(worldFromClip, {ndc.x, ndc.y, 1.0}) - fromNdc(worldFromClip, {ndc.x, ndc.y, -1.0});
    glm::dvec3 n(rsm.normal[t]);
    const double rayLen = glm::length(ray), nLen = glm::length(n);
    if (!(rayLen > 0.0) || !(nLen > 0.0) || !std::isfinite(wx * wy)) return 0.0;
    const double cosView = std::max(std::abs(glm::dot(ray / rayLen, n / nLen)), 1.0 / 16.0);
    return wx * wy / cosView;
}

std::vector<int> rsmTexelsOf(const RsmData& rsm, const std::vector<PooledVpl>& pool) {
    std::vector<int> out;
    out.reserve(pool.size());
    for (const auto& p : pool) out.push_back(rsmTexelOf(rsm, p.vpl.position, p.vpl.normal));
    return out;
}

std::vector<bool> validatePool(const RsmData& rsm, std::vector<PooledVpl>& pool) {
    std::vector<bool> valid(pool.size());
    for (std::size_t i = 0; i < pool.size(); ++i) {
        pool[i].vpl.texel = rsmTexelOf(rsm, pool[i].vpl.position, pool[i].vpl.normal);
        valid[i] = pool[i].vpl.texel >= 0;
    }
    return valid;
}

std::vector<bool> validFromTexels(const std::vector<int>& texelOfVpl) {
    std::vector<bool> out(texelOfVpl.size());
    for (std::size_t i = 0; i < texelOfVpl.size(); ++i) out[i] = texelOfVpl[i] >= 0;
    return out;
}

// ---------------------------------------------------------------------------

int stratumOf(const RsmData& rsm, int texel, int cells) {
    const int size = rsm.size;
    const int layer = texel / (size * size);
    const int rem = texel % (size * size);
    const int y = rem / size, x = rem % size;
    const int sx = int(std::int64_t(x) * cells / size), sy = int(std::int64_t(y) * cells / size);
    return (layer * cells + sy) * cells + sx;
}

// What these weights leave biased. Inside one stratum the pooled VPLs'
// positions follow the densities they were drawn with (older light poses,
// thinned by occlusion and retirement); dividing by birthDensity makes each
// an importance sample of the current radiosity, and normalising by the
// stratum's current flux keeps the energy exact. Left: (1) self-normalisation
// over the few VPLs of a stratum (consistent, biased by O(1 / VPLs per
// stratum)); (2) parts of a stratum that no surviving VPL's draw could reach
// (newly lit since) get their energy through the stratum's other VPLs;
// (3) texel areas come from the texel's footprint, so curved surfaces are
// approximated by their tangent plane. Colour: each VPL keeps its texel's
// colour, so a stratum's luminance, not its RGB sum, is carried exactly.
// Measured in vpl_test (floor sweep, 100 runs): mean ratio to the exact sum
// 1.12 / 1.16 / 1.00 / 1.012 / 1.004 at 1 / 2 / 4 / 8 / 16 cells without
// birthDensity; the coloured-box sweep stays within 1% at 8 cells.
std::vector<std::uint8_t> reweightPool(const RsmData& rsm, std::vector<PooledVpl>& pool,
                                       const std::vector<int>& texelOfVpl, int cells) {
    checkRsm(rsm, "reweightPool");
    if (cells < 1) throw std::invalid_argument("reweightPool: cells " + std::to_string(cells) + " must be >= 1");
    if (texelOfVpl.size() != pool.size())
        throw std::invalid_argument("reweightPool: texelOfVpl has " + std::to_string(texelOfVpl.size()) +
                                    " entries, pool holds " + std::to_string(pool.size()));
    const int n = rsm.texelCount();
    for (std::size_t i = 0; i < texelOfVpl.size(); ++i)
        if (texelOfVpl[i] >= n)
            throw std::invalid_argument("reweightPool: texelOfVpl[" + std::to_string(i) + "] = " +
                                        std::to_string(texelOfVpl[i]) + " outside the RSM's " +
                                        std::to_string(n) + " texels");
    const std::size_t strata = std::size_t(rsm.layers) * cells * cells;

    // Per stratum: usable flux (the texels sampleVpls would draw), and the
    // current-luminance sum and count of its pooled VPLs.
    std::vector<double> texelLum(static_cast<std::size_t>(n));
    std::vector<double> stratumLum(strata, 0.0);
    for (int t = 0; t < n; ++t) {
        texelLum[t] = usableLuminance(rsm, std::size_t(t));
        stratumLum[stratumOf(rsm, t, cells)] += texelLum[t];
    }
    // Importance of each pooled VPL: current radiosity over the density it
    // was drawn with (its texel's luminance where that density is unknown).
    std::vector<double> importance(pool.size(), 0.0);
    std::vector<double> pooledImportance(strata, 0.0);
    std::vector<int> pooledCount(strata, 0);
    for (std::size_t i = 0; i < pool.size(); ++i) {
        const int t = texelOfVpl[i];
        if (t < 0) continue;
        const double density = pool[i].vpl.birthDensity, area = density > 0.0 ? texelArea(rsm, t) : 0.0;
        importance[i] = area > 0.0 ? texelLum[t] / (area * density) : texelLum[t];
        if (!std::isfinite(importance[i])) importance[i] = 0.0;
        const int s = stratumOf(rsm, t, cells);
        pooledImportance[s] += importance[i];
        ++pooledCount[s];
    }

    // Luminance each pooled VPL carries: its stratum's, in proportion to its
    // importance. All of a stratum's VPLs of zero importance (texels not from
    // rsmTexelOf): equal shares, so the energy is still carried.
    std::vector<double> share(pool.size(), 0.0);
    for (std::size_t i = 0; i < pool.size(); ++i) {
        const int t = texelOfVpl[i];
        if (t < 0) continue;
        const int s = stratumOf(rsm, t, cells);
        share[i] = pooledImportance[s] > 0.0 ? stratumLum[s] * importance[i] / pooledImportance[s]
                                             : stratumLum[s] / pooledCount[s];
    }

    for (std::size_t i = 0; i < pool.size(); ++i) {
        const int t = texelOfVpl[i];
        pool[i].vpl.texel = t;
        if (t < 0) {
            pool[i].vpl.flux = glm::vec3(0.f);
        } else if (texelLum[t] > 0.0) {
            pool[i].vpl.flux = rsm.flux[t] * float(share[i] / texelLum[t]);  // own colour
        } else {
            pool[i].vpl.flux = glm::vec3(float(share[i]));  // no colour to keep: grey
        }
    }

    std::vector<std::uint8_t> holes(std::size_t(n), 0);
    for (int t = 0; t < n; ++t) {
        const int s = stratumOf(rsm, t, cells);
        holes[t] = pooledCount[s] == 0 && stratumLum[s] > 0.0 ? 1 : 0;
    }
    return holes;
}

std::vector<std::uint8_t> uncoveredTexels(const RsmData& rsm, const std::vector<PooledVpl>& pool,
                                          const std::vector<bool>& valid, int cells) {
    checkRsm(rsm, "uncoveredTexels");
    if (cells < 1) throw std::invalid_argument("uncoveredTexels: cells " + std::to_string(cells) + " must be >= 1");
    if (valid.size() != pool.size())
        throw std::invalid_argument("uncoveredTexels: valid has " + std::to_string(valid.size()) +
                                    " entries, pool holds " + std::to_string(pool.size()));
    const int n = rsm.texelCount();
    std::vector<std::uint8_t> covered(std::size_t(rsm.layers) * cells * cells, 0);
    for (std::size_t i = 0; i < pool.size(); ++i) {
        const int t = pool[i].vpl.texel;
        if (valid[i] && t >= 0 && t < n) covered[std::size_t(stratumOf(rsm, t, cells))] = 1;
    }
    std::vector<std::uint8_t> out(std::size_t(n), 0);
    for (int t = 0; t < n; ++t)
        out[std::size_t(t)] = !covered[std::size_t(stratumOf(rsm, t, cells))] && usableLuminance(rsm, std::size_t(t)) > 0.0;
    return out;
}

}  // namespace vpl
