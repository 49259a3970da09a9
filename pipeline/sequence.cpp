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

namespace {

// One item of a frame list: "F", "A-B" or "A-B:STEP", as frames first..last by step.
struct FrameItem {
    int first = 0, last = 0, step = 1;
};

FrameItem parseFrameItem(const std::string& item, const std::string& spec) {
    const SourceLoc where{"--frames"};
    const std::string in = item == spec ? "" : " (in '" + spec + "')";
    const auto bad = [&](const std::string& why) { return InputError(where, "'" + item + "'" + in + ": " + why); };
    if (item.empty()) throw InputError(where, "'" + spec + "' has an empty item: expected F, A-B or A-B:STEP between the commas");
    FrameItem r;
    std::string range = item;
    if (const auto colon = item.find(':'); colon != std::string::npos) {
        range = item.substr(0, colon);
        if (!parseInt(item.substr(colon + 1), r.step) || r.step < 1)
            throw bad("the step after ':' must be a whole number >= 1");
        if (range.find('-') == std::string::npos) throw bad("a step needs a range before it (A-B:STEP)");
    }
    const auto dash = range.find('-');
    if (dash == std::string::npos) {
        if (!parseInt(range, r.first)) throw bad("expected a frame F, a range A-B or A-B:STEP (non-negative whole numbers)");
        r.last = r.first;
        return r;
    }
    if (!parseInt(range.substr(0, dash), r.first) || !parseInt(range.substr(dash + 1), r.last))
        throw bad("expected a range A-B (or A-B:STEP) of non-negative whole numbers");
    if (r.last < r.first) throw bad("the range ends before it starts");
    return r;
}

}  // namespace

FrameRange selectFrames(const FrameRange& configured, const std::string& spec) {
    const SourceLoc where{"--frames"};
    FrameRange r = configured;
    r.picked.clear();
    const auto tooMany = [&](long long count) {
        return InputError(where, "'" + spec + "' makes " + std::to_string(count) + " frames; a run renders at most " +
                                     std::to_string(kMaxFramesPerRun) + " (counted from its first frame to its last)");
    };
    // One whole number alone is a count, as it always was: the first N frames of the configured range.
    if (spec.find_first_of(",-:") == std::string::npos) {
        int n = 0;
        if (!parseInt(spec, n) || n < 1)
            throw InputError(where, "expected N (a frame count >= 1), A-B, A-B:STEP or a list such as 1,5,10-20, got '" +
                                        spec + "'");
        if (n > kMaxFramesPerRun) throw tooMany(n);
        r.end = r.start + n - 1;
        return r;
    }
    std::vector<FrameItem> items;
    std::size_t from = 0;
    while (true) {
        const auto comma = spec.find(',', from);
        items.push_back(parseFrameItem(spec.substr(from, comma == std::string::npos ? std::string::npos : comma - from), spec));
        if (comma == std::string::npos) break;
        from = comma + 1;
    }
    int first = items.front().first, last = items.front().first;
    for (const auto& it : items) {
        first = std::min(first, it.first);
        last = std::max(last, it.first + (it.last - it.first) / it.step * it.step);
    }
    // The span is what a pooled run renders (it steps through the frames between), so it is what is bounded.
    const long long span = static_cast<long long>(last) - first + 1;
    if (span > kMaxFramesPerRun) throw tooMany(span);
    std::vector<bool> chosen(std::size_t(span), false);
    for (const auto& it : items)
        for (long long f = it.first; f <= it.last; f += it.step) chosen[std::size_t(f - first)] = true;
    r.start = first;
    r.end = last;
    r.origin = std::min(configured.sequenceStart(), first);  // frames picked before the config's start begin the sequence
    if (std::find(chosen.begin(), chosen.end(), false) != chosen.end())
        for (std::size_t i = 0; i < chosen.size(); ++i)
            if (chosen[i]) r.picked.push_back(first + int(i));
    return r;
}

std::string frameSelectionSpec(const FrameRange& frames) {
    if (frames.picked.empty()) return std::to_string(frames.start) + "-" + std::to_string(frames.end);
    const std::vector<int>& p = frames.picked;
    std::string out;
    for (std::size_t i = 0; i < p.size();) {
        std::size_t j = i + 1;
        if (j < p.size()) {
            const int step = p[j] - p[i];
            while (j + 1 < p.size() && p[j + 1] - p[j] == step) ++j;
            const std::size_t length = j - i + 1;
            if (length >= 3 || step == 1) {
                out += (out.empty() ? "" : ",") + std::to_string(p[i]) + "-" + std::to_string(p[j]) +
                       (step == 1 ? "" : ":" + std::to_string(step));
                i = j + 1;
                continue;
            }
        }
        out += (out.empty() ? "" : ",") + std::to_string(p[i]);
        ++i;
    }
    return out;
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
        s.passesRun.clear();
        s.passesReused.clear();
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
    const FrameRange& frames = config.frames;
    const int total = frames.count();
    if (int(completed.size()) > total)
        throw std::invalid_argument("runSequence: " + std::to_string(completed.size()) + " completed frames for a range of " +
                                    std::to_string(total));
    for (size_t i = 0; i < completed.size(); ++i)
        if (completed[i].frame != frames.at(int(i)))
            throw std::invalid_argument("runSequence: completed[" + std::to_string(i) + "] is frame " +
                                        std::to_string(completed[i].frame) + ", expected " +
                                        std::to_string(frames.at(int(i))));
    // Nothing is left to render, so nothing needs its state rebuilt.
    if (int(completed.size()) == total) return completed;
    const auto finish = [&](FrameStats& s, const FrameSetup& setup) {
        s.frame = setup.frame;
        s.timeSec = setup.timeSec;
        s.mode = toString(config.render.mode);
    };
    std::vector<FrameStats> all;
    size_t index = 0;  // of the next written frame
    // A renderer that carries state starts at the sequence's first frame, before the selection's.
    for (int f = hooks.replayFrame ? frames.sequenceStart() : frames.start; f <= frames.end; ++f) {
        const bool written = frames.writes(f);
        // A frame the selection skips matters only to a renderer that carries state.
        if (!written && !hooks.replayFrame) continue;
        if (hooks.stopRequested && hooks.stopRequested()) {
            // Stopped while replaying: the completed frames are still on disk, whole.
            if (all.size() < completed.size()) all = completed;
            break;
        }
        if (!written) {
            hooks.replayFrame(resolveFrame(scene, config, f));
            continue;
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
            ++index;
            continue;
        }
        const FrameSetup setup = resolveFrame(scene, config, f);
        FrameStats s = hooks.renderFrame(setup);
        finish(s, setup);
        all.push_back(s);
        ++index;
        if (hooks.statsChanged) hooks.statsChanged(all);
        if (hooks.progress) hooks.progress(int(all.size()), total, s);
    }
    return all;
}

}  // namespace vpl
