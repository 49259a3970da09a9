#include "gpu/exposure_meter.h"

#include "gpu/renderer.h"
#include "pipeline/exposure.h"

namespace vpl::gpu {

std::optional<float> meterExposureEv(const Scene& scene, const RenderSettings& settings, int width, int height,
                                     const FrameSetup& setup) {
    Renderer meter(scene, settings, width, height);
    return meterRenderedFrame(meter, meter.render(setup));
}

std::optional<float> meterRenderedFrame(const Renderer& renderer, const RenderedFrame& image) {
    // Lit surfaces only: an unlit one shows its colour whatever the exposure (resolve.frag.glsl).
    std::vector<float> coverage = renderer.readWorldPositions();
    const std::vector<std::uint8_t> unlit = renderer.readUnlitPixels();
    for (std::size_t i = 0; i < unlit.size(); ++i)
        if (unlit[i]) coverage[i * 4 + 3] = 0.f;
    return meteredExposureEv(image.linearRgb, coverage);
}

}  // namespace vpl::gpu
