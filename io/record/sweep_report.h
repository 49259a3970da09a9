#pragma once
// The sweep's report files: a CSV of every run, a Markdown table, and an SVG
// plot of error against time with the Pareto front marked. All written
// atomically; throw RuntimeFailure naming the file when writing fails.
#include "pipeline/sweep.h"

#include <string>
#include <vector>

namespace vpl {

struct SweepReportInfo {
    std::string title;      // e.g. the config and scene
    std::string machine;    // CPU and OS
    std::string glRenderer;
    std::string reference;  // how the ground truth was made
    std::string command;    // the command line that made the report
    int frames = 0, timedFrames = 0, width = 0, height = 0;
};

std::string sweepCsv(const std::vector<SweepResult>& results);
std::string sweepMarkdown(const SweepReportInfo& info, const std::vector<SweepResult>& results);
// Log-log scatter of wall time (x) against the indirect light's relative MSE (y), one colour per
// mode, the Pareto front joined by a line and its points labelled.
std::string sweepSvg(const SweepReportInfo& info, const std::vector<SweepResult>& results);

// Writes sweep.csv, sweep.md and sweep.svg into `folder`.
void writeSweepReport(const std::string& folder, const SweepReportInfo& info, const std::vector<SweepResult>& results);

}  // namespace vpl
