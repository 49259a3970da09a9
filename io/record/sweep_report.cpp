// Sweep report files (see sweep_report.h).
#include "io/record/sweep_report.h"

#include "io/sys/atomic_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace vpl {

namespace {

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string xmlEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '<') out += "&lt;";
        else if (c == '>') out += "&gt;";
        else if (c == '&') out += "&amp;";
        else if (c == '"') out += "&quot;";
        else out += c;
    }
    return out;
}

const char* modeColour(RenderMode m) {
    switch (m) {
        case RenderMode::Rsm: return "#d62728";
        case RenderMode::Pooled: return "#1f77b4";
        case RenderMode::AllSm: return "#2ca02c";
        case RenderMode::Direct: return "#7f7f7f";
    }
    return "#000000";
}

}  // namespace

std::string sweepCsv(const std::vector<SweepResult>& results) {
    std::string out =
        "run,label,mode,vpls,unpooled_vpls,pool_min_removed,pool_max_added,vpl_shadow_map_size,rsm_size,indirect_clamp,"
        "tiled,interleave,near_field_rays,environment_lights,wall_ms,gpu_ms,rel_mse,indirect_rel_mse,indirect_energy_ratio,rmse,max_abs,de00_mean,de00_p95,ratio_r,ratio_g,ratio_b,flicker,pareto\n";
    for (std::size_t k = 0; k < results.size(); ++k) {
        const SweepResult& r = results[k];
        const RenderSettings& s = r.settings;
        out += std::to_string(k) + "," + csvField(r.label) + "," + toString(s.mode) + "," + std::to_string(s.vplCount) + "," +
               std::to_string(s.unpooledVpls) + "," + std::to_string(s.poolMinRemoved) + "," +
               std::to_string(s.poolMaxAdded) + "," + std::to_string(s.vplShadowMapSize) + "," +
               std::to_string(s.rsmSize) + "," + fmt("%g", s.indirectClamp) + "," + (s.tiled ? "true" : "false") +
               "," + std::to_string(s.interleave) + "," + std::to_string(s.nearFieldRays) + "," + std::to_string(s.environmentLights) + "," + fmt("%.4f", r.wallMs) + "," + fmt("%.4f", r.gpuMs) + "," + fmt("%.6g", r.relMse) + "," + fmt("%.6g", r.indirectRelMse) + "," + fmt("%.5f", r.indirectEnergyRatio) + "," +
               fmt("%.6g", r.rmse) + "," + fmt("%.6g", r.maxAbs) + "," + fmt("%.4f", r.de00Mean) + "," +
               fmt("%.4f", r.de00P95) + "," + fmt("%.5f", r.channelRatio[0]) + "," + fmt("%.5f", r.channelRatio[1]) +
               "," + fmt("%.5f", r.channelRatio[2]) + "," + fmt("%.6g", r.flicker) + "," +
               (r.pareto ? "true" : "false") + "\n";
    }
    return out;
}

std::string sweepMarkdown(const SweepReportInfo& info, const std::vector<SweepResult>& results) {
    std::string out = "# Sweep: " + info.title + "\n\n";
    out += "- command: `" + info.command + "`\n";
    out += "- machine: " + info.machine + "\n";
    out += "- GL_RENDERER: " + info.glRenderer + "\n";
    out += "- reference: " + info.reference + "\n";
    out += "- " + std::to_string(info.frames) + " frames at " + std::to_string(info.width) + "x" +
           std::to_string(info.height) + "; times are medians over " + std::to_string(info.timedFrames) +
           " frames (the first frame, which fills the pool, is not timed); errors over all frames\n";
    out += "- indirect rel. MSE: (image - the GPU's direct mode) against (reference - the reference's direct light), "
           "the indirect light alone; indirect energy: its sum over the reference's (luminance), the clamp's "
           "energy loss or a leak's gain\n";
    out += "- colour shift: the image's radiance over the reference's, per channel (1 = no shift)\n";
    out += "- Pareto: on the front of wall time against indirect relative MSE (sweep.svg plots the same)\n";
    out += "- flicker: mean |change from the previous frame - the reference's change| / (reference + 0.01), "
           "over pixels whose reference changes by less than 2%\n\n";
    out += "| # | run | wall ms | GPU ms | rel. MSE | indirect rel. MSE | indirect energy | RMSE | mean ΔE00 | p95 ΔE00 | colour shift R/G/B | flicker | Pareto |\n";
    out += "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|:-:|\n";
    for (std::size_t k = 0; k < results.size(); ++k) {
        const SweepResult& r = results[k];
        out += "| " + std::to_string(k) + " | " + r.label + " | " + fmt("%.1f", r.wallMs) + " | " + fmt("%.1f", r.gpuMs) + " | " +
               fmt("%.4g", r.relMse) + " | " + fmt("%.4g", r.indirectRelMse) + " | " + fmt("%.3f", r.indirectEnergyRatio) + " | " + fmt("%.4g", r.rmse) + " | " + fmt("%.2f", r.de00Mean) + " | " +
               fmt("%.2f", r.de00P95) + " | " + fmt("%.3f", r.channelRatio[0]) + " / " +
               fmt("%.3f", r.channelRatio[1]) + " / " + fmt("%.3f", r.channelRatio[2]) + " | " +
               fmt("%.4g", r.flicker) + " | " + (r.pareto ? "●" : "") + " |\n";
    }
    out += "\nRun k's frames are in runs/k/; the reference's in reference/.\n";
    return out;
}

std::string sweepSvg(const SweepReportInfo& info, const std::vector<SweepResult>& results) {
    const double W = 900, H = 600, left = 90, right = 30, top = 70, bottom = 70;
    // Log axes over the data (decades that contain every finite, positive point).
    double tMin = 1e300, tMax = 0, eMin = 1e300, eMax = 0;
    for (const auto& r : results) {
        if (r.wallMs > 0 && std::isfinite(r.wallMs)) tMin = std::min(tMin, r.wallMs), tMax = std::max(tMax, r.wallMs);
        if (r.indirectRelMse > 0 && std::isfinite(r.indirectRelMse))
            eMin = std::min(eMin, r.indirectRelMse), eMax = std::max(eMax, r.indirectRelMse);
    }
    if (tMax <= 0) tMin = 1, tMax = 10;
    if (eMax <= 0) eMin = 1e-3, eMax = 1;
    const double tLo = std::floor(std::log10(tMin)), tHi = std::max(tLo + 1, std::ceil(std::log10(tMax)));
    const double eLo = std::floor(std::log10(eMin)), eHi = std::max(eLo + 1, std::ceil(std::log10(eMax)));
    auto x = [&](double t) { return left + (std::log10(t) - tLo) / (tHi - tLo) * (W - left - right); };
    auto y = [&](double e) { return H - bottom - (std::log10(e) - eLo) / (eHi - eLo) * (H - top - bottom); };

    std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt("%.0f", W) + "\" height=\"" +
                    fmt("%.0f", H) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s += "<text x=\"" + fmt("%.0f", left) + "\" y=\"24\" font-size=\"16\">" + xmlEscape(info.title) + "</text>\n";
    s += "<text x=\"" + fmt("%.0f", left) + "\" y=\"44\" fill=\"#555\">" +
         xmlEscape(info.glRenderer + " · " + info.machine) + "</text>\n";
    // Grid and ticks at every decade.
    for (double d = tLo; d <= tHi; ++d) {
        const double px = x(std::pow(10.0, d));
        s += "<line x1=\"" + fmt("%.1f", px) + "\" y1=\"" + fmt("%.1f", top) + "\" x2=\"" + fmt("%.1f", px) +
             "\" y2=\"" + fmt("%.1f", H - bottom) + "\" stroke=\"#ddd\"/>\n";
        s += "<text x=\"" + fmt("%.1f", px) + "\" y=\"" + fmt("%.1f", H - bottom + 18) +
             "\" text-anchor=\"middle\">" + fmt("%g", std::pow(10.0, d)) + "</text>\n";
    }
    for (double d = eLo; d <= eHi; ++d) {
        const double py = y(std::pow(10.0, d));
        s += "<line x1=\"" + fmt("%.1f", left) + "\" y1=\"" + fmt("%.1f", py) + "\" x2=\"" + fmt("%.1f", W - right) +
             "\" y2=\"" + fmt("%.1f", py) + "\" stroke=\"#ddd\"/>\n";
        s += "<text x=\"" + fmt("%.1f", left - 8) + "\" y=\"" + fmt("%.1f", py + 4) + "\" text-anchor=\"end\">" +
             fmt("%g", std::pow(10.0, d)) + "</text>\n";
    }
    s += "<text x=\"" + fmt("%.0f", (left + W - right) / 2) + "\" y=\"" + fmt("%.0f", H - 20) +
         "\" text-anchor=\"middle\">frame time, ms (median, log scale)</text>\n";
    s += "<text transform=\"translate(22 " + fmt("%.0f", (top + H - bottom) / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">indirect light's relative MSE against the reference (log scale)</text>\n";

    // The front, in order of time.
    std::vector<std::size_t> front;
    for (std::size_t k = 0; k < results.size(); ++k)
        if (results[k].pareto && results[k].wallMs > 0 && results[k].indirectRelMse > 0) front.push_back(k);
    std::sort(front.begin(), front.end(),
              [&](std::size_t a, std::size_t b) { return results[a].wallMs < results[b].wallMs; });
    if (front.size() > 1) {
        std::string pts;
        for (std::size_t k : front)
            pts += fmt("%.1f", x(results[k].wallMs)) + "," + fmt("%.1f", y(results[k].indirectRelMse)) + " ";
        s += "<polyline points=\"" + pts + "\" fill=\"none\" stroke=\"#333\" stroke-dasharray=\"5 3\"/>\n";
    }
    for (const auto& r : results) {
        if (!(r.wallMs > 0) || !(r.indirectRelMse > 0)) continue;
        s += "<circle cx=\"" + fmt("%.1f", x(r.wallMs)) + "\" cy=\"" + fmt("%.1f", y(r.indirectRelMse)) + "\" r=\"" +
             (r.pareto ? "6" : "4") + "\" fill=\"" + modeColour(r.settings.mode) + "\"" +
             (r.pareto ? " stroke=\"black\" stroke-width=\"1.5\"" : " fill-opacity=\"0.7\"") + "><title>" +
             xmlEscape(r.label) + "</title></circle>\n";
    }
    // Front points get "#k mode vpls"; the table (sweep.md) has the full settings of run k.
    for (std::size_t k : front) {
        const SweepResult& r = results[k];
        s += "<text x=\"" + fmt("%.1f", x(r.wallMs) + 8) + "\" y=\"" + fmt("%.1f", y(r.indirectRelMse) - 6) +
             "\" font-size=\"11\">#" + std::to_string(k) + " " + toString(r.settings.mode) + " " +
             std::to_string(r.settings.vplCount) + "</text>\n";
    }
    // Legend.
    double ly = top + 10;
    for (RenderMode m : {RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm}) {
        s += "<circle cx=\"" + fmt("%.0f", W - right - 110) + "\" cy=\"" + fmt("%.0f", ly) + "\" r=\"5\" fill=\"" +
             modeColour(m) + "\"/><text x=\"" + fmt("%.0f", W - right - 98) + "\" y=\"" + fmt("%.0f", ly + 4) +
             "\">" + toString(m) + "</text>\n";
        ly += 18;
    }
    s += "<text x=\"" + fmt("%.0f", W - right - 116) + "\" y=\"" + fmt("%.0f", ly + 4) +
         "\">outlined: Pareto front</text>\n";
    s += "</svg>\n";
    return s;
}

void writeSweepReport(const std::string& folder, const SweepReportInfo& info, const std::vector<SweepResult>& results) {
    writeFileAtomic(folder + "/sweep.csv", sweepCsv(results));
    writeFileAtomic(folder + "/sweep.md", sweepMarkdown(info, results));
    writeFileAtomic(folder + "/sweep.svg", sweepSvg(info, results));
}

}  // namespace vpl
