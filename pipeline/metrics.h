#pragma once
// Image error metrics between an image and its reference, as plain numbers on
// pixel arrays (no file formats; cli/compare_command.cpp reads the files).
//
// Radiance metrics work on scene-linear RGB (3 floats per pixel, e.g. the
// EXRs), summed over every pixel and channel:
//   relative MSE  mean of (v - r)^2 / (r + 0.01)^2   (pbrt-v4's MRSE: Image::MRSE
//                 per channel, its `imgtool diff --metric MRSE` the channels'
//                 mean; epsilon 0.01 in radiance units, added to the reference)
//   RMSE          sqrt(mean of (v - r)^2)
//   max abs       max |v - r|
// v is the image's value, r the reference's. A term that is not finite (a NaN
// or Inf in either image, or r = -0.01) is skipped and counted, as pbrt skips
// infinite terms.
//
// Perceptual metrics work on display images (tone-mapped, sRGB-encoded 8-bit
// RGBA, e.g. the PNGs): CIEDE2000 (Sharma, Wu, Dalal 2005, kL = kC = kH = 1)
// per pixel, after sRGB -> CIE XYZ (IEC 61966-2-1 matrix) -> CIELAB with the
// D65 white (0.95047, 1, 1.08883); then its mean and 95th percentile.
#include <cstdint>
#include <vector>

namespace vpl {

// Sums of the radiance metrics; add() frames one by one, merge() sums of
// several, then read the metrics over everything added.
struct RadianceErrors {
    double sumRelSq = 0;        // sum of (v - r)^2 / (r + 0.01)^2
    double sumSq = 0;           // sum of (v - r)^2
    double maxAbs = 0;
    std::uint64_t count = 0;    // terms summed
    std::uint64_t skipped = 0;  // terms not finite
    // Pixels (3 values each) with a NaN or Inf value, in the image and in the
    // reference: a frame with any cannot pass a threshold, however small its
    // metrics over the rest (an all-NaN image has no finite term at all).
    std::uint64_t nonFiniteImagePixels = 0, nonFiniteReferencePixels = 0;

    static constexpr double kRelEpsilon = 0.01;

    // image and reference have the same length (checked by the caller: a
    // shorter one is compared over its length only).
    void add(const std::vector<float>& image, const std::vector<float>& reference);
    void merge(const RadianceErrors& other);
    double relMse() const { return count ? sumRelSq / double(count) : 0.0; }
    double rmse() const;
};

RadianceErrors radianceErrors(const std::vector<float>& image, const std::vector<float>& reference);

struct Lab {
    double L = 0, a = 0, b = 0;
};

// CIELAB (D65) of an sRGB-encoded 8-bit colour.
Lab labFromSrgb8(std::uint8_t r, std::uint8_t g, std::uint8_t b);
// CIEDE2000 colour difference, symmetric, 0 for equal colours.
double ciede2000(const Lab& x, const Lab& y);

// Per-pixel CIEDE2000 of two RGBA8 images of the same size (alpha ignored).
std::vector<float> deltaE00PerPixel(const std::vector<std::uint8_t>& imageRgba8,
                                    const std::vector<std::uint8_t>& referenceRgba8);

// Mean, 95th percentile (nearest rank: the ceil(0.95 n)-th smallest) and
// maximum of a list of values; all 0 for an empty list.
struct Distribution {
    double mean = 0, p95 = 0, max = 0;
    std::uint64_t count = 0;
};
Distribution distributionOf(std::vector<float> values);

// The median (the mean of the two middle values for an even count); 0 for an
// empty list. Frame-time summaries of the bench and the sweep.
double median(std::vector<double> values);

// Sums over scene-linear RGB images (3 floats per pixel), skipping values
// that are not finite: per channel, and Rec. 709 luminance-weighted. The
// sweep's energy ratios (an image's sums over its reference's).
struct RadianceSums {
    double rgb[3] = {0, 0, 0};
    double luminance = 0;  // sum of 0.2126 r + 0.7152 g + 0.0722 b
    void add(const std::vector<float>& linearRgb);
};

// Flicker: frame-to-frame change that the reference does not have, relative
// to the reference, over pixels whose reference changes by less than 2%
// (surfaces that should stay steady under a moving light). add() each pair of
// consecutive frames (all four images the same length); mean() is the mean
// of |(v1 - v0) - (r1 - r0)| / (r1 + 0.01), channels summed per pixel, 0 when
// no pixel counted.
struct FlickerSum {
    double sum = 0;
    std::uint64_t pixels = 0;
    void add(const std::vector<float>& imageBefore, const std::vector<float>& image,
             const std::vector<float>& referenceBefore, const std::vector<float>& reference);
    double mean() const { return pixels ? sum / double(pixels) : 0.0; }
};

// Per-pixel relative error for a difference image: the mean over the three
// channels of |v - r| / (|r| + 0.01), 0 where a value is not finite.
std::vector<float> relativeErrorPerPixel(const std::vector<float>& image, const std::vector<float>& reference);

// A false-colour RGBA8 image of per-pixel values: value / maxValue, clamped to
// [0, 1], through falseColour(). maxValue > 0.
std::vector<std::uint8_t> falseColourImage(const std::vector<float>& values, double maxValue);

// The colour ramp of falseColourImage, t in [0, 1] (clamped), as sRGB 8-bit:
// CIE L* rises linearly from 10 (t = 0, near black) to 95 (t = 1), hue turns
// from violet through red and orange to yellow, so brighter always means a
// larger value, also in greyscale print.
void falseColour(double t, std::uint8_t rgb[3]);

}  // namespace vpl
