// The colour chart's arithmetic: published Lab (D50) to the albedo a linear
// sRGB renderer uses and back, checked against CIE's definitions, and the
// score of a display that shows every patch's albedo exactly.
#include "pipeline/colour_chart.h"
#include "pipeline/display.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace vpl;

// The conversion against CIE's definitions: L* = 50 is Y = (66/116)^3 =
// 0.18419 whatever the white, and a neutral Lab colour (a = b = 0 under D50)
// is an equal-channel grey in sRGB after the Bradford adaptation to D65.
TEST(ColourChart, MiddleGreyAndNeutralsComeOutAsCieDefinesThem) {
    const glm::dvec3 grey = linearSrgbFromLabD50(Lab{50, 0, 0});
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(grey[c], 0.184186, 5e-5) << c;
    for (int i = 19; i < 24; ++i) {  // neutral 8 ... black 2: |a|, |b| < 0.8
        const glm::vec3 a = patchAlbedo(i);
        EXPECT_LT(std::abs(a.x - a.z) / a.y, 0.05f) << colourCheckerPatches()[std::size_t(i)].name;
    }
}

TEST(ColourChart, LabRoundTripsAndOnlyCyanLiesOutsideSrgb) {
    for (int i = 0; i < 24; ++i) {
        const Lab& lab = colourCheckerPatches()[std::size_t(i)].labD50;
        const glm::dvec3 rgb = linearSrgbFromLabD50(lab);
        const Lab back = labD50FromLinearSrgb(rgb);
        EXPECT_NEAR(back.L, lab.L, 1e-9);
        EXPECT_NEAR(back.a, lab.a, 1e-9);
        EXPECT_NEAR(back.b, lab.b, 1e-9);
        const bool inGamut = glm::all(glm::greaterThanEqual(rgb, glm::dvec3(0.0))) &&
                             glm::all(glm::lessThanEqual(rgb, glm::dvec3(1.0)));
        EXPECT_EQ(inGamut, i != 17) << colourCheckerPatches()[std::size_t(i)].name;
    }
    // Neutral patches are neutral: D50 white maps to D65 white.
    const glm::dvec3 white = linearSrgbFromLabD50(Lab{100, 0, 0});
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(white[c], 1.0, 1e-4);
}

// A perfect renderer (radiance = albedo) through the clamp tone map at the
// white-matching exposure (EV 0) shows the albedo: dE00 is 8-bit rounding
// (< 0.5) except on cyan, whose floor is the sRGB gamut.
TEST(ColourChart, ExactRadianceUnderClampScoresTheGamutFloor) {
    std::array<glm::vec3, 24> radiance;
    for (int i = 0; i < 24; ++i) radiance[std::size_t(i)] = patchAlbedo(i);
    const ChartScore s = scoreChart(radiance, ToneMap::Clamp);
    EXPECT_NEAR(s.exposureEv, 0.f, 1e-4f);
    const auto floor = gamutFloorDe00();
    for (int i = 0; i < 24; ++i) {
        EXPECT_NEAR(s.de00[std::size_t(i)], floor[std::size_t(i)], 1e-9) << i;
        if (i != 17) EXPECT_LT(floor[std::size_t(i)], 0.5) << colourCheckerPatches()[std::size_t(i)].name;
    }
    EXPECT_GT(floor[17], 1.0);  // cyan: out of gamut
    std::printf("[ measured ] gamut floor: cyan dE00 %.2f\n", floor[17]);
    // Twice the light: the exposure takes it back, to the same score.
    for (auto& r : radiance) r *= 2.f;
    const ChartScore twice = scoreChart(radiance, ToneMap::Clamp);
    EXPECT_NEAR(twice.exposureEv, -1.f, 1e-4f);
    EXPECT_NEAR(twice.mean, s.mean, 1e-9);
}

// What each tone map does to an exactly lit chart: the display transform's own
// share of the error, the floor under any render. Printed for docs/accuracy.md's
// reader; asserted only where the curve's shape decides it: the exposure found
// shows the white patch at its luminance whatever the curve.
TEST(ColourChart, EveryToneMapShowsWhiteAtItsLightness) {
    std::array<glm::vec3, 24> radiance;
    for (int i = 0; i < 24; ++i) radiance[std::size_t(i)] = patchAlbedo(i);
    for (ToneMap op : {ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp, ToneMap::PbrNeutral}) {
        const ChartScore s = scoreChart(radiance, op);
        const glm::vec3 shownWhite = toneMap(radiance[kChartWhitePatch] * std::exp2(s.exposureEv), op);
        const glm::vec3 w = patchAlbedo(kChartWhitePatch);
        EXPECT_NEAR(0.2126f * shownWhite.x + 0.7152f * shownWhite.y + 0.0722f * shownWhite.z,
                    0.2126f * w.x + 0.7152f * w.y + 0.0722f * w.z, 2e-4f)
            << toString(op);
        std::printf("[ measured ] %-11s EV %+.3f: dE00 mean %.2f, worst %.2f (%s)\n", toString(op), s.exposureEv,
                    s.mean, s.worst, colourCheckerPatches()[std::size_t(s.worstPatch)].name);
    }
}
