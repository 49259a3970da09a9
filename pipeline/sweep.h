#pragma once
// `vplpool sweep`: which renders a sweep makes, and which of them are worth
// their time. Plain data and rules; cli/sweep_command.cpp renders, times and
// measures, io/ writes the tables and the plot.
#include "pipeline/config.h"

#include <string>
#include <vector>

namespace vpl {

// One render of the sweep: the settings and a short label naming what varies.
struct SweepRun {
    RenderSettings settings;
    std::string label;  // e.g. "pooled vpls=256 U=8 L=2 unpooled=32 sm=64 rsm=128 clamp=0.02 tiled"
};

// The full grid over the spec's lists, each mode with the settings that
// apply to it: the pool's (unpooled VPLs, L, U) only to pooled, VPL shadow
// maps only to pooled and allsm; combinations differing only in settings a
// mode ignores appear once. Combinations that are invalid (unpooled >= vpls)
// are left out. Order: modes as listed, then each list in declaration order.
std::vector<SweepRun> expandSweep(const RenderSettings& base, const SweepSpec& spec);

struct SweepPoint {
    double timeMs = 0;  // cost (lower is better)
    double error = 0;   // distance from the reference (lower is better)
};

// What one run of the sweep measured. Times are medians over the timed
// frames; errors are over every frame against the reference.
struct SweepResult {
    std::string label;
    RenderSettings settings;
    double wallMs = 0;           // frame time, submission to read-back
    double gpuMs = 0;            // sum of the GPU pass timers (and the pool's CPU validation)
    double relMse = 0, rmse = 0, maxAbs = 0;
    // Relative MSE of the indirect light alone: (image - GPU direct mode) against
    // (reference - its direct-only render), so that differences in direct light
    // and shadow edges, common to every mode, do not dilute the comparison.
    double indirectRelMse = 0;
    // Sum of that indirect light over the reference's (Rec. 709 luminance): below 1
    // where the clamped geometry term loses energy, above where light leaks.
    double indirectEnergyRatio = 1;
    double de00Mean = 0, de00P95 = 0;
    double channelRatio[3] = {1, 1, 1};  // colour shift: image / reference radiance per channel, summed
    double flicker = 0;          // frame-to-frame change the reference does not have (sweep_command.cpp)
    bool pareto = false;         // on the front of wall time against indirect relative MSE
};

// out[i] = no other point is at least as good in both and better in one
// (the Pareto front of time against error). Non-finite points are never on it.
std::vector<bool> paretoFront(const std::vector<SweepPoint>& points);

}  // namespace vpl
