#pragma once
// exposure: auto, metered (pipeline/exposure.h) on one frame: rendered by a
// renderer of its own, so the caller's renderer (a pooled one's state) is left
// untouched, or the frame the caller's renderer just drew. The one home of
// metering: `render` meters the sequence's first frame at the output size (as
// its run draws it, when the run starts there), the effect probe the same
// frame at the probe's.
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/scene.h"

#include <optional>

namespace vpl::gpu {

// The EV that exposes `setup` as rendered with `settings` at width x height, or
// nullopt when the frame shows no lit geometry to meter. Unlit materials are
// not metered: they show their colour at any exposure.
std::optional<float> meterExposureEv(const Scene& scene, const RenderSettings& settings, int width, int height,
                                     const FrameSetup& setup);

class Renderer;
struct RenderedFrame;
// The EV metered on `image`, the frame `renderer` just rendered (its coverage
// and unlit pixels read back from it): what meterExposureEv computes, without a
// renderer of its own. A run from its sequence's first frame meters that frame
// this way and shows it at the EV with Renderer::reexpose.
std::optional<float> meterRenderedFrame(const Renderer& renderer, const RenderedFrame& image);

}  // namespace vpl::gpu
