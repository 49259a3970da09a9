#include "pipeline/effect_choice.h"

#include <cstdio>
#include <stdexcept>

namespace vpl {

const char* toString(SwitchableEffect e) {
    switch (e) {
        case SwitchableEffect::Indirect: return "indirect";
        case SwitchableEffect::Volumes: return "volumes";
    }
    return "?";
}

bool parseSwitchableEffect(const std::string& s, SwitchableEffect& out) {
    for (SwitchableEffect e : {SwitchableEffect::Indirect, SwitchableEffect::Volumes})
        if (s == toString(e)) {
            out = e;
            return true;
        }
    return false;
}

bool parseEffectsSpec(const std::string& spec, EffectsSettings& out, std::string& error) {
    EffectsSettings s = out;
    s.listIndirect = s.listVolumes = false;
    if (spec == "all") s.choice = EffectsSettings::Choice::All;
    else if (spec == "auto") s.choice = EffectsSettings::Choice::Auto;
    else {
        s.choice = EffectsSettings::Choice::List;
        if (spec != "none") {
            std::size_t at = 0;
            while (true) {
                const std::size_t comma = spec.find(',', at);
                const std::string name = spec.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
                SwitchableEffect e;
                if (!parseSwitchableEffect(name, e)) {
                    error = (name.empty() ? std::string("an empty name") : "unknown effect '" + name + "'") +
                            "; expected auto, all, none or a comma-separated list of " + kSwitchableEffectNames;
                    return false;
                }
                (e == SwitchableEffect::Indirect ? s.listIndirect : s.listVolumes) = true;
                if (comma == std::string::npos) break;
                at = comma + 1;
            }
        }
    }
    out = s;
    return true;
}

std::string describeEffects(const EffectsSettings& s) {
    if (s.choice == EffectsSettings::Choice::All) return "all";
    if (s.choice == EffectsSettings::Choice::Auto) return "auto";
    std::string out;
    if (s.listIndirect) out += "indirect";
    if (s.listVolumes) out += std::string(out.empty() ? "" : ", ") + "volumes";
    return "[" + out + "]";
}

bool needsProbe(const EffectsSettings& s) { return s.choice == EffectsSettings::Choice::Auto; }

EffectChoice chooseEffect(const EffectsSettings& s, SwitchableEffect e, bool calledFor,
                          const std::optional<ProbeMeasure>& probe) {
    EffectChoice c;
    c.effect = e;
    c.calledFor = calledFor;
    if (!calledFor) {
        c.reason = "the scene and settings do not call for it";
        return c;
    }
    switch (s.choice) {
        case EffectsSettings::Choice::All:
            c.on = true;
            c.reason = "effects: all";
            return c;
        case EffectsSettings::Choice::List: {
            c.on = e == SwitchableEffect::Indirect ? s.listIndirect : s.listVolumes;
            c.reason = std::string(c.on ? "named in" : "not named in") + " effects: " + describeEffects(s);
            return c;
        }
        case EffectsSettings::Choice::Auto: break;
    }
    if (!probe) throw std::logic_error(std::string("effects: auto chose ") + toString(e) + " without a probe");
    c.probe = probe;
    const bool meanBelow = probe->mean < s.maxMeanDe00, p95Below = probe->p95 < s.maxP95De00;
    c.on = !(meanBelow && p95Below);
    char buf[256];
    if (!c.on)
        std::snprintf(buf, sizeof buf,
                      "the probe measured mean ΔE00 %.3f < threshold %g and 95th percentile %.3f < %g (max %.2f)",
                      probe->mean, s.maxMeanDe00, probe->p95, s.maxP95De00, probe->max);
    else if (!meanBelow)
        std::snprintf(buf, sizeof buf, "the probe measured mean ΔE00 %.3f >= threshold %g (95th percentile %.3f, max %.2f)",
                      probe->mean, s.maxMeanDe00, probe->p95, probe->max);
    else
        std::snprintf(buf, sizeof buf,
                      "the probe measured 95th percentile ΔE00 %.3f >= threshold %g (mean %.3f < %g, max %.2f)",
                      probe->p95, s.maxP95De00, probe->mean, s.maxMeanDe00, probe->max);
    c.reason = buf;
    return c;
}

Config applyEffectChoices(const Config& cfg, const std::vector<EffectChoice>& choices) {
    Config out = cfg;
    for (const auto& c : choices) {
        if (c.on || !c.calledFor) continue;
        if (c.effect == SwitchableEffect::Indirect) out.render.mode = RenderMode::Direct;
        if (c.effect == SwitchableEffect::Volumes) out.volumes.clear();
    }
    return out;
}

}  // namespace vpl
