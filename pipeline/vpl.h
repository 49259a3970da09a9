#pragma once
// Virtual point lights: candidates drawn from a reflective shadow map (RSM),
// and the persistent pool of shadowed VPLs (the buffer pool of the method in
// ../shared/docs/method.md). Plain C++: gpu/ renders the RSM and the VPL
// shadow maps, reads the RSM back, and shades what these rules decide.
//
// One frame of the pooled mode is stepPool() (pipeline/vpl_lights.h, which
// also shares it among several lights) of these rules: validate the pool
// against the current RSM, draw candidates (strata the pool no longer covers
// first), update the pool, re-weight it for the current light, and draw
// unpooled VPLs where it leaves holes. The pooled VPLs' luminance plus the
// unpooled ones' equals the RSM's total.
//
// Failures: every function here throws std::invalid_argument on inconsistent
// input (a bug in the caller): RsmData vectors not of texelCount() entries,
// mismatched vector sizes, negative settings. Nothing else is thrown on purpose.
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace vpl {

// The RSM as read back to the CPU: `layers` views (1 for a spot or
// directional light, 6 cube faces for a point light or a wide spot), each
// size x size texels, texel (layer, x, y) at index (layer * size + y) * size + x.
// Row y = 0 is at NDC y = -1 (glReadPixels order), column x = 0 at NDC x = -1.
struct RsmData {
    int size = 0;
    int layers = 0;
    std::vector<glm::mat4> clipFromWorld;  // per layer, OpenGL clip space
    std::vector<glm::vec4> position;  // world xyz; w = 1 where a surface was seen, 0 = empty texel
    std::vector<glm::vec4> normal;    // xyz unit world normal facing the light
    // Flux the texel's surface reflects (W-like units consistent with glTF:
    // rho * I * solid angle for point/spot, rho * E * area for directional).
    std::vector<glm::vec3> flux;
    int texelCount() const { return size * size * layers; }
};

// splitmix64 (Steele, Lea, Flood 2014): one step decorrelates consecutive
// seeds, and it is the same on every standard library.
std::uint64_t splitmix64(std::uint64_t x);

// Rec. 709 luminance 0.2126 r + 0.7152 g + 0.0722 b: what sampling and the
// pool's weights distribute.
double luminance(const glm::vec3& rgb);

// The RSM's luminance flux over the texels sampleVpls would draw (seen,
// finite, luminance > 0; with `allowedTexels`, only those marked nonzero):
// what its VPLs carry between them. Throws as sampleVpls does.
double usableFlux(const RsmData& rsm, const std::vector<std::uint8_t>& allowedTexels = {});

struct Vpl {
    glm::vec3 position{0.f};
    glm::vec3 normal{0.f, 0.f, 1.f};
    glm::vec3 flux{0.f};  // what this VPL emits into its hemisphere, Lambertian
    int texel = -1;       // RSM texel it was drawn from (current RSM for weights;
                          // reweightPool rewrites it to the current texel)
    // Density per unit surface area of the draw that made this VPL, at its
    // position: texel luminance / (texel area x the draw's total luminance).
    // reweightPool divides by it (importance weights), so VPLs drawn where an
    // earlier light pose was bright are not counted as bright twice. 0: unknown.
    double birthDensity = 0;
    int light = 0;  // the light whose RSM it was drawn from: its index in the frame's lights
};

// Draws `count` VPLs from the RSM by importance on flux luminance, stratified
// (systematic resampling with one offset from `seed`), each carrying an equal
// share of the RSM's total luminance flux. Deterministic for (rsm, count, seed).
// `allowedTexels` (optional, may be empty) restricts sampling to those texels
// marked nonzero; total flux is then that subset's flux.
// Each VPL's flux = texel flux * total / (count * texel luminance): its
// texel's colour, luminance total / count; its birthDensity = texel luminance
// / (texelArea * total). Texels with position.w == 0,
// non-finite data or luminance <= 0 are never drawn. Returns no VPLs when
// count <= 0 or the (allowed) total is 0; otherwise exactly `count`, a texel
// drawn several times when its share exceeds total / count.
// Order: the CDF's k-th point is returned at the position of k in
// spreadOrder(count), so every prefix (what VplPool::update takes from its
// candidates) is spread over the whole RSM, not bunched in its first rows.
// Throws std::invalid_argument when allowedTexels is neither empty nor of
// texelCount() entries, or the RSM's vectors do not hold texelCount() entries.
std::vector<Vpl> sampleVpls(const RsmData& rsm, int count, std::uint64_t seed,
                            const std::vector<std::uint8_t>& allowedTexels = {});

// 0 .. count-1 in bit-reversed (van der Corput) order, values >= count
// skipped: for any prefix of length m, each of the m equal parts of the range
// holds about one entry. count <= 0 gives an empty list.
std::vector<int> spreadOrder(int count);

struct PoolSettings {
    int capacity = 256;    // VPLs with their own shadow map
    int minRemoved = 2;    // L: at least this many retired per frame while the light moves
    int maxAdded = 8;      // U: at most this many added (and shadow maps rendered) per frame
    bool churnWhenStatic = false;  // retire/add even when the light did not move
};

struct PooledVpl {
    Vpl vpl;                 // position/normal fixed; flux rewritten every frame
    std::uint64_t id = 0;    // unique, increasing in order of addition
    int slot = -1;           // shadow-map layer, stable while resident
    int ageFrames = 0;       // frames resident
};

// What one frame did to the pool; gpu/ renders shadow maps for `addedSlots`.
struct PoolFrameReport {
    int removedOccluded = 0;
    int removedAged = 0;
    std::vector<int> addedSlots;  // in order of addition (the last entries of vpls())
    int size = 0;
    double meanAge = 0, maxAge = 0;
};

// Rules of update(), per frame, in this order (a VPL belongs to the light
// vpl.light; "its light" below; with one light, every VPL is light 0's):
//  1. every VPL with valid[i] == false is removed (removedOccluded);
//  1b. a light holding more VPLs than its quota retires its longest-resident
//     ones (largest ageFrames, ties: smaller id) down to the quota (removedAged);
//  2. for each light that moves (or every light, churnWhenStatic), its
//     longest-resident VPLs are retired until minRemoved of its own have
//     gone this frame, its occluded and over-quota ones included (removedAged);
//     a light that holds still loses none here;
//  3. survivors' ageFrames += 1;
//  4. candidates are added in order, skipping any whose texel (>= 0) is
//     already held by a pooled VPL of the same light (vpl.texel: validatePool
//     makes it the current RSM's), until capacity or maxAdded (until the
//     first call that has candidates: capacity only), and skipping those of a
//     light that holds its quota.
// Ages: a VPL added this frame has ageFrames 0 after the update; each later
// update it survives adds 1, whether or not the light moved.
// Slots: a VPL keeps its slot in [0, capacity) while resident; a new VPL takes
// the lowest free slot. Order: survivors keep their relative order, new ones
// are appended. A static light with a full, all-valid pool changes nothing
// but the ages. Refill after a sudden change nets maxAdded - minRemoved per
// frame (both apply every moving frame), so it needs maxAdded > minRemoved.
// Deterministic: same settings and inputs, same pool.
class VplPool {
public:
    // Throws std::invalid_argument for a negative capacity, minRemoved or maxAdded.
    explicit VplPool(PoolSettings settings);

    // One frame. `valid[i]` says whether pooled VPL i (in `vpls()` order) is
    // still lit by the light at its current pose; `candidates` are fresh VPLs
    // from the current RSM in preference order; `lightMoved` says whether the
    // light's pose differs from the last frame. On the first call with
    // candidates the pool is filled completely (up to capacity), ignoring maxAdded.
    // Throws std::invalid_argument when valid.size() != vpls().size().
    PoolFrameReport update(const std::vector<bool>& valid, const std::vector<Vpl>& candidates, bool lightMoved);
    // The same over several lights: lightMoved[l] for light l (a light not in
    // it holds still), quota[l] the most VPLs light l may hold (empty: no
    // quotas; a light not in a non-empty quota may hold none). The
    // single-light form is this with lightMoved = {lightMoved}, quota = {}.
    // Throws std::invalid_argument when valid.size() != vpls().size(), a quota
    // is negative, or a VPL's light is negative.
    PoolFrameReport update(const std::vector<bool>& valid, const std::vector<Vpl>& candidates,
                           const std::vector<bool>& lightMoved, const std::vector<int>& quota);

    const std::vector<PooledVpl>& vpls() const { return vpls_; }
    // Mutable for reweightPool (flux, texel). Do not add, remove or reorder
    // entries, nor change id/slot/ageFrames: update() owns them.
    std::vector<PooledVpl>& vpls() { return vpls_; }
    const PoolSettings& settings() const { return settings_; }

private:
    void releaseSlot(int slot);

    PoolSettings settings_;
    std::vector<PooledVpl> vpls_;
    std::vector<int> freeSlots_;  // descending: back() is the lowest free slot
    std::uint64_t nextId_ = 0;
    bool filled_ = false;
};

// Tolerance of rsmTexelOf, in texel footprints at the point's depth.
inline constexpr double kTexelTolerance = 3.0;

// Which RSM texel (index as in RsmData) sees `position` from the light, and
// whether that texel's surface is the same point (not occluded, inside the
// light's views). Returns -1 when the point is outside every view, occluded,
// or unlit (zero flux).
// A layer sees the point when its clip coordinates have w > 0 and |x|,|y| <= w;
// layers are tried most interior first (cube faces share borders). The texel
// under the point matches when it holds a surface (w = 1) with luminance > 0,
// and either lies within kTexelTolerance footprints (texel width at the
// point's depth, from clipFromWorld) of `position` with normals not opposed
// (dot > -0.5: a sheet's back face is rejected, a concave edge is not), or,
// for grazing views, `position` lies within that distance of the texel's
// tangent plane, normals agree (dot > 0.5), and it lies within the texel's
// footprint stretched by 1 / cos(view angle) (at most 16x).
// A zero `normal` skips the normal checks (and the grazing case).
// Throws std::invalid_argument when clipFromWorld does not hold `layers`
// matrices or the RSM's vectors do not hold texelCount() entries.
int rsmTexelOf(const RsmData& rsm, const glm::vec3& position, const glm::vec3& normal);

// Area of the surface a texel sees: the texel's footprint at the depth of its
// surface point (from clipFromWorld), divided by the cosine between the
// light's ray and the texel's normal (at most 16x, as in rsmTexelOf). 0 for a
// texel without a surface. Expects 0 <= texel < texelCount().
double texelArea(const RsmData& rsm, int texel);

// rsmTexelOf for every pooled VPL, in vpls() order.
std::vector<int> rsmTexelsOf(const RsmData& rsm, const std::vector<PooledVpl>& pool);

// valid[i] = texelOfVpl[i] >= 0, the input VplPool::update wants.
std::vector<bool> validFromTexels(const std::vector<int>& texelOfVpl);

// Validates the pool against the current RSM before VplPool::update: sets
// every pool[i].vpl.texel = rsmTexelOf(rsm, its position, its normal) (so
// update's duplicate check compares texels of the same RSM) and returns
// valid[i] = that texel >= 0.
std::vector<bool> validatePool(const RsmData& rsm, std::vector<PooledVpl>& pool);

// Stratum of RSM texel `texel` for reweightPool: (layer * cells + sy) * cells
// + sx with sx = x * cells / size, sy = y * cells / size (integer division).
// Expects 0 <= texel < texelCount() and cells >= 1 (not checked: inner loop).
int stratumOf(const RsmData& rsm, int texel, int cells);

// Rewrites the pooled VPLs' flux for the current RSM so that the pool stays an
// unbiased estimate of the current one-bounce light as it ages: the RSM is
// split into `cells` x `cells` strata per layer; each stratum's total flux is
// shared among the pooled VPLs inside it by importance weights: in proportion
// to the current radiosity at the VPL (texel luminance / texelArea) over the
// density it was drawn with (birthDensity). Returns, per RSM texel, 1 where
// its stratum holds no pooled VPL (so unpooled VPLs must carry it) and 0
// elsewhere.
// Precisely: pool[i].vpl.texel = texelOfVpl[i]; a VPL with texelOfVpl[i] < 0
// gets zero flux (it is about to be removed) and covers nothing; otherwise
// flux = colour(texel) * lum(F_s) * r_i / sum over the stratum's VPLs of r_j,
// r = lum(flux(texel)) / (texelArea(texel) * birthDensity) (birthDensity 0:
// r = lum(flux(texel))), F_s the stratum's flux over the texels sampleVpls
// would draw. So the pool's luminance equals the RSM's over covered strata,
// exactly. The mask is 1 on every texel of strata with no pooled VPL and
// luminance > 0. What is left biased is described in vpl.cpp.
// Throws std::invalid_argument when cells < 1, texelOfVpl.size() != pool.size(),
// an index is >= texelCount(), or the RSM's vectors are inconsistent.
std::vector<std::uint8_t> reweightPool(const RsmData& rsm, std::vector<PooledVpl>& pool,
                                       const std::vector<int>& texelOfVpl, int cells);

// Texels (1) of the strata, as stratumOf splits them, that hold no pooled
// VPL with valid[i], among the texels sampleVpls would draw: where
// candidates restore the pool's coverage. Throws std::invalid_argument when
// valid.size() != pool.size() or the RSM is inconsistent.
std::vector<std::uint8_t> uncoveredTexels(const RsmData& rsm, const std::vector<PooledVpl>& pool,
                                          const std::vector<bool>& valid, int cells);

}  // namespace vpl
