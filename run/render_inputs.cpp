#include "run/render_inputs.h"

#include "io/formats/scene_source.h"
#include "pipeline/error.h"
#include "pipeline/render_limits.h"
#include "pipeline/sequence.h"
#include "pipeline/text.h"
#include "run/signal_stop.h"

#include <cstdio>

namespace vpl {

std::optional<Scene> loadCheckedScene(const Config& cfg) {
    // Ranges from this many frames on take a noticeable time to check.
    constexpr int kFramesWorthSayingChecked = 200000;
    Scene scene = loadScene(cfg);
    // Pooled mode renders, and so checks, the frames a selection skips too, from the sequence's first.
    const int checked = framesCarryState(cfg.render.mode) ? cfg.frames.carriedSpanCount() : cfg.frames.count();
    if (checked >= kFramesWorthSayingChecked)
        std::fprintf(stderr, "vplpool: checking the %d frames before the first render (Ctrl-C stops)\n", checked);
    if (!validateConfigAgainstScene(scene, cfg, &SignalStop::stopRequested)) {
        std::fprintf(stderr, "vplpool: interrupted by %s while checking the %d frames, before writing anything\n",
                     signalName(SignalStop::signal()), checked);
        return std::nullopt;
    }
    for (const auto& w : scene.warnings)
        std::fprintf(stderr, "vplpool: warning: %s: %s\n", printableText(cfg.scenePath).c_str(), printableText(w).c_str());
    return scene;
}

std::vector<std::string> printableWarnings(const Scene& scene) {
    std::vector<std::string> out;
    for (const auto& w : scene.warnings) out.push_back(printableText(w));
    return out;
}

std::optional<RenderInputs> loadRenderInputs(const Config& cfg) {
    std::optional<Scene> scene = loadCheckedScene(cfg);
    if (!scene) return std::nullopt;
    refuseVolumesOnGpu(cfg);
    checkRenderFits(cfg, DeviceLimits{});
    RenderInputs inputs{std::move(*scene), nullptr};
    if (!cfg.render.ocio.config.empty()) inputs.ocio = std::make_unique<OcioDisplay>(cfg.render.ocio);
    return inputs;
}

void refuseVolumesOnGpu(const Config& cfg) {
    if (cfg.volumes.size() <= 1) return;
    throw InputError(cfg.volumes[1].where,
                     "volumes: the GPU renderer renders one volume, this config has " +
                         std::to_string(cfg.volumes.size()) + "; `vplpool reference` renders them all "
                         "(docs/volumes.md)");
}

}  // namespace vpl
