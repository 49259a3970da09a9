#include "pipeline/sequence.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace vpl {

namespace {

bool parseInt(const std::string& s, int& out) {
    if (s.empty() || s.size() > 9) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    out = std::atoi(s.c_str());
    return true;
}

std::vector<std::string> splitCsv(const std::string& row) {
    std::vector<std::string> cells;
    std::stringstream in(row);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    return cells;
}

}  // namespace

FrameRange selectFrames(const FrameRange& configured, const std::string& spec) {
    const SourceLoc where{"--frames"};
    FrameRange r = configured;
    const auto dash = spec.find('-');
    int a = 0, b = 0;
    if (dash == std::string::npos) {
        if (!parseInt(spec, a) || a < 1) throw InputError(where, "expected N (a frame count >= 1) or A-B, got '" + spec + "'");
        r.end = r.start + a - 1;
    } else {
        if (!parseInt(spec.substr(0, dash), a) || !parseInt(spec.substr(dash + 1), b))
            throw InputError(where, "expected N or A-B with non-negative frame indices, got '" + spec + "'");
        if (b < a) throw InputError(where, "range " + spec + " ends before it starts");
        r.start = a;
        r.end = b;
    }
    const long long count = static_cast<long long>(r.end) - r.start + 1;
    if (count > kMaxFramesPerRun)
        throw InputError(where, "'" + spec + "' makes " + std::to_string(count) + " frames; a run renders at most " +
                                    std::to_string(kMaxFramesPerRun));
    return r;
}

std::string frameFileStem(const OutputSettings& output, int frame) {
    char buf[512];
    std::snprintf(buf, sizeof buf, output.pattern.c_str(), frame);  // pattern validated by the config parser
    return buf;
}

std::vector<std::string> frameFileNames(const OutputSettings& output, int frame) {
    std::vector<std::string> names;
    const std::string stem = frameFileStem(output, frame);
    if (output.png) names.push_back(stem + ".png");
    if (output.exr) names.push_back(stem + ".exr");
    return names;
}

int frameOfFileName(const OutputSettings& output, const std::string& name) {
    // The pattern's literal text around its one integer conversion (validated by the parser).
    std::string prefix, suffix;
    std::string* part = &prefix;
    const std::string& p = output.pattern;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p[i] != '%') {
            *part += p[i];
        } else if (i + 1 < p.size() && p[i + 1] == '%') {
            *part += '%';
            ++i;
        } else {
            while (i + 1 < p.size() && std::isdigit(static_cast<unsigned char>(p[i + 1]))) ++i;
            ++i;  // the d or i
            part = &suffix;
        }
    }
    if (name.size() < 4) return -1;
    const std::string ext = name.substr(name.size() - 4), stem = name.substr(0, name.size() - 4);
    if (ext != ".png" && ext != ".exr") return -1;
    if (stem.size() <= prefix.size() + suffix.size() || stem.compare(0, prefix.size(), prefix) != 0 ||
        stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) != 0)
        return -1;
    const std::string digits = stem.substr(prefix.size(), stem.size() - prefix.size() - suffix.size());
    if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return -1;
    const int frame = std::stoi(digits);
    return frameFileStem(output, frame) == stem ? frame : -1;
}

bool framesCarryState(RenderMode mode) { return mode == RenderMode::Pooled; }

std::string statsDifference(const FrameStats& a, const FrameStats& b) {
    std::vector<std::string> passesA, passesB;
    for (const auto& p : a.passMs) passesA.push_back(p.first);
    for (const auto& p : b.passMs) passesB.push_back(p.first);
    if (passesA != passesB) return "pass columns " + statsCsvHeader(passesA) + " vs " + statsCsvHeader(passesB);
    auto untimed = [](FrameStats s) {
        s.frameMs = 0;
        for (auto& p : s.passMs) p.second = 0;
        return splitCsv(statsCsvRow(s));
    };
    const auto names = splitCsv(statsCsvHeader(passesA));
    const auto cellsA = untimed(a), cellsB = untimed(b);
    for (size_t i = 0; i < names.size() && i < cellsA.size() && i < cellsB.size(); ++i)
        if (cellsA[i] != cellsB[i]) return names[i] + " " + cellsA[i] + " vs " + cellsB[i];
    return "";
}

std::vector<FrameStats> runSequence(const Scene& scene, const Config& config, const SequenceHooks& hooks,
                                    const std::vector<FrameStats>& completed) {
    const int total = config.frames.count();
    if (int(completed.size()) > total)
        throw std::invalid_argument("runSequence: " + std::to_string(completed.size()) + " completed frames for a range of " +
                                    std::to_string(total));
    for (size_t i = 0; i < completed.size(); ++i)
        if (completed[i].frame != config.frames.start + int(i))
            throw std::invalid_argument("runSequence: completed[" + std::to_string(i) + "] is frame " +
                                        std::to_string(completed[i].frame) + ", expected " +
                                        std::to_string(config.frames.start + int(i)));
    const auto finish = [&](FrameStats& s, const FrameSetup& setup) {
        s.frame = setup.frame;
        s.timeSec = setup.timeSec;
        s.mode = toString(config.render.mode);
    };
    std::vector<FrameStats> all;
    for (int f = config.frames.start; f <= config.frames.end; ++f) {
        const size_t index = size_t(f - config.frames.start);
        if (hooks.stopRequested && hooks.stopRequested()) {
            // Stopped while replaying: the completed frames are still on disk, whole.
            if (all.size() < completed.size()) all = completed;
            break;
        }
        if (index < completed.size()) {
            const FrameStats& stored = completed[index];
            if (hooks.replayFrame) {
                const FrameSetup setup = resolveFrame(scene, config, f);
                FrameStats s = hooks.replayFrame(setup);
                finish(s, setup);
                const std::string diff = statsDifference(s, stored);
                if (!diff.empty())
                    throw RuntimeFailure("replaying frame " + std::to_string(f) + " to resume gave different statistics than "
                                         "the earlier run recorded (" + diff + "): the renderer would not continue where "
                                         "that run stopped; render again without --resume");
                if (hooks.progress) hooks.progress(int(index) + 1, total, stored);
            }
            all.push_back(stored);
            continue;
        }
        const FrameSetup setup = resolveFrame(scene, config, f);
        FrameStats s = hooks.renderFrame(setup);
        finish(s, setup);
        all.push_back(s);
        if (hooks.statsChanged) hooks.statsChanged(all);
        if (hooks.progress) hooks.progress(int(all.size()), total, s);
    }
    return all;
}

}  // namespace vpl
