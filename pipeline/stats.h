#pragma once
// Per-frame statistics and their two file forms (CSV and JSON Lines). The
// column set is fixed for a run: the base columns below (frame ... frame_ms,
// then vpl_age_mean, vpl_age_max, vpl_flux_total), then one `ms_<pass>`
// column per render pass in the order the renderer reports them, then
// passes_run and passes_reused (pass names joined by '+').
#include <string>
#include <utility>
#include <vector>

namespace vpl {

struct FrameStats {
    int frame = 0;
    double timeSec = 0;
    std::string mode;
    // VPL pool (zero in direct mode).
    int poolSize = 0;
    int vplAdded = 0;
    int vplRemovedOccluded = 0;
    int vplRemovedAged = 0;
    int shadowMapsRendered = 0;
    int unpooledVpls = 0;
    double frameMs = 0;  // wall time of the frame's rendering and read-back
    double meanVplAge = 0, maxVplAge = 0;  // frames resident, over the pool
    double totalVplFlux = 0;               // luminance flux of every VPL shaded
    // GPU time per pass (timer queries), in milliseconds.
    std::vector<std::pair<std::string, double>> passMs;
    // Passes that did work, and passes whose result was kept from the frame
    // before (pipeline/effect_plan.h), as "shadow+gbuffer"; "" for none. How
    // the frame was computed, not what it is: like the timings, --resume does
    // not compare them.
    std::string passesRun, passesReused;
};

// "frame,time_s,mode,...,frame_ms,ms_gbuffer,..." for the given pass names.
std::string statsCsvHeader(const std::vector<std::string>& passNames);
// One CSV row (no newline); numbers with enough digits to round-trip what matters.
std::string statsCsvRow(const FrameStats& s);
// One JSON object (no newline) with the same fields.
std::string statsJsonLine(const FrameStats& s);

}  // namespace vpl
