#pragma once
// The colour-chart measurement (`vplpool chart`, and the test that asserts its
// aim): the generated `colour_chart` scene rendered by the CPU reference (direct
// light alone, and with one bounce) and by every GPU mode, each patch's mean
// radiance read from the middle of its image, then scored against the published
// colours for every tone map (pipeline/colour_chart.h). Needs a current GL
// context (gpu::GlContext) for the GPU runs.
#include "pipeline/colour_chart.h"

#include <array>
#include <string>
#include <vector>

namespace vpl::cli {

struct ChartOptions {
    int width = 144, height = 96;  // 3:2, the chart's frame; a patch is ~14 px wide at 144
    int referenceSpp = 256;        // paths per pixel of the reference with one bounce
    int vpls = 256;
};

struct ChartRun {
    std::string name;     // "reference, direct" | "reference, 1 bounce" | "gpu direct" | "gpu rsm" | ...
    bool indirect = false;
    std::array<glm::vec3, 24> radiance{};
    double seconds = 0;
};

struct ChartMeasurement {
    ChartOptions options;
    std::vector<ChartRun> runs;
};

// Renders and reads the patches. Throws RuntimeFailure (GL, Embree) or
// InputError (options out of range).
ChartMeasurement measureColourChart(const ChartOptions& options);

// The report: how it was made, the exposure and dE00 summary per tone map and
// run, what the bounce adds, then one per-patch table per tone map (Markdown).
std::string chartReportMarkdown(const ChartMeasurement& m);

}  // namespace vpl::cli
