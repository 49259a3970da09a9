#pragma once
// Which optional effects a render runs (docs/effects.md#skipping-on-the-probe).
// The structural rules (pipeline/effect_plan.h) say which effects a scene calls
// for; `effects:` (EffectsSettings) may then turn some of those off:
//
//   1. all: every effect the rules turn on runs (the default; nothing changes).
//   2. a list: an effect runs when the rules turn it on and the list names it;
//      one the list does not name is off, and says so.
//   3. auto: every effect the rules turn on is probed (the first frame of the
//      sequence rendered small with and without it; cli/effect_probe.h) and
//      skipped only when BOTH its mean CIEDE2000 is below maxMeanDe00 AND its
//      95th percentile below maxP95De00. The mean alone would drop an effect
//      that changes a few regions strongly and the rest not at all; the 95th
//      percentile bounds how much of the frame may change noticeably. The
//      maximum is reported and never used: on lone scans a few pixels change
//      by ΔE00 28-62 with the bounce, so a bound on it would never skip.
//   4. an effect that is off by rule stays off whatever the setting says.
//
// Skipping the indirect bounce renders the same settings in mode direct;
// skipping volumes renders the scene without them (applyEffectChoices).
// Plain C++: the probe's numbers in, on/off and a reason out.
#include "pipeline/config.h"

#include <optional>
#include <string>
#include <vector>

namespace vpl {

enum class SwitchableEffect { Indirect, Volumes };
// "indirect", "volumes": the names `effects:` and --effects take.
const char* toString(SwitchableEffect e);
bool parseSwitchableEffect(const std::string& s, SwitchableEffect& out);
inline constexpr const char* kSwitchableEffectNames = "indirect, volumes";

// --effects auto | all | none | NAME[,NAME...]: fills choice and the list.
// Returns false with `error` set for anything else (an unknown name, an empty item).
bool parseEffectsSpec(const std::string& spec, EffectsSettings& out, std::string& error);
// "all", "auto", "[indirect, volumes]", "[]": for messages and run.json.
std::string describeEffects(const EffectsSettings& s);

// What the probe measured an effect adding to its frame, as CIEDE2000 per pixel.
struct ProbeMeasure {
    double mean = 0, p95 = 0, max = 0;
    double msWith = 0, msWithout = 0;  // the probe's frame with and without the effect
};

struct EffectChoice {
    SwitchableEffect effect = SwitchableEffect::Indirect;
    bool calledFor = false;  // the structural rules turn it on
    bool on = false;         // it runs
    std::string reason;      // why, with the probe's numbers where it was probed
    std::optional<ProbeMeasure> probe;
};

// Whether the settings need the probe for an effect the rules turn on (auto only).
bool needsProbe(const EffectsSettings& s);

// The rule above for one effect. `probe` is the measurement under auto (ignored
// otherwise); auto with calledFor and no measurement is a bug (checked).
EffectChoice chooseEffect(const EffectsSettings& s, SwitchableEffect e, bool calledFor,
                          const std::optional<ProbeMeasure>& probe);

// The config a render runs: the indirect bounce off = mode direct; volumes off =
// none. Everything else as given.
Config applyEffectChoices(const Config& cfg, const std::vector<EffectChoice>& choices);

}  // namespace vpl
