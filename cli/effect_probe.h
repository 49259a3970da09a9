#pragma once
// The probe (docs/effects.md#the-probe): the sequence's first frame rendered
// small with every effect and without each effect structure cannot judge, and
// what each adds measured as CIEDE2000 per pixel; and the choice of the
// optional effects a render runs (pipeline/effect_choice.h) made on it.
// Needs a current GL context (gpu::GlContext); deterministic (a fresh renderer
// per variant, reuse off, the same frame), so a resumed run and every chunk of a
// farm job choose alike.
#include "pipeline/config.h"
#include "pipeline/effect_choice.h"
#include "pipeline/effect_plan.h"
#include "pipeline/scene.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace vpl::cli {

struct ProbeResult {
    int frame = 0;                  // the frame probed: frames.sequenceStart()
    int width = 0, height = 0;      // the probe's size (the longer side effects_probe.size)
    float exposureEv = 0;           // exposure_ev: auto is metered from the probe's own frame
    std::optional<ProbeMeasure> indirect;  // when the indirect bounce is on by rule
    std::optional<ProbeMeasure> volumes;   // when the scene has volumes
};

// Measures the indirect bounce (when `indirectOn`) and the volumes (when the
// scene has them) against the frame with every effect.
ProbeResult runProbe(const Scene& scene, const Config& cfg, bool indirectOn);

struct EffectsDecision {
    std::vector<EffectChoice> choices;  // indirect, volumes
    std::optional<ProbeResult> probe;   // effects: auto, when something was probed
    bool skipsAny() const;
    bool runs(SwitchableEffect e) const;
    bool skips(SwitchableEffect e) const;  // called for and off
};

// The choice for cfg's render of `scene`: the structural rules (planEffects on
// cfg), then the setting, probing first under auto (GL context current).
// `plan` is planEffects(scene, cfg).
EffectsDecision decideEffects(const Scene& scene, const Config& cfg, const EffectPlan& plan);

// The plan of the config the render runs (applyEffectChoices) with each skipped
// effect's reason replaced by the choice's, and each probed one's numbers added.
void annotatePlan(EffectPlan& plan, const EffectsDecision& d);
// The same in the plan's JSON (planJson): "skipped" and the probe's "probe" numbers.
void annotatePlanJson(nlohmann::json& planJson, const EffectsDecision& d);

// One line per optional effect the scene calls for: "indirect bounce: off: the
// probe measured ...". Each begins with `prefix`.
std::string decisionText(const EffectsDecision& d, const std::string& prefix);
// The plan's probe lines ("probe: the indirect bounce adds mean CIEDE2000 ...").
std::string probeText(const ProbeResult& p, const std::string& glRenderer);
// run.json's "effects_probe": the setting, the thresholds, the probe's numbers, each decision.
nlohmann::json decisionJson(const EffectsDecision& d, const EffectsSettings& s);
// run.json's "effects" (part of the run's identity): which optional effects run.
nlohmann::json decisionIdentity(const EffectsDecision& d);

}  // namespace vpl::cli
