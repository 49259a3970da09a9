#include "pipeline/sequence.h"

#include <cstdio>
#include <cstdlib>

namespace vpl {

namespace {

bool parseInt(const std::string& s, int& out) {
    if (s.empty() || s.size() > 9) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    out = std::atoi(s.c_str());
    return true;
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
    return r;
}

std::string frameFileStem(const OutputSettings& output, int frame) {
    char buf[512];
    std::snprintf(buf, sizeof buf, output.pattern.c_str(), frame);  // pattern validated by the config parser
    return buf;
}

std::vector<FrameStats> runSequence(const Scene& scene, const Config& config, const SequenceHooks& hooks) {
    std::vector<FrameStats> all;
    const int total = config.frames.count();
    for (int f = config.frames.start; f <= config.frames.end; ++f) {
        const FrameSetup setup = resolveFrame(scene, config, f);
        FrameStats s = hooks.renderFrame(setup);
        s.frame = f;
        s.timeSec = setup.timeSec;
        s.mode = toString(config.render.mode);
        all.push_back(s);
        if (hooks.statsChanged) hooks.statsChanged(all);
        if (hooks.progress) hooks.progress(int(all.size()), total, s);
    }
    return all;
}

}  // namespace vpl
