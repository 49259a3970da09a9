#pragma once
// `exposure_ev: auto`: the exposure metered from a frame's radiance, once
// (the sequence's first frame) and then held for every frame, so a turntable
// or a light sweep does not pump. Pure arithmetic on the frame's pixels.
//
// Rule, over the pixels that show geometry (the background is left out: a
// small scan in a wide frame would otherwise be metered on the void): the
// 99th-percentile luminance (Rec. 709 weights) is exposed to 1.0, where the
// default tone map (clamp) reaches white: the brightest 1% of the object is
// shown at or past white and everything else keeps its relative lightness, so a
// white relic shows white and a dark one fills the range. (Metering the mean to
// middle grey, as a camera does, would show white marble grey.) The result is
// clamped to the config's range [-64, 64]. With no covered pixel or no light
// on any of them there is nothing to meter: no value (the fixed EV stays).
#include <optional>
#include <vector>

namespace vpl {

inline constexpr double kMeteredPercentile = 0.99;

// linearRgb: 3 floats per pixel; coverageXyzw: 4 floats per pixel, w > 0 where
// geometry is seen (gpu::Renderer::readWorldPositions), or empty = every pixel.
// Non-finite and negative values are skipped.
std::optional<float> meteredExposureEv(const std::vector<float>& linearRgb, const std::vector<float>& coverageXyzw);

}  // namespace vpl
