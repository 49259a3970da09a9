#include "io/record/run_summary.h"

#include "io/formats/image_io.h"
#include "io/record/contact_sheet.h"
#include "io/record/run_report.h"
#include "io/sys/atomic_file.h"
#include "pipeline/sequence.h"

#include <filesystem>

namespace vpl {

namespace fs = std::filesystem;

std::string writeContactSheet(const Config& cfg, const std::string& folder) {
    const std::string& dir = folder.empty() ? cfg.output.folder : folder;
    std::vector<SheetFrame> frames;
    for (int i : sheetFrameIndices(cfg.frames.count())) {
        const int frame = cfg.frames.at(i);
        frames.push_back({frame, readPng(dir + "/" + frameFileStem(cfg.output, frame) + ".png")});
    }
    const std::vector<std::uint8_t> png = encodePng(contactSheet(frames));
    writeFileAtomic(dir + "/" + kContactSheetName, png);
    return std::string(png.begin(), png.end());
}

void writeReport(const Config& cfg, const std::string& configPath, const nlohmann::json& run,
                 const std::vector<FrameStats>& stats, const std::string& sheetPng, const std::string& folder) {
    RunReportInfo info;
    const std::string configName = configPath.empty() ? "default config" : fs::path(configPath).filename().string();
    info.title = configName + ": " + fs::path(cfg.scenePath).filename().string();
    const auto str = [&](const char* key) { return run.contains(key) ? run[key].get<std::string>() : std::string(); };
    info.facts = {
        {"status", str("status")},
        {"frames written", std::to_string(stats.size()) + " of " + std::to_string(cfg.frames.count()) + " (--frames " +
                               frameSelectionSpec(cfg.frames) + ")"},
        {"mode", toString(cfg.render.mode)},
        {"resolution", std::to_string(cfg.width) + "x" + std::to_string(cfg.height)},
        {"VPLs per frame", std::to_string(cfg.render.vplCount) +
                               (cfg.render.mode == RenderMode::Pooled
                                    ? " (" + std::to_string(cfg.render.unpooledVpls) + " unpooled)"
                                    : "")},
        {"back end", str("backend") + " (" + str("platform") + ")"},
        {"GL renderer", str("gl_renderer") + ", " + str("gl_version")},
        {"scene", cfg.scenePath},
        {"output folder", cfg.output.folder},
        {"vplpool", std::string(VPLPOOL_VERSION) + " (" + VPLPOOL_BUILD_TYPE + ")"},
    };
    if (run.contains("wall_seconds")) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.2f s", run["wall_seconds"].get<double>());
        info.facts.emplace_back("wall time of this run", buf);
    }
    info.settingsJson = run["resolved_config"].dump(2);
    if (run.contains("scene_warnings") && run["scene_warnings"].is_array())
        for (const auto& w : run["scene_warnings"])
            if (w.is_string()) info.sceneWarnings.push_back(w.get<std::string>());
    info.contactSheetPng = sheetPng;
    if (sheetPng.empty()) info.contactSheetNote = !cfg.output.png ? "the run writes no PNG frames (output.png: false)"
                                                 : "the run stopped before its last frame";
    writeRunReport(folder.empty() ? cfg.output.folder : folder, info, stats);
}

}  // namespace vpl
