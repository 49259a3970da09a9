#pragma once
// The 24-patch ColorChecker Classic as a measurement: its published colours,
// where each patch sits on the project's generated chart (io/formats/scene_gen.cpp,
// `colour_chart`), and the CIEDE2000 of a displayed patch against its published
// colour at the exposure that shows the white patch at its own lightness.
// Plain math on GLM: the renders come from cli/colour_chart_run.
//
// Colour: published CIELAB values are for D50 (the 2° observer). A chart
// rendered in linear sRGB (D65) gets each patch's albedo by Lab (D50) -> XYZ
// -> Bradford D50 -> D65 -> linear sRGB, clipped to [0, 1] (cyan lies outside
// sRGB's gamut: its clipped albedo is the best an sRGB renderer can show);
// a displayed 8-bit sRGB colour goes back the same way to Lab (D50). For an
// in-gamut patch a display that shows the albedo exactly scores dE00 = 0 up
// to 8-bit rounding.
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/metrics.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vpl {

struct ColourPatch {
    const char* name;
    Lab labD50;  // published CIELAB, D50, 2°
};

// The 24 patches in reading order (rows of six from the top left: dark skin
// ... bluish green, orange ... orange yellow, blue ... cyan, white 9.5 ...
// black 2), X-Rite's values for charts made after November 2014.
const std::array<ColourPatch, 24>& colourCheckerPatches();
inline constexpr int kChartColumns = 6, kChartRows = 4;
inline constexpr int kChartWhitePatch = 18;  // "white 9.5", the first of the bottom row

// Linear sRGB (D65) of a CIELAB (D50) colour, not clipped (may be < 0 or > 1).
glm::dvec3 linearSrgbFromLabD50(const Lab& lab);
// CIELAB (D50) of a linear sRGB (D65) colour (channels may be outside [0, 1]).
Lab labD50FromLinearSrgb(const glm::dvec3& rgb);
// The albedo a renderer in linear sRGB gives the patch: linearSrgbFromLabD50 clipped to [0, 1].
glm::vec3 patchAlbedo(int patch);

// The generated chart's geometry, metres, Y up: the patches lie in a plane
// z = kChartPatchZ facing +Z; patch i's centre is patchCentre(i), its side
// kChartPatchSideM. io/formats/scene_gen.cpp builds the scene from these.
inline constexpr float kChartPatchSideM = 0.05f, kChartPitchM = 0.06f;
inline constexpr float kChartPatchZ = 0.004f, kChartCentreY = 0.3f;
glm::vec3 patchCentre(int patch);
// The chart's key light: a directional light from the front and 45° above,
// whose illuminance on the chart's plane is pi lx, so that a patch's
// radiance equals its albedo (L = albedo E / pi) and EV 0 shows it as is.
inline constexpr float kChartIlluminanceLx = 3.14159265358979f;
glm::vec3 chartLightDirection();  // unit, where the light travels
float chartLightIntensityLx();    // on a surface facing it: kChartIlluminanceLx / cos 45°

// The pixel rectangle [x0, x1) x [y0, y1) (top row first) of the middle half
// of the patch's image (a quarter of its side in from each edge): away from its
// edges, the black card's shadow and the rasteriser's fill rule; at least the
// pixel under the patch's centre. Empty (x0 >= x1) where the patch is not in view.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
PixelRect patchPixels(const FrameCamera& camera, int width, int height, int patch);

// Mean linear radiance over a rectangle of a linear RGB image (3 floats per
// pixel, top row first); non-finite values count as 0, as the display does.
glm::vec3 meanRadiance(const std::vector<float>& linearRgb, int width, const PixelRect& r);

// The exposure (EV) at which the white patch's radiance, tone mapped by op,
// has the luminance of the white patch's albedo (its published lightness):
// bisection, as every tone map is monotonic. Clamp needs exactly the EV
// that maps radiance to albedo; ACES and PBR Neutral, whose curves are not the
// identity near white, need more or less.
float exposureShowingWhite(const glm::vec3& whiteRadiance, ToneMap op);

// Per-patch dE00 of the displayed patches (radiance x 2^ev, tone mapped by op,
// sRGB encoded, rounded to 8 bits as displayRgba8 does) against the published
// colours, and the summary.
struct ChartScore {
    float exposureEv = 0.f;
    std::array<double, 24> de00{};
    double mean = 0, worst = 0;
    int worstPatch = 0;
};
ChartScore scoreChart(const std::array<glm::vec3, 24>& patchRadiance, ToneMap op);

// The floor of any sRGB display: the dE00 between each patch's published colour
// and its clipped albedo shown exactly in 8 bits (0 to rounding except cyan).
std::array<double, 24> gamutFloorDe00();

}  // namespace vpl
