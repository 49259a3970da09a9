#pragma once
// The frame loop, independent of GL and file formats: which frames to render,
// in what order, and what to report. The caller supplies the rendering and
// writing of one frame and the sinks for statistics and progress.
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/scene.h"
#include "pipeline/stats.h"

#include <functional>
#include <string>
#include <vector>

namespace vpl {

// Frame selection from the command line: "N" (the first N frames of the
// config's range) or "A-B" (frames A..B inclusive). Throws InputError naming
// `--frames` for anything else or for an empty range.
FrameRange selectFrames(const FrameRange& configured, const std::string& spec);

struct SequenceHooks {
    // Renders and writes one frame; returns its statistics. Throws to stop.
    std::function<FrameStats(const FrameSetup&)> renderFrame;
    // Called after every frame with all statistics so far (to rewrite the files).
    std::function<void(const std::vector<FrameStats>&)> statsChanged;
    // Progress after each frame: frames done, frames in total.
    std::function<void(int, int, const FrameStats&)> progress;
};

// Renders config.frames in order. Returns the statistics of every frame.
std::vector<FrameStats> runSequence(const Scene& scene, const Config& config, const SequenceHooks& hooks);

// Output file name (without extension) for a frame: the config's pattern
// (a printf pattern with one integer conversion) applied to the frame index.
std::string frameFileStem(const OutputSettings& output, int frame);

}  // namespace vpl
