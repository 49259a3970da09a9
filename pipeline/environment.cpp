#include "pipeline/environment.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <tuple>

namespace vpl {

namespace {

constexpr double kPiD = 3.14159265358979323846;
constexpr float kPiF = 3.14159265358979f;
// Rec. 709 luminance: what the cut and the sampler weigh power by.
constexpr double kLum[3] = {0.2126, 0.7152, 0.0722};
// A uniform environment is cut on a grid this size (its power is the same in every cell of a row band).
constexpr int kUniformCutColumns = 64;

double luminance(const glm::dvec3& c) { return kLum[0] * c.x + kLum[1] * c.y + kLum[2] * c.z; }

// The exact solid angle of a texel in row y of an h-row equirectangular image of w columns.
double texelSolidAngle(int y, int w, int h) {
    const double c0 = std::cos(kPiD * y / h), c1 = std::cos(kPiD * (y + 1) / h);
    return 2.0 * kPiD / w * (c0 - c1);
}

}  // namespace

struct Environment::CutGrid {
    int w = 0, h = 0;
    // Summed-area tables, (w + 1) x (h + 1): power per channel, and the
    // luminance power times the cell centres' directions.
    std::vector<glm::dvec3> power, weightedDir;
    std::vector<double> lum;

    std::size_t at(int x, int y) const { return std::size_t(y) * std::size_t(w + 1) + std::size_t(x); }
    template <class T>
    T sum(const std::vector<T>& t, int x0, int y0, int x1, int y1) const {
        return t[at(x1, y1)] - t[at(x0, y1)] - t[at(x1, y0)] + t[at(x0, y0)];
    }
};

Environment Environment::uniform(const glm::vec3& radiance) {
    Environment e;
    e.uniform_ = radiance;
    e.source = "uniform";
    e.grid_ = e.buildCutGrid();
    return e;
}

Environment Environment::image(int width, int height, std::vector<float> rgb, float intensity) {
    if (width < 1 || height < 1) throw std::invalid_argument("the image is empty");
    if (static_cast<long long>(width) * height > kMaxEnvironmentTexels)
        throw std::invalid_argument("the image has " + std::to_string(static_cast<long long>(width) * height) +
                                    " texels; at most " + std::to_string(kMaxEnvironmentTexels) + " are read");
    if (rgb.size() != std::size_t(width) * std::size_t(height) * 3)
        throw std::invalid_argument("the image's data does not match its size");
    for (float& v : rgb) {
        if (!std::isfinite(v) || v < 0.f)
            throw std::invalid_argument("a texel is negative or not finite (radiance must be finite and >= 0)");
        v *= intensity;
    }
    Environment e;
    e.width_ = width;
    e.height_ = height;
    e.rgb_ = std::move(rgb);
    e.grid_ = e.buildCutGrid();
    return e;
}

glm::vec2 Environment::uvOf(const glm::vec3& dir) {
    const float phi = std::atan2(dir.x, -dir.z);  // 0 along -Z, pi/2 along +X
    float u = 0.5f + phi / (2.f * kPiF);
    u -= std::floor(u);
    const float v = std::acos(std::clamp(dir.y, -1.f, 1.f)) / kPiF;
    return {u >= 1.f ? 0.f : u, std::min(v, 0.99999994f)};
}

glm::vec3 Environment::dirOf(float u, float v) {
    const float phi = (u - 0.5f) * 2.f * kPiF, theta = v * kPiF;
    const float s = std::sin(theta);
    return {s * std::sin(phi), std::cos(theta), -s * std::cos(phi)};
}

glm::vec3 Environment::radiance(const glm::vec3& dir) const {
    if (isUniform()) return uniform_;
    const glm::vec2 uv = uvOf(dir);
    const int x = std::min(int(uv.x * float(width_)), width_ - 1);
    const int y = std::min(int(uv.y * float(height_)), height_ - 1);
    const std::size_t i = (std::size_t(y) * std::size_t(width_) + std::size_t(x)) * 3;
    return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

glm::dvec3 Environment::power() const {
    if (isUniform()) return glm::dvec3(uniform_) * (4.0 * kPiD);
    glm::dvec3 p(0.0);
    for (int y = 0; y < height_; ++y) {
        const double omega = texelSolidAngle(y, width_, height_);
        glm::dvec3 row(0.0);
        for (int x = 0; x < width_; ++x) {
            const std::size_t i = (std::size_t(y) * std::size_t(width_) + std::size_t(x)) * 3;
            row += glm::dvec3(rgb_[i], rgb_[i + 1], rgb_[i + 2]);
        }
        p += row * omega;
    }
    return p;
}

std::shared_ptr<const Environment::CutGrid> Environment::buildCutGrid() const {
    auto g = std::make_shared<CutGrid>();
    const int srcW = isUniform() ? kUniformCutColumns : width_, srcH = isUniform() ? kUniformCutColumns / 2 : height_;
    g->w = std::min(srcW, kEnvironmentCutColumns);
    g->h = std::max(1, std::min(srcH, kEnvironmentCutColumns / 2));
    std::vector<glm::dvec3> cellPower(std::size_t(g->w) * std::size_t(g->h), glm::dvec3(0.0));
    std::vector<glm::dvec3> cellDir(cellPower.size(), glm::dvec3(0.0));
    // Each source texel's power goes to the cell holding its centre, whole.
    std::vector<double> sinPhi(static_cast<std::size_t>(srcW)), cosPhi(static_cast<std::size_t>(srcW));
    for (int x = 0; x < srcW; ++x) {
        const double phi = ((x + 0.5) / srcW - 0.5) * 2.0 * kPiD;
        sinPhi[std::size_t(x)] = std::sin(phi);
        cosPhi[std::size_t(x)] = std::cos(phi);
    }
    for (int y = 0; y < srcH; ++y) {
        const double omega = texelSolidAngle(y, srcW, srcH);
        const int cy = std::min(int((y + 0.5) * g->h / srcH), g->h - 1);
        const double theta = kPiD * (y + 0.5) / srcH, sinTheta = std::sin(theta), cosTheta = std::cos(theta);
        for (int x = 0; x < srcW; ++x) {
            glm::dvec3 l;
            if (isUniform()) {
                l = glm::dvec3(uniform_);
            } else {
                const std::size_t i = (std::size_t(y) * std::size_t(width_) + std::size_t(x)) * 3;
                l = glm::dvec3(rgb_[i], rgb_[i + 1], rgb_[i + 2]);
            }
            const int cx = std::min(int((x + 0.5) * g->w / srcW), g->w - 1);
            const std::size_t c = std::size_t(cy) * std::size_t(g->w) + std::size_t(cx);
            const glm::dvec3 p = l * omega;
            cellPower[c] += p;
            const glm::dvec3 d(sinTheta * sinPhi[std::size_t(x)], cosTheta, -sinTheta * cosPhi[std::size_t(x)]);
            cellDir[c] += d * luminance(p);
        }
    }
    const std::size_t n = std::size_t(g->w + 1) * std::size_t(g->h + 1);
    g->power.assign(n, glm::dvec3(0.0));
    g->weightedDir.assign(n, glm::dvec3(0.0));
    g->lum.assign(n, 0.0);
    for (int y = 0; y < g->h; ++y)
        for (int x = 0; x < g->w; ++x) {
            const std::size_t c = std::size_t(y) * std::size_t(g->w) + std::size_t(x);
            const std::size_t o = g->at(x + 1, y + 1), l = g->at(x, y + 1), u = g->at(x + 1, y), d = g->at(x, y);
            g->power[o] = cellPower[c] + g->power[l] + g->power[u] - g->power[d];
            g->weightedDir[o] = cellDir[c] + g->weightedDir[l] + g->weightedDir[u] - g->weightedDir[d];
            g->lum[o] = luminance(cellPower[c]) + g->lum[l] + g->lum[u] - g->lum[d];
        }
    return g;
}

std::vector<EnvironmentLight> environmentLights(const Environment& env, int count) {
    const Environment::CutGrid& g = env.cutGrid();
    struct Region {
        int x0, y0, x1, y1;
        double lum;
    };
    // The region of most power first; ties by position, so the cut is deterministic.
    const auto before = [](const Region& a, const Region& b) {
        if (a.lum != b.lum) return a.lum < b.lum;
        return std::tie(a.y0, a.x0) > std::tie(b.y0, b.x0);
    };
    std::priority_queue<Region, std::vector<Region>, decltype(before)> open(before);
    std::vector<Region> done;
    const auto regionLum = [&](int x0, int y0, int x1, int y1) { return std::max(0.0, g.sum(g.lum, x0, y0, x1, y1)); };
    open.push({0, 0, g.w, g.h, regionLum(0, 0, g.w, g.h)});
    while (!open.empty() && int(open.size() + done.size()) < count) {
        const Region r = open.top();
        open.pop();
        if (r.lum <= 0.0 || (r.x1 - r.x0 < 2 && r.y1 - r.y0 < 2)) {
            done.push_back(r);
            continue;
        }
        // Its sides in angle: longitude shrinks by the sine of the middle latitude.
        const double thetaMid = kPiD * 0.5 * (r.y0 + r.y1) / g.h;
        const double across = (r.x1 - r.x0) * (2.0 * kPiD / g.w) * std::sin(thetaMid);
        const double down = (r.y1 - r.y0) * (kPiD / g.h);
        bool alongX = across >= down;
        if (r.x1 - r.x0 < 2) alongX = false;
        if (r.y1 - r.y0 < 2) alongX = true;
        // The cut whose first part holds closest to half the power.
        const int lo = (alongX ? r.x0 : r.y0) + 1, hi = (alongX ? r.x1 : r.y1) - 1;
        const auto firstPart = [&](int k) {
            return alongX ? regionLum(r.x0, r.y0, k, r.y1) : regionLum(r.x0, r.y0, r.x1, k);
        };
        int a = lo, b = hi;  // the first k whose first part reaches half
        while (a < b) {
            const int m = (a + b) / 2;
            if (firstPart(m) < 0.5 * r.lum) a = m + 1;
            else b = m;
        }
        int k = a;
        if (k > lo && std::abs(firstPart(k - 1) - 0.5 * r.lum) <= std::abs(firstPart(k) - 0.5 * r.lum)) --k;
        const Region p = alongX ? Region{r.x0, r.y0, k, r.y1, 0.0} : Region{r.x0, r.y0, r.x1, k, 0.0};
        const Region q = alongX ? Region{k, r.y0, r.x1, r.y1, 0.0} : Region{r.x0, k, r.x1, r.y1, 0.0};
        open.push({p.x0, p.y0, p.x1, p.y1, regionLum(p.x0, p.y0, p.x1, p.y1)});
        open.push({q.x0, q.y0, q.x1, q.y1, regionLum(q.x0, q.y0, q.x1, q.y1)});
    }
    while (!open.empty()) {
        done.push_back(open.top());
        open.pop();
    }
    // In reading order, so that the lights' order does not follow float ties.
    std::sort(done.begin(), done.end(), [](const Region& a, const Region& b) {
        return std::tie(a.y0, a.x0) < std::tie(b.y0, b.x0);
    });
    std::vector<EnvironmentLight> lights;
    for (const Region& r : done) {
        const glm::dvec3 p = g.sum(g.power, r.x0, r.y0, r.x1, r.y1);
        if (!(p.x > 0.0 || p.y > 0.0 || p.z > 0.0)) continue;
        glm::dvec3 d = g.sum(g.weightedDir, r.x0, r.y0, r.x1, r.y1);
        if (glm::length(d) < 1e-12)
            d = glm::dvec3(Environment::dirOf(float(0.5 * (r.x0 + r.x1) / g.w), float(0.5 * (r.y0 + r.y1) / g.h)));
        EnvironmentLight l;
        l.fromDir = glm::vec3(glm::normalize(d));
        l.irradiance = glm::vec3(glm::max(p, glm::dvec3(0.0)));
        lights.push_back(l);
    }
    return lights;
}

EnvironmentSampler::EnvironmentSampler(const Environment& env) {
    width_ = env.width();
    height_ = env.height();
    uniform_ = env.isUniform();
    if (uniform_) return;
    const std::vector<float>& t = env.texels();
    texelP_.resize(std::size_t(width_) * std::size_t(height_));
    std::vector<double> rowPower(std::size_t(height_), 0.0);
    double total = 0.0;
    for (int y = 0; y < height_; ++y) {
        const double omega = texelSolidAngle(y, width_, height_);
        for (int x = 0; x < width_; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(width_) + std::size_t(x);
            const double p = luminance(glm::dvec3(t[i * 3], t[i * 3 + 1], t[i * 3 + 2])) * omega;
            texelP_[i] = float(p);
            rowPower[std::size_t(y)] += p;
        }
        total += rowPower[std::size_t(y)];
    }
    if (!(total > 0.0)) {  // black: nothing to aim at, sample the sphere uniformly
        uniform_ = true;
        texelP_.clear();
        return;
    }
    rowCdf_.assign(std::size_t(height_) + 1, 0.f);
    colCdf_.assign(std::size_t(height_) * std::size_t(width_ + 1), 0.f);
    double acc = 0.0;
    for (int y = 0; y < height_; ++y) {
        acc += rowPower[std::size_t(y)];
        rowCdf_[std::size_t(y) + 1] = float(acc / total);
        double racc = 0.0;
        float* cdf = &colCdf_[std::size_t(y) * std::size_t(width_ + 1)];
        for (int x = 0; x < width_; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(width_) + std::size_t(x);
            racc += texelP_[i];
            cdf[x + 1] = rowPower[std::size_t(y)] > 0.0 ? float(racc / rowPower[std::size_t(y)]) : float(x + 1) / width_;
            texelP_[i] = float(texelP_[i] / total);
        }
        cdf[width_] = 1.f;
    }
    rowCdf_[std::size_t(height_)] = 1.f;
}

glm::vec3 EnvironmentSampler::sample(float u1, float u2, float& pdf) const {
    if (uniform_) {
        const float z = 1.f - 2.f * u1, r = std::sqrt(std::max(0.f, 1.f - z * z)), phi = 2.f * kPiF * u2;
        pdf = 1.f / (4.f * kPiF);
        return {r * std::cos(phi), z, r * std::sin(phi)};
    }
    // The row, then the column within it, each by its CDF; a texel of zero
    // probability is never chosen (upper_bound skips flat steps).
    const auto pick = [](const float* cdf, int n, float u, float& within) {
        int i = int(std::upper_bound(cdf + 1, cdf + n + 1, u) - (cdf + 1));
        i = std::clamp(i, 0, n - 1);
        while (i > 0 && cdf[i + 1] <= cdf[i]) --i;  // a flat step at the end (u at 1)
        const float span = cdf[i + 1] - cdf[i];
        within = span > 0.f ? std::clamp((u - cdf[i]) / span, 0.f, 0.99999994f) : 0.5f;
        return i;
    };
    float wy, wx;
    const int y = pick(rowCdf_.data(), height_, u1, wy);
    const int x = pick(&colCdf_[std::size_t(y) * std::size_t(width_ + 1)], width_, u2, wx);
    // Uniform in solid angle within the texel: its density there is constant.
    const double c0 = std::cos(kPiD * y / height_), c1 = std::cos(kPiD * (y + 1) / height_);
    const float cosTheta = float(c0 + (c1 - c0) * wy);
    const float sinTheta = std::sqrt(std::max(0.f, 1.f - cosTheta * cosTheta));
    const float phi = (((float(x) + wx) / float(width_)) - 0.5f) * 2.f * kPiF;
    const float p = texelP_[std::size_t(y) * std::size_t(width_) + std::size_t(x)];
    pdf = float(p / texelSolidAngle(y, width_, height_));
    return {sinTheta * std::sin(phi), cosTheta, -sinTheta * std::cos(phi)};
}

float EnvironmentSampler::pdf(const glm::vec3& dir) const {
    if (uniform_) return 1.f / (4.f * kPiF);
    const glm::vec2 uv = Environment::uvOf(dir);
    const int x = std::min(int(uv.x * float(width_)), width_ - 1);
    const int y = std::min(int(uv.y * float(height_)), height_ - 1);
    return float(texelP_[std::size_t(y) * std::size_t(width_) + std::size_t(x)] / texelSolidAngle(y, width_, height_));
}

Environment skyEnvironment(int width, int height, float sunElevationDeg, float sunLux) {
    const glm::vec3 zenith(0.18f, 0.32f, 0.75f), horizon(0.75f, 0.82f, 0.95f), ground(0.14f, 0.11f, 0.08f);
    const glm::vec3 sunColour(1.f, 0.9f, 0.75f);
    constexpr float kSunRadiusRad = 0.07f;  // about 4 degrees: a few texels even at 128 x 64
    const float elev = sunElevationDeg * kPiF / 180.f;
    const glm::vec3 sunDir(std::cos(elev), std::sin(elev), 0.f);  // toward +X
    const float sunOmega = 2.f * kPiF * (1.f - std::cos(kSunRadiusRad));
    std::vector<float> rgb(std::size_t(width) * std::size_t(height) * 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const glm::vec3 d = Environment::dirOf((x + 0.5f) / float(width), (y + 0.5f) / float(height));
            glm::vec3 l;
            if (d.y >= 0.f) l = glm::mix(horizon, zenith, std::sqrt(d.y));
            else l = glm::mix(ground, 0.5f * ground, std::min(1.f, -4.f * d.y));
            if (glm::dot(d, sunDir) >= std::cos(kSunRadiusRad)) l += sunColour * (sunLux / sunOmega);
            const std::size_t i = (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3;
            rgb[i] = l.x;
            rgb[i + 1] = l.y;
            rgb[i + 2] = l.z;
        }
    Environment e = Environment::image(width, height, std::move(rgb), 1.f);
    e.source = "generated:sky";
    return e;
}

}  // namespace vpl
