// Image metrics on images whose differences are known: every expected number
// below is worked out by hand from the definitions in pipeline/metrics.h, and
// CIEDE2000 is checked against the 34 test pairs Sharma, Wu and Dalal (2005)
// published with the formula (their Table 1).
#include "pipeline/display.h"
#include "pipeline/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace vpl;

namespace {

struct Pair {
    Lab x, y;
    double deltaE;
};

// Sharma, Wu, Dalal, "The CIEDE2000 color-difference formula: implementation
// notes, supplementary test data, and mathematical observations", Color
// Research & Application 30(1), 2005, Table 1 (L*, a*, b* of each pair, dE00).
const Pair kSharmaPairs[] = {
    {{50.0000, 2.6772, -79.7751}, {50.0000, 0.0000, -82.7485}, 2.0425},
    {{50.0000, 3.1571, -77.2803}, {50.0000, 0.0000, -82.7485}, 2.8615},
    {{50.0000, 2.8361, -74.0200}, {50.0000, 0.0000, -82.7485}, 3.4412},
    {{50.0000, -1.3802, -84.2814}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -1.1848, -84.8006}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -0.9009, -85.5211}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, 0.0000, 0.0000}, {50.0000, -1.0000, 2.0000}, 2.3669},
    {{50.0000, -1.0000, 2.0000}, {50.0000, 0.0000, 0.0000}, 2.3669},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0009}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0010}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0011}, 7.2195},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0012}, 7.2195},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0009, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0010, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0011, -2.4900}, 4.7461},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 0.0000, -2.5000}, 4.3065},
    {{50.0000, 2.5000, 0.0000}, {73.0000, 25.0000, -18.0000}, 27.1492},
    {{50.0000, 2.5000, 0.0000}, {61.0000, -5.0000, 29.0000}, 22.8977},
    {{50.0000, 2.5000, 0.0000}, {56.0000, -27.0000, -3.0000}, 31.9030},
    {{50.0000, 2.5000, 0.0000}, {58.0000, 24.0000, 15.0000}, 19.4535},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.1736, 0.5854}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2972, 0.0000}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 1.8634, 0.5757}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2592, 0.3350}, 1.0000},
    {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
    {{63.0109, -31.0961, -5.8663}, {62.8187, -29.7946, -4.0864}, 1.2630},
    {{61.2901, 3.7196, -5.3901}, {61.4292, 2.2480, -4.9620}, 1.8731},
    {{35.0831, -44.1164, 3.7933}, {35.0232, -40.0716, 1.5901}, 1.8645},
    {{22.7233, 20.0904, -46.6940}, {23.0331, 14.9730, -42.5619}, 2.0373},
    {{36.4612, 47.8580, 18.3852}, {36.2715, 50.5065, 21.2231}, 1.4146},
    {{90.8027, -2.0831, 1.4410}, {91.1528, -1.6435, 0.0447}, 1.4441},
    {{90.9257, -0.5406, -0.9208}, {88.6381, -0.8985, -0.7239}, 1.5381},
    {{6.7747, -0.2908, -2.4247}, {5.8714, -0.0985, -2.2286}, 0.6377},
    {{2.0776, 0.0795, -1.1350}, {0.9033, -0.0636, -0.5514}, 0.9082},
};

}  // namespace

TEST(Ciede2000, MatchesSharmaWuDalalTestData) {
    ASSERT_EQ(std::size(kSharmaPairs), 34u);
    for (std::size_t i = 0; i < std::size(kSharmaPairs); ++i) {
        const Pair& p = kSharmaPairs[i];
        // The table gives four decimals.
        EXPECT_NEAR(ciede2000(p.x, p.y), p.deltaE, 5e-5) << "pair " << i + 1;
        EXPECT_NEAR(ciede2000(p.y, p.x), p.deltaE, 5e-5) << "pair " << i + 1 << " swapped";
    }
}

TEST(Ciede2000, IsZeroForEqualColours) {
    EXPECT_EQ(ciede2000({50, 10, -20}, {50, 10, -20}), 0.0);
    EXPECT_EQ(ciede2000({0, 0, 0}, {0, 0, 0}), 0.0);
}

TEST(Lab, SrgbPrimariesAndGreysHaveTheirKnownCoordinates) {
    const Lab white = labFromSrgb8(255, 255, 255);
    EXPECT_NEAR(white.L, 100.0, 1e-4);
    EXPECT_NEAR(white.a, 0.0, 1e-3);
    EXPECT_NEAR(white.b, 0.0, 1e-3);
    const Lab black = labFromSrgb8(0, 0, 0);
    EXPECT_NEAR(black.L, 0.0, 1e-9);
    // sRGB red in CIELAB (D65), as colour references list it: (53.24, 80.09, 67.20).
    const Lab red = labFromSrgb8(255, 0, 0);
    EXPECT_NEAR(red.L, 53.24, 0.01);
    EXPECT_NEAR(red.a, 80.09, 0.01);
    EXPECT_NEAR(red.b, 67.20, 0.01);
    // Greys are achromatic; middle grey 119 is L* 50 within a unit.
    for (int v : {1, 64, 119, 200}) {
        const Lab g = labFromSrgb8(std::uint8_t(v), std::uint8_t(v), std::uint8_t(v));
        EXPECT_NEAR(g.a, 0.0, 1e-3) << v;
        EXPECT_NEAR(g.b, 0.0, 1e-3) << v;
    }
    EXPECT_NEAR(labFromSrgb8(119, 119, 119).L, 50.0, 1.0);
}

TEST(RadianceErrors, ConstantOffsetGivesKnownNumbers) {
    // Reference 1 everywhere, image 1.1: every term is d = 0.1.
    const std::vector<float> ref(4 * 4 * 3, 1.f), img(4 * 4 * 3, 1.1f);
    const RadianceErrors e = radianceErrors(img, ref);
    EXPECT_EQ(e.count, 48u);
    EXPECT_NEAR(e.rmse(), 0.1, 1e-6);
    EXPECT_NEAR(e.maxAbs, 0.1, 1e-6);
    EXPECT_NEAR(e.relMse(), 0.01 / (1.01 * 1.01), 1e-7);
}

TEST(RadianceErrors, MixedPixelsWorkedByHand) {
    // Two pixels: image (1.5, 0.25, 0), (3, 1, 0.125); reference (1, 0.25, 0.5), (2, 0, 0.125).
    const std::vector<float> img = {1.5f, 0.25f, 0.f, 3.f, 1.f, 0.125f};
    const std::vector<float> ref = {1.f, 0.25f, 0.5f, 2.f, 0.f, 0.125f};
    const RadianceErrors e = radianceErrors(img, ref);
    // Squared differences 0.25, 0, 0.25, 1, 1, 0; relative ones over (r + 0.01)^2.
    const double rel = (0.25 / (1.01 * 1.01) + 0.0 + 0.25 / (0.51 * 0.51) + 1.0 / (2.01 * 2.01) + 1.0 / (0.01 * 0.01) + 0.0) / 6.0;
    EXPECT_NEAR(e.relMse(), rel, rel * 1e-9);
    EXPECT_NEAR(e.rmse(), std::sqrt(2.5 / 6.0), 1e-9);
    EXPECT_NEAR(e.maxAbs, 1.0, 1e-9);
    // Identical images: everything 0.
    const RadianceErrors same = radianceErrors(ref, ref);
    EXPECT_EQ(same.relMse(), 0.0);
    EXPECT_EQ(same.rmse(), 0.0);
    EXPECT_EQ(same.maxAbs, 0.0);
}

TEST(RadianceErrors, NonFiniteTermsAreSkippedAndCounted) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const std::vector<float> img = {nan, 2.f, inf, 1.f, 1.f, 1.f};
    const std::vector<float> ref = {1.f, 1.f, 1.f, 1.f, 1.f, 1.f};
    const RadianceErrors e = radianceErrors(img, ref);
    EXPECT_EQ(e.skipped, 2u);
    EXPECT_EQ(e.count, 4u);
    EXPECT_NEAR(e.rmse(), std::sqrt(1.0 / 4.0), 1e-9);
}

// Pixels, not values: two bad channels of one pixel count once; each side on its own.
TEST(RadianceErrors, NonFinitePixelsAreCountedPerSide) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const std::vector<float> img = {nan, inf, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f, -inf};
    const std::vector<float> ref = {1.f, 1.f, 1.f, nan, 1.f, 1.f, 1.f, 1.f, 1.f};
    RadianceErrors e = radianceErrors(img, ref);
    EXPECT_EQ(e.nonFiniteImagePixels, 2u);
    EXPECT_EQ(e.nonFiniteReferencePixels, 1u);
    e.merge(radianceErrors(ref, ref));  // its one NaN pixel on both sides
    EXPECT_EQ(e.nonFiniteImagePixels, 3u);
    EXPECT_EQ(e.nonFiniteReferencePixels, 2u);
    // An all-NaN image has no finite term: its relMSE alone (0) would pass any threshold.
    const RadianceErrors allNan = radianceErrors(std::vector<float>(12, nan), std::vector<float>(12, 1.f));
    EXPECT_EQ(allNan.relMse(), 0.0);
    EXPECT_EQ(allNan.nonFiniteImagePixels, 4u);
}

TEST(RadianceErrors, MergingFramesEqualsOneLongImage) {
    const std::vector<float> a = {0.f, 1.f, 2.f}, b = {0.5f, 1.f, 1.f};
    const std::vector<float> c = {4.f, 4.f, 4.f}, d = {3.f, 3.f, 6.f};
    RadianceErrors merged = radianceErrors(a, b);
    merged.merge(radianceErrors(c, d));
    const RadianceErrors whole = radianceErrors({0.f, 1.f, 2.f, 4.f, 4.f, 4.f}, {0.5f, 1.f, 1.f, 3.f, 3.f, 6.f});
    EXPECT_DOUBLE_EQ(merged.relMse(), whole.relMse());
    EXPECT_DOUBLE_EQ(merged.rmse(), whole.rmse());
    EXPECT_EQ(merged.maxAbs, 2.0);
}

TEST(Distribution, MeanPercentileAndMaximumOfKnownValues) {
    std::vector<float> v;
    for (int i = 100; i >= 1; --i) v.push_back(float(i));  // 1..100, unsorted
    const Distribution d = distributionOf(v);
    EXPECT_DOUBLE_EQ(d.mean, 50.5);
    EXPECT_EQ(d.p95, 95.0);  // nearest rank: the 95th smallest of 100
    EXPECT_EQ(d.max, 100.0);
    EXPECT_EQ(distributionOf({7.f}).p95, 7.0);
    EXPECT_EQ(distributionOf({}).count, 0u);
}

TEST(DeltaE00PerPixel, ZeroForEqualPixelsAndTheFormulaElsewhere) {
    // Two pixels: equal, then white against mid grey.
    const std::vector<std::uint8_t> a = {10, 200, 30, 255, 255, 255, 255, 255};
    const std::vector<std::uint8_t> b = {10, 200, 30, 0, 119, 119, 119, 255};  // alpha is ignored
    const auto de = deltaE00PerPixel(a, b);
    ASSERT_EQ(de.size(), 2u);
    EXPECT_EQ(de[0], 0.f);
    EXPECT_NEAR(de[1], ciede2000(labFromSrgb8(255, 255, 255), labFromSrgb8(119, 119, 119)), 1e-4);
    EXPECT_GT(de[1], 30.f);  // white vs middle grey is a large difference
}

TEST(RelativeError, PerPixelMeanOverChannels) {
    const auto r = relativeErrorPerPixel({1.1f, 1.f, 0.f}, {1.f, 1.f, 0.f});
    ASSERT_EQ(r.size(), 1u);
    EXPECT_NEAR(r[0], (0.1 / 1.01) / 3.0, 1e-6);
}

TEST(FalseColour, LightnessRisesWithTheValue) {
    double previousL = -1;
    for (int i = 0; i <= 256; i += 16) {
        std::uint8_t c[3];
        falseColour(std::min(i, 255) / 255.0, c);
        const double L = labFromSrgb8(c[0], c[1], c[2]).L;
        EXPECT_GT(L, previousL + 3.0) << "level " << i;  // 16 levels are ~5.3 L* apart by design
        previousL = L;
    }
    std::uint8_t lo[3], hi[3];
    falseColour(0.0, lo);
    falseColour(1.0, hi);
    EXPECT_NEAR(labFromSrgb8(lo[0], lo[1], lo[2]).L, 10.0, 1.0);
    EXPECT_NEAR(labFromSrgb8(hi[0], hi[1], hi[2]).L, 95.0, 1.0);
    // Out-of-range values clamp to the ends.
    std::uint8_t below[3], above[3];
    falseColour(-3.0, below);
    falseColour(7.0, above);
    EXPECT_EQ(std::vector<int>(below, below + 3), std::vector<int>(lo, lo + 3));
    EXPECT_EQ(std::vector<int>(above, above + 3), std::vector<int>(hi, hi + 3));
}

TEST(FalseColour, ImageMapsValuesOverTheScale) {
    const auto img = falseColourImage({0.f, 5.f, 10.f, 20.f}, 10.0);
    ASSERT_EQ(img.size(), 16u);
    std::uint8_t top[3], mid[3], bottom[3];
    falseColour(1.0, top);
    falseColour(0.5, mid);
    falseColour(0.0, bottom);
    EXPECT_EQ(img[0], bottom[0]);
    EXPECT_EQ(img[4], mid[0]);
    EXPECT_EQ(img[8], top[0]);
    EXPECT_EQ(img[12], top[0]);  // beyond the scale: clamped
    EXPECT_EQ(img[3], 255);
}

TEST(Display, ResolveShaderToneMapsAndEncodes) {
    // Clamp tone map at EV 0: radiance 1 is white, 0.5 encodes to sRGB 188 (0.7354 * 255).
    const auto px = displayRgba8({1.f, 0.5f, 0.f}, 0.f, ToneMap::Clamp);
    EXPECT_EQ(px[0], 255);
    EXPECT_EQ(px[1], 188);
    EXPECT_EQ(px[2], 0);
    EXPECT_EQ(px[3], 255);
    // +1 EV doubles: 0.25 becomes 0.5.
    EXPECT_EQ(displayRgba8({0.25f, 0.f, 0.f}, 1.f, ToneMap::Clamp)[0], 188);
    // Reinhard: x / (1 + x); ACES fit at x = 1: 2.54 / 3.16 = 0.8038.
    EXPECT_NEAR(toneMap(glm::vec3(1.f), ToneMap::Reinhard).x, 0.5f, 1e-6f);
    EXPECT_NEAR(toneMap(glm::vec3(1.f), ToneMap::Aces).x, 2.54f / 3.16f, 1e-6f);
    // Non-finite radiance shows as black, as the shader's finiteOrZero makes it.
    EXPECT_EQ(displayRgba8({std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f}, 0.f, ToneMap::Aces)[0], 0);
    // Huge radiance is white under every tone map, as in the shader, which
    // bounds x before ACES squares it (1e20^2 overflows: Inf / Inf is NaN).
    for (ToneMap op : {ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp, ToneMap::PbrNeutral})
        for (float big : {1e19f, 1e20f, 3e38f}) EXPECT_EQ(displayRgba8({big, 0.f, 0.f}, 0.f, op)[0], 255) << big;
    // sRGB round trip.
    for (float v : {0.f, 0.002f, 0.1f, 0.5f, 1.f}) EXPECT_NEAR(srgbDecode(srgbEncode(v)), v, 1e-6f);
}

TEST(Metrics, MedianOfOddEvenAndEmptyLists) {
    EXPECT_EQ(vpl::median({3, 1, 2}), 2.0);
    EXPECT_EQ(vpl::median({4, 1, 3, 2}), 2.5);
    EXPECT_EQ(vpl::median({}), 0.0);
}

TEST(Metrics, RadianceSumsWeighLuminanceAndSkipNonFinite) {
    RadianceSums s;
    s.add({1.f, 2.f, 4.f, std::numeric_limits<float>::quiet_NaN(), 1.f, std::numeric_limits<float>::infinity()});
    EXPECT_DOUBLE_EQ(s.rgb[0], 1.0);
    EXPECT_DOUBLE_EQ(s.rgb[1], 3.0);
    EXPECT_DOUBLE_EQ(s.rgb[2], 4.0);
    EXPECT_DOUBLE_EQ(s.luminance, 0.2126 + 0.7152 * 3 + 0.0722 * 4);
}

// Two pixels: one lit by a light that moves (the reference changes a lot,
// not counted), one that should stay steady; the image flickers there by 0.1
// against the reference's 1.0 (+ 0.01).
TEST(Metrics, FlickerCountsOnlyChangeTheReferenceDoesNotHave) {
    const std::vector<float> ref0 = {1, 0, 0, 0.5f, 0.25f, 0.25f}, ref1 = {3, 0, 0, 0.5f, 0.25f, 0.25f};
    FlickerSum steady;
    steady.add(ref0, ref1, ref0, ref1);  // the image follows the reference exactly
    EXPECT_EQ(steady.pixels, 1u);
    EXPECT_DOUBLE_EQ(steady.mean(), 0.0);
    std::vector<float> img1 = ref1;
    img1[3] += 0.1f;
    FlickerSum flicker;
    flicker.add(ref0, img1, ref0, ref1);
    EXPECT_NEAR(flicker.mean(), 0.1 / 1.01, 1e-6);
    EXPECT_EQ(FlickerSum{}.mean(), 0.0);
}

// Khronos PBR Neutral: a base colour c under unit white light, c + 0.04 with
// its Fresnel reflection, displays as c where c's channels lie in [0.04, 0.76]
// (the offset is 0.04 once the smallest channel is past 0.08); above, the
// peak is compressed below 1 and the hue is kept: channel order stays, and
// very bright colours go to white rather than clip per channel.
TEST(Display, PbrNeutralKeepsBaseColoursAndCompressesTowardsWhite) {
    for (const glm::vec3 c : {glm::vec3(0.5f, 0.3f, 0.1f), glm::vec3(0.76f, 0.05f, 0.2f), glm::vec3(0.04f)}) {
        const glm::vec3 shown = toneMap(c + 0.04f, ToneMap::PbrNeutral);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(shown[k], c[k], 1e-6f) << k;
    }
    const glm::vec3 bright = toneMap(glm::vec3(3.f, 1.5f, 0.5f), ToneMap::PbrNeutral);
    EXPECT_LT(bright.x, 1.f);
    EXPECT_GT(bright.x, bright.y);
    EXPECT_GT(bright.y, bright.z);
    const glm::vec3 blinding = toneMap(glm::vec3(1e6f, 5e5f, 1e5f), ToneMap::PbrNeutral);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(blinding[k], 1.f, 1e-3f) << k;
    EXPECT_EQ(toneMap(glm::vec3(0.f), ToneMap::PbrNeutral), glm::vec3(0.f));
}
