#include "io/record/run_report.h"

#include "io/record/svg_plot.h"
#include "io/sys/atomic_file.h"

#include "pipeline/error.h"

#include <algorithm>
#include <cstdio>
#include <map>

namespace vpl {

namespace {

// Colours a reader tells apart (Matplotlib's tab10), one per series in order.
const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

const char* kStyle =
    "body{font-family:sans-serif;margin:24px;color:#222;max-width:1100px}"
    "h1{font-size:22px}h2{font-size:17px;margin-top:28px}"
    "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;font-size:13px}"
    "pre{background:#f6f6f6;padding:8px;font-size:12px;max-height:320px;overflow:auto}"
    "img.sheet{image-rendering:pixelated;max-width:100%}svg.plot{display:block;margin:8px 0}";

std::string page(const std::string& title, const std::string& body) {
    return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + htmlEscape(title) +
           "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n" + body + "</body>\n</html>\n";
}

std::string factsTable(const std::vector<std::pair<std::string, std::string>>& facts) {
    std::string s = "<table class=\"facts\">\n";
    for (const auto& [k, v] : facts) s += "<tr><th>" + htmlEscape(k) + "</th><td>" + htmlEscape(v) + "</td></tr>\n";
    return s + "</table>\n";
}

PlotSeries series(const std::string& name, int colour, const std::vector<FrameStats>& stats,
                  double (*value)(const FrameStats&)) {
    PlotSeries s{name, kPalette[colour % 10], {}, {}};
    for (const auto& f : stats) s.x.push_back(f.frame), s.y.push_back(value(f));
    return s;
}

}  // namespace

std::string base64(const std::string& bytes) {
    static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const unsigned v = unsigned(static_cast<unsigned char>(bytes[i])) << 16 |
                           unsigned(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                           unsigned(static_cast<unsigned char>(bytes[i + 2]));
        out += digits[v >> 18 & 63], out += digits[v >> 12 & 63], out += digits[v >> 6 & 63], out += digits[v & 63];
    }
    if (i + 1 == bytes.size()) {
        const unsigned v = unsigned(static_cast<unsigned char>(bytes[i])) << 16;
        out += digits[v >> 18 & 63], out += digits[v >> 12 & 63], out += "==";
    } else if (i + 2 == bytes.size()) {
        const unsigned v = unsigned(static_cast<unsigned char>(bytes[i])) << 16 |
                           unsigned(static_cast<unsigned char>(bytes[i + 1])) << 8;
        out += digits[v >> 18 & 63], out += digits[v >> 12 & 63], out += digits[v >> 6 & 63], out += '=';
    }
    return out;
}

std::vector<std::string> runReportPlots(const std::vector<FrameStats>& stats) {
    std::vector<std::string> plots;
    PlotSpec pool;
    pool.title = "VPL pool";
    pool.xLabel = "frame";
    pool.yLabel = "VPLs";
    pool.series = {series("pool size", 0, stats, [](const FrameStats& f) { return double(f.pool.size); }),
                   series("unpooled VPLs", 1, stats, [](const FrameStats& f) { return double(f.pool.unpooled); })};
    plots.push_back(svgPlot(pool));

    PlotSpec churn;
    churn.title = "VPLs added and removed per frame";
    churn.xLabel = "frame";
    churn.yLabel = "VPLs";
    churn.series = {series("added", 2, stats, [](const FrameStats& f) { return double(f.pool.added); }),
                    series("removed: occluded", 3, stats, [](const FrameStats& f) { return double(f.pool.removedOccluded); }),
                    series("removed: aged", 4, stats, [](const FrameStats& f) { return double(f.pool.removedAged); }),
                    series("shadow maps", 5, stats, [](const FrameStats& f) { return double(f.pool.shadowMaps); })};
    churn.series.back().dashed = true;  // pooled mode renders a shadow map per VPL added: the lines coincide
    plots.push_back(svgPlot(churn));

    PlotSpec ages;
    ages.title = "VPL ages in the pool";
    ages.xLabel = "frame";
    ages.yLabel = "frames resident";
    ages.series = {series("mean age", 6, stats, [](const FrameStats& f) { return f.pool.meanAge; }),
                   series("oldest", 7, stats, [](const FrameStats& f) { return f.pool.maxAge; })};
    plots.push_back(svgPlot(ages));

    PlotSpec times;
    times.title = "Time per frame and per pass";
    times.xLabel = "frame";
    times.yLabel = "milliseconds";
    times.series.push_back(series("frame (wall)", 0, stats, [](const FrameStats& f) { return f.frameMs; }));
    // The pass columns, in the order the renderer reports them (the first frame's).
    std::vector<std::string> passes;
    for (const auto& f : stats)
        for (const auto& p : f.passMs)
            if (std::find(passes.begin(), passes.end(), p.first) == passes.end()) passes.push_back(p.first);
    for (std::size_t k = 0; k < passes.size(); ++k) {
        PlotSeries s{"GPU " + passes[k], kPalette[(k + 1) % 10], {}, {}};
        for (const auto& f : stats) {
            double ms = NAN;
            for (const auto& p : f.passMs)
                if (p.first == passes[k]) ms = p.second;
            s.x.push_back(f.frame), s.y.push_back(ms);
        }
        times.series.push_back(s);
    }
    times.height = std::max(times.height, 60 + 18 * int(times.series.size()));
    plots.push_back(svgPlot(times));
    return plots;
}

std::string runReportHtml(const RunReportInfo& info, const std::vector<FrameStats>& stats) {
    std::string body = "<h1>" + htmlEscape(info.title) + "</h1>\n" + factsTable(info.facts);
    body += "<h2>Contact sheet</h2>\n";
    if (!info.contactSheetPng.empty())
        body += "<img class=\"sheet\" alt=\"contact sheet: every frame small, numbered\" src=\"data:image/png;base64," +
                base64(info.contactSheetPng) + "\">\n";
    else
        body += "<p>No contact sheet: " + htmlEscape(info.contactSheetNote) + ".</p>\n";
    body += "<h2>Over the frames</h2>\n<p>From the " + std::to_string(stats.size()) +
            " rows of stats.csv / stats.jsonl (one per frame written).</p>\n";
    if (stats.empty()) body += "<p>No frame was written.</p>\n";
    else
        for (const auto& svg : runReportPlots(stats)) body += svg;
    body += "<h2>The scene as drawn</h2>\n";
    if (info.sceneWarnings.empty()) {
        body += "<p>The scene loaded without a warning: it is drawn as its file describes (docs/gltf.md).</p>\n";
    } else {
        body += "<p>Drawn otherwise than its file describes (docs/gltf.md):</p>\n<ul>\n";
        for (const auto& w : info.sceneWarnings) body += "<li>" + htmlEscape(w) + "</li>\n";
        body += "</ul>\n";
    }
    body += "<h2>Settings</h2>\n<p>The resolved config, as run.json records it.</p>\n<pre>" +
            htmlEscape(info.settingsJson) + "</pre>\n";
    return page(info.title, body);
}

void writeRunReport(const std::string& folder, const RunReportInfo& info, const std::vector<FrameStats>& stats) {
    writeFileAtomic(folder + "/" + kRunReportName, runReportHtml(info, stats));
}

std::string sweepPlotSvg(const std::vector<SweepResult>& results) {
    PlotSpec spec;
    spec.title = "Indirect light's error against frame time";
    spec.xLabel = "frame time, ms (median, log scale)";
    spec.yLabel = "relative MSE (log)";
    spec.logX = spec.logY = true;
    spec.width = 820;
    spec.height = 420;
    std::map<std::string, std::size_t> modeSeries;
    for (const auto& r : results) {
        const std::string mode = toString(r.settings.mode);
        if (!modeSeries.count(mode)) {
            modeSeries[mode] = spec.series.size();
            spec.series.push_back({mode, kPalette[modeSeries.size() % 10], {}, {}, true});
        }
        spec.series[modeSeries[mode]].x.push_back(r.wallMs);
        spec.series[modeSeries[mode]].y.push_back(r.indirectRelMse);
    }
    std::vector<const SweepResult*> front;
    for (const auto& r : results)
        if (r.pareto) front.push_back(&r);
    std::sort(front.begin(), front.end(), [](const SweepResult* a, const SweepResult* b) { return a->wallMs < b->wallMs; });
    PlotSeries line{"Pareto front", "#222222", {}, {}};
    for (const auto* r : front) line.x.push_back(r->wallMs), line.y.push_back(r->indirectRelMse);
    spec.series.insert(spec.series.begin(), line);  // drawn first, under the runs' points
    return svgPlot(spec);
}

std::string sweepReportHtml(const SweepReportInfo& info, const std::vector<SweepResult>& results) {
    std::string body = "<h1>" + htmlEscape(info.title) + "</h1>\n";
    body += factsTable({{"command", info.command},
                        {"machine", info.machine},
                        {"GL renderer", info.glRenderer},
                        {"reference", info.reference},
                        {"frames", std::to_string(info.frames) + " (" + std::to_string(info.timedFrames) + " timed)"},
                        {"resolution", std::to_string(info.width) + "x" + std::to_string(info.height)},
                        {"runs", std::to_string(results.size())}});
    body += "<h2>Error against time</h2>\n" + sweepPlotSvg(results);
    body += "<h2>Runs</h2>\n<table class=\"runs\">\n<tr><th>run</th><th>wall ms</th><th>GPU ms</th><th>rel. MSE</th>"
            "<th>indirect rel. MSE</th><th>mean dE00</th><th>flicker</th><th>Pareto</th></tr>\n";
    for (const auto& r : results)
        body += "<tr><td>" + htmlEscape(r.label) + "</td><td>" + fmt("%.2f", r.wallMs) + "</td><td>" + fmt("%.2f", r.gpuMs) +
                "</td><td>" + fmt("%.4g", r.relMse) + "</td><td>" + fmt("%.4g", r.indirectRelMse) + "</td><td>" +
                fmt("%.3f", r.de00Mean) + "</td><td>" + fmt("%.4g", r.flicker) + "</td><td>" + (r.pareto ? "yes" : "") +
                "</td></tr>\n";
    body += "</table>\n";
    return page(info.title, body);
}

void writeSweepReportHtml(const std::string& folder, const SweepReportInfo& info, const std::vector<SweepResult>& results) {
    writeFileAtomic(folder + "/" + kRunReportName, sweepReportHtml(info, results));
}

}  // namespace vpl
