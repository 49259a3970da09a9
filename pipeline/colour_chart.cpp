#include "pipeline/colour_chart.h"

#include "pipeline/display.h"

#include <algorithm>
#include <cmath>

namespace vpl {

namespace {

// IEC 61966-2-1: linear sRGB (D65) to CIE XYZ, columns are the primaries.
const glm::dmat3 kXyzFromSrgb = glm::transpose(glm::dmat3(0.4124564, 0.3575761, 0.1804375,  //
                                                          0.2126729, 0.7151522, 0.0721750,  //
                                                          0.0193339, 0.1191920, 0.9503041));
// Bradford chromatic adaptation D65 -> D50 (as tabulated by Lindbloom).
const glm::dmat3 kD50FromD65 = glm::transpose(glm::dmat3(1.0478112, 0.0228866, -0.0501270,  //
                                                         0.0295424, 0.9904844, -0.0170491,  //
                                                         -0.0092345, 0.0150436, 0.7521316));
const glm::dvec3 kWhiteD50(0.96422, 1.0, 0.82521);

// CIE 1976 L*a*b* companding and its inverse.
double labF(double t) {
    const double e = 216.0 / 24389.0, k = 24389.0 / 27.0;
    return t > e ? std::cbrt(t) : (k * t + 16.0) / 116.0;
}
double labFInverse(double f) {
    const double e = 216.0 / 24389.0, k = 24389.0 / 27.0;
    const double f3 = f * f * f;
    return f3 > e ? f3 : (116.0 * f - 16.0) / k;
}

double luminance(const glm::dvec3& rgb) { return (kXyzFromSrgb * rgb).y; }

}  // namespace

const std::array<ColourPatch, 24>& colourCheckerPatches() {
    // X-Rite, "ColorChecker Classic" reference data for charts made after
    // November 2014 (CIELAB, D50, 2°, measured M0 with an i1Pro 2).
    static const std::array<ColourPatch, 24> patches = {{
        {"dark skin", {37.54, 14.37, 14.92}},     {"light skin", {64.66, 19.27, 17.50}},
        {"blue sky", {49.32, -3.82, -22.54}},     {"foliage", {43.46, -12.74, 22.72}},
        {"blue flower", {54.94, 9.61, -24.79}},   {"bluish green", {70.48, -32.26, -0.37}},
        {"orange", {62.73, 35.83, 56.50}},        {"purplish blue", {39.43, 10.75, -45.17}},
        {"moderate red", {50.57, 48.64, 16.67}},  {"purple", {30.10, 22.54, -20.87}},
        {"yellow green", {71.77, -24.13, 58.19}}, {"orange yellow", {71.51, 18.24, 67.37}},
        {"blue", {28.37, 15.42, -49.80}},         {"green", {54.38, -39.72, 32.27}},
        {"red", {42.43, 51.05, 28.62}},           {"yellow", {81.80, 2.67, 80.41}},
        {"magenta", {50.63, 51.28, -14.12}},      {"cyan", {49.57, -29.71, -28.32}},
        {"white 9.5", {95.19, -1.03, 2.93}},      {"neutral 8", {81.29, -0.57, 0.44}},
        {"neutral 6.5", {66.89, -0.75, -0.06}},   {"neutral 5", {50.76, -0.13, 0.14}},
        {"neutral 3.5", {35.63, -0.46, -0.48}},   {"black 2", {20.64, 0.07, -0.46}},
    }};
    return patches;
}

glm::dvec3 linearSrgbFromLabD50(const Lab& lab) {
    const double fy = (lab.L + 16.0) / 116.0;
    const glm::dvec3 xyzD50 =
        kWhiteD50 * glm::dvec3(labFInverse(fy + lab.a / 500.0), labFInverse(fy), labFInverse(fy - lab.b / 200.0));
    return glm::inverse(kD50FromD65 * kXyzFromSrgb) * xyzD50;
}

Lab labD50FromLinearSrgb(const glm::dvec3& rgb) {
    const glm::dvec3 t = (kD50FromD65 * kXyzFromSrgb * rgb) / kWhiteD50;
    const double fx = labF(t.x), fy = labF(t.y), fz = labF(t.z);
    return Lab{116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

glm::vec3 patchAlbedo(int patch) {
    return glm::clamp(glm::vec3(linearSrgbFromLabD50(colourCheckerPatches()[std::size_t(patch)].labD50)), 0.f, 1.f);
}

glm::vec3 patchCentre(int patch) {
    const int row = patch / kChartColumns, col = patch % kChartColumns;
    return {(float(col) - 0.5f * float(kChartColumns - 1)) * kChartPitchM,
            kChartCentreY + (0.5f * float(kChartRows - 1) - float(row)) * kChartPitchM, kChartPatchZ};
}

glm::vec3 chartLightDirection() { return glm::normalize(glm::vec3(0.f, -1.f, -1.f)); }

float chartLightIntensityLx() { return kChartIlluminanceLx / -chartLightDirection().z; }

PixelRect patchPixels(const FrameCamera& camera, int width, int height, int patch) {
    const glm::vec3 c = patchCentre(patch);
    const float q = 0.25f * kChartPatchSideM;
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (const glm::vec2 corner : {glm::vec2(-q, -q), glm::vec2(q, q)}) {
        const glm::vec4 clip = camera.clipFromView * camera.viewFromWorld * glm::vec4(c + glm::vec3(corner, 0.f), 1.f);
        if (clip.w <= 0.f) return {};
        const glm::vec2 ndc = glm::vec2(clip) / clip.w;
        const glm::vec2 px((ndc.x + 1.f) * 0.5f * float(width), (1.f - ndc.y) * 0.5f * float(height));
        lo = glm::min(lo, px);
        hi = glm::max(hi, px);
    }
    // Pixels whose centres lie inside; at least the pixel under the patch's centre (small renders).
    PixelRect r{int(std::ceil(lo.x - 0.5f)), int(std::ceil(lo.y - 0.5f)), int(std::ceil(hi.x - 0.5f)),
                int(std::ceil(hi.y - 0.5f))};
    const glm::vec2 mid = 0.5f * (lo + hi);
    if (r.x1 <= r.x0) r.x1 = (r.x0 = int(std::floor(mid.x))) + 1;
    if (r.y1 <= r.y0) r.y1 = (r.y0 = int(std::floor(mid.y))) + 1;
    r.x0 = std::max(r.x0, 0);
    r.y0 = std::max(r.y0, 0);
    r.x1 = std::min(r.x1, width);
    r.y1 = std::min(r.y1, height);
    if (r.x0 >= r.x1 || r.y0 >= r.y1) return {};
    return r;
}

glm::vec3 meanRadiance(const std::vector<float>& linearRgb, int width, const PixelRect& r) {
    glm::dvec3 sum(0.0);
    int n = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x, ++n)
            for (int c = 0; c < 3; ++c) {
                const float v = linearRgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3 + std::size_t(c)];
                if (std::isfinite(v)) sum[c] += v;
            }
    return n ? glm::vec3(sum / double(n)) : glm::vec3(0.f);
}

float exposureShowingWhite(const glm::vec3& whiteRadiance, ToneMap op) {
    const double target = luminance(glm::dvec3(patchAlbedo(kChartWhitePatch)));
    const auto shown = [&](double ev) {
        return luminance(glm::dvec3(toneMap(whiteRadiance * float(std::exp2(ev)), op)));
    };
    double lo = -40.0, hi = 40.0;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (shown(mid) < target ? lo : hi) = mid;
    }
    return float(0.5 * (lo + hi));
}

namespace {

Lab labOfDisplayed8(const std::uint8_t rgba[4]) {
    glm::dvec3 linear;
    for (int c = 0; c < 3; ++c) linear[c] = srgbDecode(float(rgba[c]) / 255.f);
    return labD50FromLinearSrgb(linear);
}

void summarise(ChartScore& s) {
    s.mean = 0;
    s.worst = -1;
    for (int i = 0; i < 24; ++i) {
        s.mean += s.de00[std::size_t(i)] / 24.0;
        if (s.de00[std::size_t(i)] > s.worst) {
            s.worst = s.de00[std::size_t(i)];
            s.worstPatch = i;
        }
    }
}

}  // namespace

ChartScore scoreChart(const std::array<glm::vec3, 24>& patchRadiance, ToneMap op) {
    ChartScore s;
    s.exposureEv = exposureShowingWhite(patchRadiance[kChartWhitePatch], op);
    std::vector<float> linear;
    for (const glm::vec3& r : patchRadiance) linear.insert(linear.end(), {r.x, r.y, r.z});
    const std::vector<std::uint8_t> shown = displayRgba8(linear, s.exposureEv, op);
    for (int i = 0; i < 24; ++i)
        s.de00[std::size_t(i)] =
            ciede2000(labOfDisplayed8(&shown[std::size_t(i) * 4]), colourCheckerPatches()[std::size_t(i)].labD50);
    summarise(s);
    return s;
}

std::array<double, 24> gamutFloorDe00() {
    std::array<glm::vec3, 24> albedo;
    for (int i = 0; i < 24; ++i) albedo[std::size_t(i)] = patchAlbedo(i);
    std::vector<float> linear;
    for (const glm::vec3& r : albedo) linear.insert(linear.end(), {r.x, r.y, r.z});
    const std::vector<std::uint8_t> shown = displayRgba8(linear, 0.f, ToneMap::Clamp);
    std::array<double, 24> de{};
    for (int i = 0; i < 24; ++i)
        de[std::size_t(i)] =
            ciede2000(labOfDisplayed8(&shown[std::size_t(i) * 4]), colourCheckerPatches()[std::size_t(i)].labD50);
    return de;
}

}  // namespace vpl
