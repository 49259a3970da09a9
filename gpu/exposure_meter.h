#pragma once
// exposure: auto, metered (pipeline/exposure.h) on one frame rendered by a
// renderer of its own, so the caller's renderer (a pooled one's state) is left
// untouched. The one home of metering: `render` meters the sequence's first
// frame at the output size, the effect probe the same frame at the probe's.
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/scene.h"

#include <optional>

namespace vpl::gpu {

// The EV that exposes `setup` as rendered with `settings` at width x height, or
// nullopt when the frame shows no lit geometry to meter.
std::optional<float> meterExposureEv(const Scene& scene, const RenderSettings& settings, int width, int height,
                                     const FrameSetup& setup);

}  // namespace vpl::gpu
