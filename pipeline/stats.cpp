#include "pipeline/stats.h"

#include <cmath>
#include <cstdio>

namespace vpl {

namespace {

std::string num(double v) {
    if (!std::isfinite(v)) return "0";  // statistics never carry NaN or Inf
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", v);
    return buf;
}

struct Field {
    std::string name;
    std::string value;
    bool isString;
};

std::vector<Field> fields(const FrameStats& s) {
    std::vector<Field> f = {
        {"frame", std::to_string(s.frame), false},
        {"time_s", num(s.timeSec), false},
        {"mode", s.mode, true},
        {"pool_size", std::to_string(s.pool.size), false},
        {"vpl_added", std::to_string(s.pool.added), false},
        {"vpl_removed_occluded", std::to_string(s.pool.removedOccluded), false},
        {"vpl_removed_aged", std::to_string(s.pool.removedAged), false},
        {"shadow_maps_rendered", std::to_string(s.pool.shadowMaps), false},
        {"unpooled_vpls", std::to_string(s.pool.unpooled), false},
        {"frame_ms", num(s.frameMs), false},
        {"vpl_age_mean", num(s.pool.meanAge), false},
        {"vpl_age_max", num(s.pool.maxAge), false},
        {"vpl_flux_total", num(s.pool.totalFlux), false},
    };
    for (const auto& [pass, ms] : s.passMs) f.push_back({"ms_" + pass, num(ms), false});
    f.push_back({"passes_run", s.passesRun, true});
    f.push_back({"passes_reused", s.passesReused, true});
    return f;
}

}  // namespace

std::string statsCsvHeader(const std::vector<std::string>& passNames) {
    FrameStats s;
    for (const auto& p : passNames) s.passMs.emplace_back(p, 0.0);
    std::string out;
    for (const auto& f : fields(s)) out += (out.empty() ? "" : ",") + f.name;
    return out;
}

std::string statsCsvRow(const FrameStats& s) {
    std::string out;
    bool first = true;
    for (const auto& f : fields(s)) {
        if (!first) out += ',';
        first = false;
        out += f.value;  // mode names contain no commas or quotes
    }
    return out;
}

std::string statsJsonLine(const FrameStats& s) {
    std::string out = "{";
    bool first = true;
    for (const auto& f : fields(s)) {
        if (!first) out += ',';
        first = false;
        out += "\"" + f.name + "\":" + (f.isString ? "\"" + f.value + "\"" : f.value);
    }
    return out + "}";
}

}  // namespace vpl
