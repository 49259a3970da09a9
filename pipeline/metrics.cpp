#include "pipeline/metrics.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace vpl {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;

// sRGB primaries with the D65 white, as CIE XYZ (rows X, Y, Z); the rows sum
// to the white point below, so greys have a* = b* = 0.
constexpr double kXyzFromLinear[3][3] = {{0.4124564, 0.3575761, 0.1804375},
                                         {0.2126729, 0.7151522, 0.0721750},
                                         {0.0193339, 0.1191920, 0.9503041}};
constexpr double kLinearFromXyz[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                                         {-0.9692660, 1.8760108, 0.0415560},
                                         {0.0556434, -0.2040259, 1.0572252}};
constexpr double kWhite[3] = {0.95047, 1.0, 1.08883};
// CIE's exact constants for the piecewise cube root of CIELAB.
constexpr double kLabEpsilon = 216.0 / 24389.0;
constexpr double kLabKappa = 24389.0 / 27.0;

double decodeSrgb(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double encodeSrgb(double c) { return c < 0.0031308 ? c * 12.92 : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055; }

double labF(double t) { return t > kLabEpsilon ? std::cbrt(t) : (kLabKappa * t + 16.0) / 116.0; }
double labFInverse(double f) {
    const double f3 = f * f * f;
    return f3 > kLabEpsilon ? f3 : (116.0 * f - 16.0) / kLabKappa;
}

// Linear sRGB of a CIELAB colour (may be outside [0, 1]: out of gamut).
std::array<double, 3> linearFromLab(const Lab& lab) {
    const double fy = (lab.L + 16.0) / 116.0, fx = fy + lab.a / 500.0, fz = fy - lab.b / 200.0;
    const double xyz[3] = {labFInverse(fx) * kWhite[0], labFInverse(fy) * kWhite[1], labFInverse(fz) * kWhite[2]};
    std::array<double, 3> rgb{};
    for (int r = 0; r < 3; ++r)
        rgb[r] = kLinearFromXyz[r][0] * xyz[0] + kLinearFromXyz[r][1] * xyz[1] + kLinearFromXyz[r][2] * xyz[2];
    return rgb;
}

// Hue angle in degrees, [0, 360); 0 for the achromatic axis, as Sharma et al. define it.
double hueDeg(double b, double a) {
    if (a == 0.0 && b == 0.0) return 0.0;
    const double h = std::atan2(b, a) * kDegPerRad;
    return h < 0.0 ? h + 360.0 : h;
}

double pow7(double x) {
    const double x2 = x * x;
    return x2 * x2 * x2 * x;
}

}  // namespace

void RadianceErrors::add(const std::vector<float>& image, const std::vector<float>& reference) {
    const std::size_t n = std::min(image.size(), reference.size());
    for (std::size_t i = 0; i < n; ++i) {
        const double v = image[i], r = reference[i];
        const double d = v - r, rel = d * d / ((r + kRelEpsilon) * (r + kRelEpsilon));
        if (!std::isfinite(d) || !std::isfinite(rel)) {
            ++skipped;
            continue;
        }
        sumRelSq += rel;
        sumSq += d * d;
        maxAbs = std::max(maxAbs, std::abs(d));
        ++count;
    }
    for (std::size_t p = 0; p < n; p += 3) {
        bool imageBad = false, referenceBad = false;
        for (std::size_t i = p; i < std::min(p + 3, n); ++i) {
            imageBad |= !std::isfinite(image[i]);
            referenceBad |= !std::isfinite(reference[i]);
        }
        nonFiniteImagePixels += imageBad;
        nonFiniteReferencePixels += referenceBad;
    }
}

void RadianceErrors::merge(const RadianceErrors& o) {
    sumRelSq += o.sumRelSq;
    sumSq += o.sumSq;
    maxAbs = std::max(maxAbs, o.maxAbs);
    count += o.count;
    skipped += o.skipped;
    nonFiniteImagePixels += o.nonFiniteImagePixels;
    nonFiniteReferencePixels += o.nonFiniteReferencePixels;
}

double RadianceErrors::rmse() const { return count ? std::sqrt(sumSq / double(count)) : 0.0; }

RadianceErrors radianceErrors(const std::vector<float>& image, const std::vector<float>& reference) {
    RadianceErrors e;
    e.add(image, reference);
    return e;
}

Lab labFromSrgb8(std::uint8_t r8, std::uint8_t g8, std::uint8_t b8) {
    const double rgb[3] = {decodeSrgb(r8 / 255.0), decodeSrgb(g8 / 255.0), decodeSrgb(b8 / 255.0)};
    double f[3];
    for (int r = 0; r < 3; ++r) {
        const double xyz = kXyzFromLinear[r][0] * rgb[0] + kXyzFromLinear[r][1] * rgb[1] + kXyzFromLinear[r][2] * rgb[2];
        f[r] = labF(xyz / kWhite[r]);
    }
    return {116.0 * f[1] - 16.0, 500.0 * (f[0] - f[1]), 200.0 * (f[1] - f[2])};
}

// Sharma, Wu, Dalal (2005), equations (2) to (22), with kL = kC = kH = 1.
double ciede2000(const Lab& x, const Lab& y) {
    const double c1 = std::hypot(x.a, x.b), c2 = std::hypot(y.a, y.b);
    const double cMean7 = pow7((c1 + c2) * 0.5);
    const double g = 0.5 * (1.0 - std::sqrt(cMean7 / (cMean7 + pow7(25.0))));
    const double a1 = (1.0 + g) * x.a, a2 = (1.0 + g) * y.a;
    const double c1p = std::hypot(a1, x.b), c2p = std::hypot(a2, y.b);
    const double h1p = hueDeg(x.b, a1), h2p = hueDeg(y.b, a2);

    const double dLp = y.L - x.L, dCp = c2p - c1p;
    const bool achromatic = c1p * c2p == 0.0;
    double dhp = 0.0;
    if (!achromatic) {
        dhp = h2p - h1p;
        if (dhp > 180.0) dhp -= 360.0;
        else if (dhp < -180.0) dhp += 360.0;
    }
    const double dHp = 2.0 * std::sqrt(c1p * c2p) * std::sin(dhp * 0.5 / kDegPerRad);

    const double lMean = (x.L + y.L) * 0.5, cMeanP = (c1p + c2p) * 0.5;
    double hMean = h1p + h2p;
    if (!achromatic) {
        if (std::abs(h1p - h2p) <= 180.0) hMean *= 0.5;
        else if (hMean < 360.0) hMean = (hMean + 360.0) * 0.5;
        else hMean = (hMean - 360.0) * 0.5;
    }
    const double rad = 1.0 / kDegPerRad;
    const double t = 1.0 - 0.17 * std::cos((hMean - 30.0) * rad) + 0.24 * std::cos(2.0 * hMean * rad) +
                     0.32 * std::cos((3.0 * hMean + 6.0) * rad) - 0.20 * std::cos((4.0 * hMean - 63.0) * rad);
    const double dTheta = 30.0 * std::exp(-((hMean - 275.0) / 25.0) * ((hMean - 275.0) / 25.0));
    const double cMeanP7 = pow7(cMeanP);
    const double rc = 2.0 * std::sqrt(cMeanP7 / (cMeanP7 + pow7(25.0)));
    const double l50 = (lMean - 50.0) * (lMean - 50.0);
    const double sl = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);
    const double sc = 1.0 + 0.045 * cMeanP;
    const double sh = 1.0 + 0.015 * cMeanP * t;
    const double rt = -std::sin(2.0 * dTheta * rad) * rc;
    const double tl = dLp / sl, tc = dCp / sc, th = dHp / sh;
    return std::sqrt(std::max(0.0, tl * tl + tc * tc + th * th + rt * tc * th));
}

std::vector<float> deltaE00PerPixel(const std::vector<std::uint8_t>& image, const std::vector<std::uint8_t>& reference) {
    const std::size_t n = std::min(image.size(), reference.size()) / 4;
    std::vector<float> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* p = &image[i * 4];
        const std::uint8_t* q = &reference[i * 4];
        out[i] = p[0] == q[0] && p[1] == q[1] && p[2] == q[2]
                     ? 0.f
                     : float(ciede2000(labFromSrgb8(p[0], p[1], p[2]), labFromSrgb8(q[0], q[1], q[2])));
    }
    return out;
}

Distribution distributionOf(std::vector<float> values) {
    Distribution d;
    d.count = values.size();
    if (values.empty()) return d;
    double sum = 0;
    for (float v : values) sum += v;
    d.mean = sum / double(values.size());
    const std::size_t rank = std::size_t(std::ceil(0.95 * double(values.size())));
    const std::size_t k = std::max<std::size_t>(rank, 1) - 1;
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    d.p95 = values[k];
    d.max = *std::max_element(values.begin(), values.end());
    return d;
}

std::vector<float> relativeErrorPerPixel(const std::vector<float>& image, const std::vector<float>& reference) {
    const std::size_t n = std::min(image.size(), reference.size()) / 3;
    std::vector<float> out(n, 0.f);
    for (std::size_t i = 0; i < n; ++i) {
        double sum = 0;
        for (int c = 0; c < 3; ++c) {
            const double v = image[i * 3 + c], r = reference[i * 3 + c];
            const double e = std::abs(v - r) / (std::abs(r) + RadianceErrors::kRelEpsilon);
            if (std::isfinite(e)) sum += e;
        }
        out[i] = float(sum / 3.0);
    }
    return out;
}

void falseColour(double t, std::uint8_t rgb[3]) {
    // 256 levels, each the most saturated colour (up to chroma 60) of its
    // lightness and hue that sRGB can show; built once.
    static const std::array<std::array<std::uint8_t, 3>, 256> kRamp = [] {
        std::array<std::array<std::uint8_t, 3>, 256> ramp{};
        for (int i = 0; i < 256; ++i) {
            const double s = i / 255.0;
            const double lightness = 10.0 + 85.0 * s;
            const double hue = (290.0 + 160.0 * s) / kDegPerRad;
            auto inGamut = [&](double chroma) {
                const auto rgb = linearFromLab({lightness, chroma * std::cos(hue), chroma * std::sin(hue)});
                return rgb[0] >= 0 && rgb[0] <= 1 && rgb[1] >= 0 && rgb[1] <= 1 && rgb[2] >= 0 && rgb[2] <= 1;
            };
            double lo = 0.0, hi = 60.0;
            if (inGamut(hi)) lo = hi;
            for (int k = 0; k < 40 && hi - lo > 1e-4; ++k) {
                const double mid = 0.5 * (lo + hi);
                (inGamut(mid) ? lo : hi) = mid;
            }
            const auto lin = linearFromLab({lightness, lo * std::cos(hue), lo * std::sin(hue)});
            for (int c = 0; c < 3; ++c)
                ramp[i][c] = std::uint8_t(std::lround(std::clamp(encodeSrgb(std::clamp(lin[c], 0.0, 1.0)), 0.0, 1.0) * 255.0));
        }
        return ramp;
    }();
    const double clamped = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 1.0;
    const auto& c = kRamp[std::size_t(std::lround(clamped * 255.0))];
    rgb[0] = c[0], rgb[1] = c[1], rgb[2] = c[2];
}

std::vector<std::uint8_t> falseColourImage(const std::vector<float>& values, double maxValue) {
    std::vector<std::uint8_t> out(values.size() * 4, 255);
    const double scale = maxValue > 0 ? 1.0 / maxValue : 1.0;
    for (std::size_t i = 0; i < values.size(); ++i) falseColour(double(values[i]) * scale, &out[i * 4]);
    return out;
}

void RadianceSums::add(const std::vector<float>& linearRgb) {
    static constexpr double kWeight[3] = {0.2126, 0.7152, 0.0722};
    for (std::size_t i = 0; i < linearRgb.size(); ++i) {
        if (!std::isfinite(linearRgb[i])) continue;
        rgb[i % 3] += linearRgb[i];
        luminance += kWeight[i % 3] * linearRgb[i];
    }
}

void FlickerSum::add(const std::vector<float>& imageBefore, const std::vector<float>& image,
                     const std::vector<float>& referenceBefore, const std::vector<float>& reference) {
    for (std::size_t i = 0; i + 2 < reference.size(); i += 3) {
        double refNow = 0, refBefore = 0, change = 0;
        for (int c = 0; c < 3; ++c) {
            refNow += reference[i + c];
            refBefore += referenceBefore[i + c];
            change += (image[i + c] - imageBefore[i + c]) - (reference[i + c] - referenceBefore[i + c]);
        }
        if (!std::isfinite(change) || std::abs(refNow - refBefore) >= 0.02 * (refNow + 0.01)) continue;
        sum += std::abs(change) / (refNow + 0.01);
        ++pixels;
    }
}

double median(std::vector<double> values) {
    if (values.empty()) return 0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace vpl
