#include "gpu/exposure_meter.h"

#include "gpu/renderer.h"
#include "pipeline/exposure.h"

namespace vpl::gpu {

std::optional<float> meterExposureEv(const Scene& scene, const RenderSettings& settings, int width, int height,
                                     const FrameSetup& setup) {
    Renderer meter(scene, settings, width, height);
    const auto image = meter.render(setup);
    return meteredExposureEv(image.linearRgb, meter.readWorldPositions());
}

}  // namespace vpl::gpu
