#pragma once
// What a GPU render reads, loaded and checked before any output exists.
#include "io/formats/ocio_display.h"
#include "pipeline/config.h"
#include "pipeline/scene.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vpl {

// The config's scene, loaded and checked against the config's frames
// (validateConfigAgainstScene) before any output exists, its warnings
// printed. A long range says it is being checked (from 200,000 frames on);
// a SIGINT/SIGTERM while checking gives nullopt, having said so.
std::optional<Scene> loadCheckedScene(const Config& cfg);

// What a GPU render reads, loaded and checked once, by every command that plans
// one (render before it starts GL, plan, farm prepare for each config): the
// scene, loaded and checked against the frames (loadCheckedScene), at most one
// volume (refuseVolumesOnGpu), the frame's buffers within the memory budget
// (checkRenderFits without the device's limits, which render checks again once
// its context is up), and the OpenColorIO display/view, built. Throws
// InputError at the setting's place; nullopt when a signal stopped the check.
// The scene's warnings (what is drawn otherwise than its file describes) as run.json lists them.
std::vector<std::string> printableWarnings(const Scene& scene);

struct RenderInputs {
    Scene scene;
    std::unique_ptr<OcioDisplay> ocio;  // null without render.ocio
};
std::optional<RenderInputs> loadRenderInputs(const Config& cfg);

// The GPU renderer renders one volume (docs/volumes.md): a config with more
// is refused for `render` and `sweep` (InputError at its second volume) rather
// than rendered without some of its media. `reference` renders them all.
void refuseVolumesOnGpu(const Config& cfg);

}  // namespace vpl
