#pragma once
// report.html: one self-contained page a user opens after a run (no scripts,
// no network, no file beside it needed): the settings, the contact sheet as a
// data URI, and SVG plots (io/record/svg_plot) over the frames of what stats.csv and
// stats.jsonl hold: the VPL pool's size, VPLs added and removed by cause, their
// ages, the time of each pass. For a sweep, error against time with the Pareto
// front. Written atomically; writing throws RuntimeFailure naming the file.
#include "io/record/sweep_report.h"
#include "pipeline/stats.h"

#include <string>
#include <utility>
#include <vector>

namespace vpl {

// Its file name in the output folder.
inline constexpr const char* kRunReportName = "report.html";

struct RunReportInfo {
    std::string title;  // e.g. "default.yaml: relic_room.glb"
    std::vector<std::pair<std::string, std::string>> facts;  // shown as a table: status, mode, frames, back end...
    std::string settingsJson;     // the resolved config, as run.json holds it (shown as text)
    std::string contactSheetPng;  // PNG file bytes; empty: the page says there is none and why
    std::string contactSheetNote; // why there is none (e.g. "the run writes no PNG frames")
    // What of the scene is drawn otherwise than its file describes (the loader's warnings, run.json's scene_warnings).
    std::vector<std::string> sceneWarnings;
};

// Standard base64 (RFC 4648, with padding) of bytes, for data: URIs.
std::string base64(const std::string& bytes);

// The plots report.html shows for these frame statistics, as SVG elements.
std::vector<std::string> runReportPlots(const std::vector<FrameStats>& stats);
// The whole page.
std::string runReportHtml(const RunReportInfo& info, const std::vector<FrameStats>& stats);
void writeRunReport(const std::string& folder, const RunReportInfo& info, const std::vector<FrameStats>& stats);

// The sweep's page: its facts, the error-against-time plot (log-log, one
// colour per mode, the Pareto front joined) and the table of runs.
std::string sweepPlotSvg(const std::vector<SweepResult>& results);
std::string sweepReportHtml(const SweepReportInfo& info, const std::vector<SweepResult>& results);
void writeSweepReportHtml(const std::string& folder, const SweepReportInfo& info, const std::vector<SweepResult>& results);

}  // namespace vpl
