// `vplpool plan`: the effect plan of a config or a scene (pipeline/effect_plan.h),
// printed before any full render; and the plan as run.json records it.
#include "cli/plan_command.h"

#include "cli/commands.h"
#include "cli/effect_probe.h"
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/effect_choice.h"
#include "pipeline/effect_plan.h"
#include "pipeline/text.h"
#include "run/render_inputs.h"
#include "run/signal_stop.h"

#include <cstdio>
#include <string>

namespace vpl::cli {

namespace {

nlohmann::json rangesJson(const FrameRanges& r) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [a, b] : r) out.push_back({a, b});
    return out;
}

std::string framesPhrase(const FrameRanges& r) {
    const int n = countFrames(r);
    if (n == 0) return "no frame";
    return std::to_string(n) + (n == 1 ? " frame (" : " frames (") + describeFrames(r) + ")";
}

}  // namespace

nlohmann::json planJson(const EffectPlan& plan) {
    nlohmann::json effects = nlohmann::json::array();
    for (const auto& e : plan.effects) {
        nlohmann::json j = {{"effect", toString(e.effect)}, {"name", e.name}, {"on", e.on}, {"reason", e.reason},
                            {"passes", e.passes}};
        if (e.light >= 0) j["light"] = e.light;
        if (e.on) {
            j["computed_frames"] = countFrames(e.computed);
            j["computed"] = rangesJson(e.computed);
            j["reuse"] = e.reuse;
        }
        effects.push_back(j);
    }
    return {{"mode", toString(plan.mode)},
            {"reuse", plan.reuse},
            {"frames", countFrames(plan.frames)},
            {"effects", effects},
            {"gbuffer_computed_frames", countFrames(plan.gbufferComputed)},
            {"rsm_computed_frames", countFrames(plan.rsmComputed)},
            {"whole_frames_kept", countFrames(plan.wholeFrameKept)},
            {"stepped_frames", countFrames(plan.steppedFrames)},
            {"whole_frame_rule", plan.wholeFrameRule}};
}

std::string planText(const EffectPlan& plan, const Config& cfg, const std::string& what) {
    const int frames = countFrames(plan.frames);
    std::string out = "plan for " + what + " (scene " + cfg.scenePath + "): mode " + toString(plan.mode) + ", " +
                      std::to_string(cfg.width) + "x" + std::to_string(cfg.height) + ", " +
                      framesPhrase(plan.frames) + " rendered, reuse " + (plan.reuse ? "on" : "off") + "\n";
    int shadowRenders = 0, directPasses = 0;
    for (const auto& e : plan.effects) {
        char head[160];
        std::snprintf(head, sizeof head, "  %-3s  %-28s ", e.on ? "on" : "off", e.name.c_str());
        out += head + e.reason + "\n";
        if (!e.on) continue;
        const int computed = countFrames(e.computed);
        // Stepped frames draw nothing but the RSM: the effect is neither computed nor kept there.
        const int kept = frames - computed - (countFrames(plan.steppedFrames) - countOverlap(plan.steppedFrames, e.computed));
        out += "         computed on " + framesPhrase(e.computed);
        if (kept > 0) out += ", kept on " + std::to_string(kept);
        out += "; " + e.reuse + "; passes: " + e.passes + "\n";
        if (e.effect == Effect::ShadowMap) shadowRenders += computed;
        if (e.effect == Effect::DirectLight) directPasses += computed;
    }
    const int stepped = countFrames(plan.steppedFrames);
    out += "  G-buffer: rendered on " + framesPhrase(plan.gbufferComputed) + ", kept on " +
           std::to_string(frames - stepped - countFrames(plan.gbufferComputed)) + " (kept while the camera holds still)\n";
    if (stepped > 0)
        out += "  stepped over: " + framesPhrase(plan.steppedFrames) +
               " (unwritten: the pool steps through them on the RSM alone, drawing nothing else)\n";
    out += "  whole frames kept: " + std::to_string(countFrames(plan.wholeFrameKept)) + "; " + plan.wholeFrameRule + "\n";
    // Work as counts of passes: what a frame costs in each comes from the statistics (ms_<pass>).
    out += "  expected work: " + std::to_string(shadowRenders) + " shadow-map renders, " +
           std::to_string(countFrames(plan.rsmComputed)) + " RSM renders, " +
           std::to_string(countFrames(plan.gbufferComputed)) + " G-buffer passes, " + std::to_string(directPasses) +
           " direct-light passes over " + std::to_string(frames) + " frames" +
           (plan.mode == RenderMode::Pooled && plan.reuse ? " (at most: pooled frames kept whole at run time do less)" : "") +
           "\n";
    return out;
}

int runPlan(const PlanOptions& options) {
    std::vector<std::string> configs = options.configs;
    if (configs.empty()) configs.push_back("");
    for (const auto& path : configs) {
        const Config cfg = configFromCommandLine(path, options.overrides);
        // The same check render runs before it starts: a plan render would refuse is refused here.
        const std::optional<RenderInputs> inputs = loadRenderInputs(cfg);
        if (!inputs) return 1;
        const std::optional<Scene> scene = std::move(inputs->scene);
        EffectPlan plan = planEffects(*scene, cfg, &SignalStop::stopRequested);
        bool indirectOn = false;  // by the structural rules, before any choice
        for (const auto& e : plan.effects)
            if (e.effect == Effect::Indirect) indirectOn = e.on;
        const std::string what = !path.empty() ? path : !options.overrides.scene.empty() ? "--scene" : "the default config";
        // The probe and effects: auto need GL; a list or all decide without it.
        std::unique_ptr<gpu::GlContext> ctx;
        if (options.probe || needsProbe(cfg.effects)) ctx = gpu::GlContext::create(cfg.render.backend);
        const EffectsDecision decision = decideEffects(*scene, cfg, plan);
        Config runCfg = cfg;
        if (decision.skipsAny()) {
            // The plan of what render would run: the same settings with the skipped effects off.
            runCfg = applyEffectChoices(cfg, decision.choices);
            std::optional<Scene> withoutVolumes;
            if (decision.skips(SwitchableEffect::Volumes)) {
                withoutVolumes = *scene;
                withoutVolumes->volumes.clear();
            }
            plan = planEffects(withoutVolumes ? *withoutVolumes : *scene, runCfg, &SignalStop::stopRequested);
        }
        annotatePlan(plan, decision);
        std::string text = planText(plan, runCfg, what);
        if (cfg.effects.choice != EffectsSettings::Choice::All)
            text += "  effects: " + describeEffects(cfg.effects) + "\n" + decisionText(decision, "    ");
        if (decision.probe) text += probeText(*decision.probe, ctx->info().glRenderer);
        else if (options.probe) text += probeText(runProbe(*scene, cfg, indirectOn), ctx->info().glRenderer);
        std::fputs(printableText(text).c_str(), stdout);
    }
    return 0;
}

}  // namespace vpl::cli
