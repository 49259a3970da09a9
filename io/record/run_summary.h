#pragma once
// What a finished (or stopped) sequence leaves beside its frames for a person
// to look at: contact_sheet.png and report.html. `render` writes them at the
// end of a run, `farm merge` for the merged sequence.
#include "pipeline/config.h"
#include "pipeline/stats.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace vpl {

// contact_sheet.png: the finished sequence's PNG frames small, labelled.
// Returns the PNG's bytes, for report.html to embed without reading them back.
// `folder` (default: the output folder) holds the frames and receives the sheet:
// farm merge stages both before they go to the output folder.
std::string writeContactSheet(const Config& cfg, const std::string& folder = "");

// report.html: what the run did, from the statistics rows and run.json's values
// (`run`, whose strings and numbers are as this program writes them); `sheetPng`
// is the contact sheet, or "" when there is none. Written into `folder`
// (default: the output folder).
void writeReport(const Config& cfg, const std::string& configPath, const nlohmann::json& run,
                 const std::vector<FrameStats>& stats, const std::string& sheetPng, const std::string& folder = "");

}  // namespace vpl
