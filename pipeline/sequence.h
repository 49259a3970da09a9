#pragma once
// The frame loop, independent of GL and file formats: which frames to render,
// in what order, and what to report. The caller supplies the rendering and
// writing of one frame and the sinks for statistics and progress; it may also
// stop the loop between frames (an interrupt) and resume it where a previous
// run stopped.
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
// `--frames` for anything else, for an empty range, or for one of more than
// kMaxFramesPerRun frames.
FrameRange selectFrames(const FrameRange& configured, const std::string& spec);

struct SequenceHooks {
    // Renders and writes one frame; returns its statistics. Throws to stop.
    std::function<FrameStats(const FrameSetup&)> renderFrame;
    // Renders a frame a previous run completed without writing anything, so that
    // the state the renderer carries from frame to frame (the VPL pool) becomes
    // what an uninterrupted run has; returns its statistics. Unset: completed
    // frames are skipped without rendering (modes whose frames depend on no
    // earlier frame, see framesCarryState).
    std::function<FrameStats(const FrameSetup&)> replayFrame;
    // Asked before every frame, replayed or rendered; true stops the loop there
    // (SIGINT). A frame already started always completes.
    std::function<bool()> stopRequested;
    // Called after every rendered frame with all statistics so far, completed
    // frames first; the last is the frame just rendered (to append its row).
    // Not called for replayed frames.
    std::function<void(const std::vector<FrameStats>&)> statsChanged;
    // Progress after each replayed or rendered frame: frames done, frames in total.
    std::function<void(int, int, const FrameStats&)> progress;
};

// Renders config.frames in order. `completed` holds the statistics of the
// frames a previous run finished, as its stats.jsonl has them: the first
// completed.size() frames of the range, in order (--resume). They are replayed
// (hooks.replayFrame) or skipped, never written again, and their statistics
// are kept as they are. Returns the statistics of every finished frame,
// completed ones first; fewer than config.frames.count() when stopRequested
// stopped the loop. Throws RuntimeFailure when a replayed frame's statistics
// differ from the stored ones apart from timings (the renderer's state would
// then not be the uninterrupted run's), and std::invalid_argument when
// `completed` does not fit the range (a caller's bug).
std::vector<FrameStats> runSequence(const Scene& scene, const Config& config, const SequenceHooks& hooks,
                                    const std::vector<FrameStats>& completed = {});

// Whether a mode's frames depend on the frames rendered before them in the same
// run: pooled carries its VPL pool (and the count of frames that seeds its
// candidates) from frame to frame, so resuming it must replay the earlier frames.
bool framesCarryState(RenderMode mode);

// "" when two frames' statistics agree apart from the timing columns (frame_ms,
// ms_<pass>), compared as the files print them; else the first differing column,
// e.g. "pool_size 40 vs 38".
std::string statsDifference(const FrameStats& a, const FrameStats& b);

// Output file name (without extension) for a frame: the config's pattern
// (a printf pattern with one integer conversion) applied to the frame index.
std::string frameFileStem(const OutputSettings& output, int frame);

// The files a finished frame leaves in the output folder, relative to it:
// the stem with ".png" and/or ".exr" as the settings ask.
std::vector<std::string> frameFileNames(const OutputSettings& output, int frame);

// The frame a file name stands for under the output pattern: "frame_0012.png"
// is 12 for "frame_%04d" (either extension, whatever png/exr ask); -1 when
// the name is not one the pattern makes (other text, padding or extension).
int frameOfFileName(const OutputSettings& output, const std::string& name);

}  // namespace vpl
