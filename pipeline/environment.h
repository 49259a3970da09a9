#pragma once
// The environment light (docs/config.md, "Environment"): radiance arriving
// from every direction at infinity, an equirectangular image or one uniform
// colour, with an intensity and a turn about +Y. No file format here: the
// image comes from io/formats/environment_source.h, or from skyEnvironment.
//
// Directions (environment space, before the turn): +Y is up; the image's top
// row looks up, its bottom row down; its centre column looks along -Z (where
// the automatic camera looks), its left edge along +Z, and u grows toward +X
// at the quarter (u = 0.75 looks along +X). Texels are read as they are
// (nearest, piecewise constant), on the GPU as in the reference, so both see
// the same function.
//
// The GPU lights with `environmentLights`: the sphere cut into regions of
// about equal power (median cut, Debevec 2005, on a summed-area table), each
// region one directional light at its power's centroid carrying the region's
// irradiance; they cast shadows and bounce like any light. The reference
// integrates the environment itself (EnvironmentSampler, with MIS), so a
// `compare` measures what the cut costs.
#include <glm/glm.hpp>

#include <memory>
#include <string>
#include <vector>

namespace vpl {

// At most 2^26 texels (8192 x 8192): a larger image is refused where it is named.
inline constexpr long long kMaxEnvironmentTexels = 1ll << 26;
// The grid the median cut runs on: the image summed down to at most this many
// columns (and half as many rows), power kept exactly.
inline constexpr int kEnvironmentCutColumns = 512;

class Environment {
public:
    // Uniform radiance `radiance` (linear, already times the intensity).
    static Environment uniform(const glm::vec3& radiance);
    // Equirectangular image (linear RGB, top row first, width x height), each
    // texel times `intensity`. Throws std::invalid_argument for an empty image,
    // one over kMaxEnvironmentTexels, or a value that is negative or not finite
    // (the loader names the file first).
    static Environment image(int width, int height, std::vector<float> rgb, float intensity);

    bool isUniform() const { return rgb_.empty(); }
    int width() const { return width_; }
    int height() const { return height_; }
    const std::vector<float>& texels() const { return rgb_; }  // times the intensity; empty when uniform
    glm::vec3 uniformRadiance() const { return uniform_; }

    // Radiance arriving from environment-space direction `dir` (unit).
    glm::vec3 radiance(const glm::vec3& dir) const;
    // Total power over the sphere, integral of L d(omega), per channel.
    glm::dvec3 power() const;

    // Where a direction falls in the image: u, v in [0, 1) (v = 0 at the top).
    static glm::vec2 uvOf(const glm::vec3& dir);
    static glm::vec3 dirOf(float u, float v);

    // The cut grid (kEnvironmentCutColumns): per cell its power (radiance x
    // solid angle, per channel) and the power-weighted sum of its directions;
    // summed-area tables over both, built with the environment.
    struct CutGrid;
    const CutGrid& cutGrid() const { return *grid_; }

    std::string source;  // what it came from, for messages and `plan`: a file, "generated:sky", "uniform"

private:
    Environment() = default;
    int width_ = 0, height_ = 0;
    std::vector<float> rgb_;
    glm::vec3 uniform_{0.f};
    std::shared_ptr<const CutGrid> buildCutGrid() const;
    std::shared_ptr<const CutGrid> grid_;  // shared: copies of a scene share it
};

// One of the GPU's directional lights: the direction light arrives *from*
// (environment space, unit) and its irradiance at normal incidence (linear RGB,
// in the lux of FrameLight::intensity times its colour).
struct EnvironmentLight {
    glm::vec3 fromDir{0.f, 1.f, 0.f};
    glm::vec3 irradiance{0.f};
};

// `count` >= 1 lights whose irradiance sums to the environment's power
// (exactly, up to float rounding): the region of most power is cut in two at
// its power's median, along its longer side (in angle), until there are
// `count` regions or none can be cut (a grid cell); regions without power
// give no light, so fewer may come back. Deterministic.
std::vector<EnvironmentLight> environmentLights(const Environment& env, int count);

// Importance sampling of the environment for the reference: directions drawn
// with density proportional to luminance x solid angle over the image's
// texels (uniform over the sphere for a uniform environment), and that
// density for any direction. Holds about 8 bytes per texel.
class EnvironmentSampler {
public:
    explicit EnvironmentSampler(const Environment& env);
    // A direction from two uniform numbers in [0, 1), and its density per steradian.
    glm::vec3 sample(float u1, float u2, float& pdf) const;
    float pdf(const glm::vec3& dir) const;

private:
    int width_ = 0, height_ = 0;
    bool uniform_ = true;
    std::vector<float> rowCdf_;  // height + 1
    std::vector<float> colCdf_;  // height x (width + 1)
    std::vector<float> texelP_;  // probability of each texel
};

// The project's own test environment: a sky from a blue zenith to a pale
// horizon over a dim brown ground, and a small warm sun at `sunElevationDeg`
// above the horizon toward +X (of radiance such that it gives `sunLux` at normal
// incidence); width x height texels (2:1 recommended).
Environment skyEnvironment(int width, int height, float sunElevationDeg = 35.f, float sunLux = 3.f);

}  // namespace vpl
