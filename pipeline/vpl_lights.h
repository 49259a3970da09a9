#pragma once
// VPLs from every light that is on: the VPL budget shared among the lights by
// the flux their RSMs reflect into the scene, and one step of the pooled mode
// over all their RSMs, in which every VPL is validated, re-weighted and
// retired with its own light (pipeline/vpl.h's rules, per light). With one
// light this is vpl.h's stepPool and sampleVpls, bit for bit.
//
// Failures: what the vpl.h functions throw (std::invalid_argument for
// inconsistent input: a bug in the caller), and std::invalid_argument when a
// LightRsm has no RSM, a light index is negative or repeated, or counts and
// lights differ in size.
#include "pipeline/vpl.h"

#include <cstdint>
#include <vector>

namespace vpl {

struct PoolStepSettings {
    int unpooled = 32;   // further VPLs shaded without visibility, drawn from the holes
    int cells = 8;       // strata per side and layer, for the weights and for coverage
    std::uint64_t seed = 0;
};

struct PoolStep {
    PoolFrameReport report;       // what update() did; render shadow maps for addedSlots
    std::vector<Vpl> unpooled;    // shaded without visibility
    double pooledLuminance = 0;   // luminance the pooled VPLs carry after re-weighting
    double totalLuminance = 0;    // the RSM's (pooled + unpooled carry all of it)
};

// One frame of the pooled mode for one light, light 0: stepPoolOfLights
// (below) with that light alone and a quota of the whole capacity. `frame`
// counts the frames stepped so far (it varies the candidates so the pool
// refreshes; unpooled VPLs use the same seed every frame, so a static light
// gives identical frames).
// Candidates: first up to maxAdded drawn only from uncoveredTexels() (else,
// while the light moves, retirement thins the pool where the light has been
// longest and the unpooled VPLs, without visibility, end up carrying most of
// the light), then `capacity` drawn from the whole RSM. Drawing a stratum
// first does not change how VPLs are distributed inside it, so the weights'
// bias (reweightPool) is unchanged. Throws what the functions it calls throw.
PoolStep stepPool(VplPool& pool, const RsmData& rsm, bool lightMoved, int frame, const PoolStepSettings& settings);

// Splits `total` in proportion to `weights` by largest remainder: entry i gets
// floor(total * w_i / sum) and the leftover units go to the largest remainders
// (ties: the lower index). A weight that is not > 0 and finite gets 0; when no
// weight is, every entry gets 0. total <= 0 gives all 0.
std::vector<int> splitBudget(int total, const std::vector<double>& weights);

// A split of `total` VPLs over lights whose VPLs carry `weights` between them
// (each light's flux) that keeps the lights' whole flux when there are more
// lights than VPLs (an environment's many directional lights, a small budget):
// lights due at least one VPL (total x w / sum >= 1) split by splitBudget and
// carry their own flux, as before; the lights due less than one are one entry
// of that split, its VPLs given among them by systematic sampling over their
// weights (offset from `seed`), each carrying the group's flux over its count:
// `scale` is what a chosen light's VPLs' flux is multiplied by (1 elsewhere).
// Without such lights the split is splitBudget's, every scale 1.
struct BudgetSplit {
    std::vector<int> counts;
    std::vector<float> scale;
};
BudgetSplit splitKeepingFlux(int total, const std::vector<double>& weights, std::uint64_t seed);

// The seed light `light`'s VPLs are drawn with: `seed` itself for light 0 (a
// scene of one light draws what it drew before the lights shared the budget),
// splitmix64 of seed and light for the others.
std::uint64_t lightSeed(std::uint64_t seed, int light);

// A light that is on this frame, with its RSM.
struct LightRsm {
    int light = 0;                 // index in the frame's lights
    const RsmData* rsm = nullptr;  // its RSM this frame
    bool moved = false;            // pooled: its pose, colour or intensity changed, or the meshes moved
};

// Each light's share of `total` VPLs: splitBudget by the lights' usableFlux.
std::vector<int> shareByFlux(int total, const std::vector<LightRsm>& lights);

// rsm and allsm modes: `total` fresh VPLs shared by splitKeepingFlux of the
// lights' usableFlux (seed `seed`), counts[k] from lights[k]'s RSM (sampleVpls
// with lightSeed(seed, light), their flux times the split's scale), each
// tagged with its light, light after light.
std::vector<Vpl> sampleVplsOfLights(const std::vector<LightRsm>& lights, int total, std::uint64_t seed);

// The pool's split among the lights (VplPool::update's quotas). Split anew by
// shareByFlux of the capacity when the set of lights that are on changes (and
// on the first frame), or when a light that is on holds no share and its RSM
// now reflects light; kept otherwise: a light that moves, dims or changes
// colour keeps its share, so no other light's VPLs retire for it, and a light
// turned off frees its share for the others without taking any of theirs. The
// shares decide only how many VPLs sample each light: the pool's weights carry
// each light's flux exactly whatever its share (reweightPool).
class PoolBudget {
public:
    // The quotas (indexed by light, `lightCount` entries) for this frame's `lights`.
    const std::vector<int>& update(const std::vector<LightRsm>& lights, int lightCount, int capacity);
    const std::vector<int>& quota() const { return quota_; }

private:
    std::vector<int> quota_;
    std::vector<int> on_;  // the lights on when quota_ was split
    int capacity_ = -1;
};

// One frame of the pooled mode over the lights that are on (`lights`, in
// increasing light order). As stepPool (vpl.h), per light: every pooled VPL is
// validated against its own light's RSM (a light not in `lights` is off: its
// VPLs are invalid and leave); each light's candidates are drawn from its own
// RSM (maxAdded from its uncovered strata, then quota[light] from anywhere,
// lightSeed of the frame's seed), taken in turn from each light (the
// uncovered ones of every light first); VplPool::update applies the quotas and
// retires only the VPLs of lights that moved; each light's VPLs are re-weighted
// on its own RSM, and its unpooled VPLs (settings.unpooled shared by the
// flux of each light's holes, splitKeepingFlux) drawn from its own holes. The pooled and unpooled VPLs of a
// light carry its RSM's usable flux between them.
PoolStep stepPoolOfLights(VplPool& pool, const std::vector<LightRsm>& lights, const std::vector<int>& quota,
                          int frame, const PoolStepSettings& settings);

}  // namespace vpl
