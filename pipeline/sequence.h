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

// Frame selection from the command line (docs/cli.md#frame-selections): "N"
// alone is the first N frames of the configured range; otherwise a comma list
// of items "F" (one frame), "A-B" (A..B inclusive) and "A-B:STEP" (A, A+STEP,
// ... up to B), in any order, overlaps allowed. The result spans the smallest
// to the largest frame chosen, with `picked` listing them when they are not
// every frame between. Throws InputError naming `--frames` and the bad item
// for anything else, and for a span of more than kMaxFramesPerRun frames.
FrameRange selectFrames(const FrameRange& configured, const std::string& spec);

// The selection as selectFrames reads it back, shortest items first found:
// "0-95:5", "1,5,10-20", "3-7" (run.json records it; --resume compares it).
std::string frameSelectionSpec(const FrameRange& frames);

struct SequenceHooks {
    // Renders and writes one frame; returns its statistics. Throws to stop.
    std::function<FrameStats(const FrameSetup&)> renderFrame;
    // Renders a frame without writing anything, so that the state the renderer
    // carries from frame to frame (the VPL pool) becomes what a run that wrote
    // every frame has: a frame a previous run completed (its statistics are
    // checked against the stored ones), every frame of start..end that the
    // selection skips (frames.picked), and the frames from the sequence's first
    // (frames.sequenceStart()) up to the selection's. It need not draw the image, only
    // step the state (gpu::Renderer::advance). Returns its statistics. Unset: completed
    // and skipped frames are not rendered at all (modes whose frames depend on
    // no earlier frame, see framesCarryState).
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

// Renders config.frames in order: every frame the range writes (frames.at(i)),
// and with hooks.replayFrame the frames between them and from frames.sequenceStart()
// on unwritten. `completed`
// holds the statistics of the frames a previous run finished, as its
// stats.jsonl has them: the first completed.size() frames written, in order
// (--resume); when that is all of them, nothing is rendered or replayed. They are replayed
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
// ms_<pass>) and the columns of how they were computed (passes_run, passes_reused), compared as the files print them; else the first differing column,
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
