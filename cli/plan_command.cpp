// `vplpool plan`: the effect plan of a config or a scene (pipeline/effect_plan.h),
// printed before any full render; and the plan as run.json records it.
#include "cli/plan_command.h"

#include "cli/commands.h"

#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/effect_plan.h"
#include "pipeline/metrics.h"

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

// The probe's frame: small, so it costs a fraction of one full frame.
constexpr int kProbeSize = 64;

struct ProbeFrame {
    std::vector<std::uint8_t> display;
    double ms = 0;
};

// One frame at the probe's size, rendered twice with a fresh renderer and the
// second timed (the first compiles the shaders).
ProbeFrame probeFrame(const Scene& scene, RenderSettings rs, const FrameSetup& setup) {
    rs.reuse = false;
    gpu::Renderer r(scene, rs, kProbeSize, kProbeSize);
    r.render(setup);
    gpu::RenderedFrame f = r.render(setup);
    return {std::move(f.displayRgba8), f.frameMs};
}

std::string probeLine(const char* effect, const ProbeFrame& with, const ProbeFrame& without) {
    const Distribution d = distributionOf(deltaE00PerPixel(with.display, without.display));
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "  probe: %s adds mean CIEDE2000 %.3f (95th percentile %.3f, max %.2f) at %dx%d; its frame %.1f ms, "
                  "%.1f ms without\n",
                  effect, d.mean, d.p95, d.max, kProbeSize, kProbeSize, with.ms, without.ms);
    return buf;
}

// What the effects structure cannot judge add to the first frame, measured.
std::string probe(const Scene& scene, const Config& cfg) {
    const auto ctx = gpu::GlContext::create(cfg.render.backend);
    const FrameSetup setup = resolveFrame(scene, cfg, cfg.frames.at(0));
    std::string out = "  probe of frame " + std::to_string(setup.frame) + " on " + ctx->info().glRenderer + ":\n";
    const ProbeFrame all = probeFrame(scene, cfg.render, setup);
    if (cfg.render.mode != RenderMode::Direct) {
        RenderSettings direct = cfg.render;
        direct.mode = RenderMode::Direct;
        out += probeLine("the indirect bounce", all, probeFrame(scene, direct, setup));
    }
    if (!scene.volumes.empty()) {
        Scene clear = scene;
        clear.volumes.clear();
        out += probeLine("the volume", all, probeFrame(clear, cfg.render, setup));
    }
    return out;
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
        const std::optional<Scene> scene = loadCheckedScene(cfg);
        if (!scene) return 1;
        const EffectPlan plan = planEffects(*scene, cfg, &SignalStop::stopRequested);
        const std::string what = !path.empty() ? path : !options.overrides.scene.empty() ? "--scene" : "the default config";
        std::string text = planText(plan, cfg, what);
        if (options.probe) text += probe(*scene, cfg);
        std::fputs(text.c_str(), stdout);
    }
    return 0;
}

}  // namespace vpl::cli
