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

// What the VPL stages did on a frame (zero in direct mode): the counters the
// GPU renderer reports (gpu::RenderedFrame) and the statistics files record,
// one struct from the pass that counts them to the file.
struct PoolCounters {
    int size = 0;             // VPLs in the pool (pool_size)
    int added = 0;            // VPLs the pool's rules added this frame (vpl_added)
    int removedOccluded = 0;  // retired as occluded from the light (vpl_removed_occluded)
    int removedAged = 0;      // retired by age (vpl_removed_aged)
    int shadowMaps = 0;       // VPL shadow maps the pool's rules asked for (shadow_maps_rendered)
    int unpooled = 0;         // unpooled VPLs shaded without visibility (unpooled_vpls)
    double meanAge = 0, maxAge = 0;  // frames resident, over the pool
    double totalFlux = 0;            // luminance flux of every VPL shaded
};

struct FrameStats {
    int frame = 0;
    double timeSec = 0;
    std::string mode;
    PoolCounters pool;
    double frameMs = 0;  // wall time of the frame's rendering and read-back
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
