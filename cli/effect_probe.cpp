#include "cli/effect_probe.h"

#include "gpu/exposure_meter.h"
#include "gpu/renderer.h"
#include "pipeline/effect_plan.h"
#include "pipeline/exposure.h"
#include "pipeline/frame.h"
#include "pipeline/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vpl::cli {

namespace {

struct ProbeFrame {
    std::vector<std::uint8_t> display;
    double ms = 0;
};

// One frame at the probe's size, rendered twice with a fresh renderer and the
// second timed (the first compiles the shaders).
ProbeFrame probeFrame(const Scene& scene, RenderSettings rs, const FrameSetup& setup, int w, int h) {
    rs.reuse = false;
    gpu::Renderer r(scene, rs, w, h);
    r.render(setup);
    gpu::RenderedFrame f = r.render(setup);
    return {std::move(f.displayRgba8), f.frameMs};
}

ProbeMeasure measure(const ProbeFrame& with, const ProbeFrame& without) {
    const Distribution d = distributionOf(deltaE00PerPixel(with.display, without.display));
    return {d.mean, d.p95, d.max, with.ms, without.ms};
}

const char* effectName(SwitchableEffect e) {
    return e == SwitchableEffect::Indirect ? "indirect bounce" : "volumes";
}

nlohmann::json measureJson(const ProbeMeasure& m) {
    return {{"mean_de00", m.mean}, {"p95_de00", m.p95}, {"max_de00", m.max}, {"frame_ms_with", m.msWith},
            {"frame_ms_without", m.msWithout}};
}

}  // namespace

ProbeResult runProbe(const Scene& scene, const Config& cfg, bool indirectOn) {
    ProbeResult p;
    p.frame = cfg.frames.sequenceStart();
    // The frame's aspect kept, its longer side the probe's size.
    const int size = cfg.effects.probeSize;
    const double aspect = double(cfg.width) / double(cfg.height);
    p.width = aspect >= 1 ? size : std::max(1, int(std::lround(size * aspect)));
    p.height = aspect >= 1 ? std::max(1, int(std::lround(size / aspect))) : size;
    const FrameSetup setup = resolveFrame(scene, cfg, p.frame);
    RenderSettings rs = cfg.render;
    // A metered exposure is metered here too, on the frame with every effect: differences
    // are measured in the image that render would show, not in one left black or blown out.
    if (rs.exposureAuto) {
        rs.reuse = false;
        if (const auto ev = gpu::meterExposureEv(scene, rs, p.width, p.height, setup)) rs.exposureEv = *ev;
    }
    p.exposureEv = rs.exposureEv;
    const ProbeFrame all = probeFrame(scene, rs, setup, p.width, p.height);
    if (indirectOn && rs.mode != RenderMode::Direct) {
        RenderSettings direct = rs;
        direct.mode = RenderMode::Direct;
        p.indirect = measure(all, probeFrame(scene, direct, setup, p.width, p.height));
    }
    if (!scene.volumes.empty()) {
        Scene clear = scene;
        clear.volumes.clear();
        p.volumes = measure(all, probeFrame(clear, rs, setup, p.width, p.height));
    }
    return p;
}

bool EffectsDecision::skipsAny() const {
    return std::any_of(choices.begin(), choices.end(), [](const EffectChoice& c) { return c.calledFor && !c.on; });
}

bool EffectsDecision::runs(SwitchableEffect e) const {
    for (const auto& c : choices)
        if (c.effect == e) return c.on;
    return false;
}

bool EffectsDecision::skips(SwitchableEffect e) const {
    for (const auto& c : choices)
        if (c.effect == e) return c.calledFor && !c.on;
    return false;
}

EffectsDecision decideEffects(const Scene& scene, const Config& cfg, const EffectPlan& plan) {
    bool indirectOn = false, volumesOn = false;
    for (const auto& e : plan.effects) {
        if (e.effect == Effect::Indirect) indirectOn = e.on;
        if (e.effect == Effect::Volume) volumesOn = e.on;
    }
    EffectsDecision d;
    std::optional<ProbeMeasure> indirect, volumes;
    if (needsProbe(cfg.effects) && (indirectOn || volumesOn)) {
        d.probe = runProbe(scene, cfg, indirectOn);
        indirect = d.probe->indirect;
        volumes = d.probe->volumes;
    }
    d.choices.push_back(chooseEffect(cfg.effects, SwitchableEffect::Indirect, indirectOn, indirect));
    d.choices.push_back(chooseEffect(cfg.effects, SwitchableEffect::Volumes, volumesOn, volumes));
    return d;
}

namespace {

const EffectChoice* choiceFor(const EffectsDecision& d, Effect e) {
    for (const auto& c : d.choices)
        if ((e == Effect::Indirect && c.effect == SwitchableEffect::Indirect) ||
            (e == Effect::Volume && c.effect == SwitchableEffect::Volumes))
            return &c;
    return nullptr;
}

}  // namespace

void annotatePlan(EffectPlan& plan, const EffectsDecision& d) {
    for (auto& e : plan.effects) {
        const EffectChoice* c = choiceFor(d, e.effect);
        if (!c || !c->calledFor) continue;
        if (!c->on) e.reason = "skipped: " + c->reason;
        else if (c->probe) e.reason += "; kept: " + c->reason;
    }
}

void annotatePlanJson(nlohmann::json& planJ, const EffectsDecision& d) {
    for (auto& e : planJ["effects"]) {
        const std::string name = e.value("effect", "");
        const EffectChoice* c = choiceFor(d, name == "indirect" ? Effect::Indirect : name == "volume" ? Effect::Volume
                                                                                                      : Effect::DirectLight);
        if (!c || !c->calledFor) continue;
        e["skipped"] = !c->on;
        if (c->probe) e["probe"] = measureJson(*c->probe);
    }
}

std::string decisionText(const EffectsDecision& d, const std::string& prefix) {
    std::string out;
    for (const auto& c : d.choices) {
        if (!c.calledFor) continue;
        out += prefix + effectName(c.effect) + ": " + (c.on ? "on: " : "off: ") + c.reason;
        if (c.probe) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "; its probe frame %.1f ms, %.1f ms without", c.probe->msWith,
                          c.probe->msWithout);
            out += buf;
        }
        out += "\n";
    }
    return out;
}

std::string probeText(const ProbeResult& p, const std::string& glRenderer) {
    std::string out = "  probe of frame " + std::to_string(p.frame) + " on " + glRenderer + ":\n";
    const auto line = [&](const char* effect, const ProbeMeasure& m) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "  probe: %s adds mean CIEDE2000 %.3f (95th percentile %.3f, max %.2f) at %dx%d; its frame "
                      "%.1f ms, %.1f ms without\n",
                      effect, m.mean, m.p95, m.max, p.width, p.height, m.msWith, m.msWithout);
        out += buf;
    };
    if (p.indirect) line("the indirect bounce", *p.indirect);
    if (p.volumes) line("the volume", *p.volumes);
    return out;
}

nlohmann::json decisionJson(const EffectsDecision& d, const EffectsSettings& s) {
    nlohmann::json j = {{"choice", describeEffects(s)},
                        {"max_mean_de00", s.maxMeanDe00},
                        {"max_p95_de00", s.maxP95De00},
                        {"probe_size", s.probeSize}};
    if (d.probe) {
        j["probe"] = {{"frame", d.probe->frame}, {"width", d.probe->width}, {"height", d.probe->height},
                      {"exposure_ev", d.probe->exposureEv}};
    }
    nlohmann::json decisions = nlohmann::json::array();
    for (const auto& c : d.choices) {
        nlohmann::json e = {{"effect", toString(c.effect)}, {"called_for", c.calledFor}, {"on", c.on},
                            {"reason", c.reason}};
        if (c.probe) e["probe"] = measureJson(*c.probe);
        decisions.push_back(e);
    }
    j["decisions"] = decisions;
    return j;
}

nlohmann::json decisionIdentity(const EffectsDecision& d) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& c : d.choices) j[toString(c.effect)] = c.on;
    return j;
}

}  // namespace vpl::cli
