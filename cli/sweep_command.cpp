// `vplpool sweep CONFIG`: the same frames in every mode across the grid of
// the config's `sweep:` section, each timed and measured against the CPU
// reference; a CSV, a Markdown table and an SVG plot of error against time
// with the Pareto front (docs/accuracy.md shows what it says).
#include "cli/commands.h"
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/image_io.h"
#include "io/formats/scene_source.h"
#include "io/record/run_report.h"
#include "io/record/sweep_report.h"
#include "io/sys/atomic_file.h"
#include "io/sys/host_info.h"
#include "pipeline/metrics.h"
#include "pipeline/render_limits.h"
#include "pipeline/sequence.h"
#include "pipeline/sweep.h"
#include "reference/reference_renderer.h"
#include "run/output_folders.h"
#include "run/render_inputs.h"
#include "run/signal_stop.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <fstream>

namespace vpl::cli {

namespace {

namespace fs = std::filesystem;

struct Frame {
    std::vector<float> rgb;
    std::vector<std::uint8_t> rgba;
};

}  // namespace

int runSweep(const SweepOptions& o) {
    Config cfg = configFromCommandLine(o.config, o.overrides);
    if (!cfg.sweep.present)
        throw InputError(SourceLoc{o.config}, "has no `sweep:` section (docs/config.md lists its keys)");
    if (o.spp) {
        if (*o.spp < 1) throw InputError(SourceLoc{"--spp"}, "expected at least 1 sample per pixel");
        cfg.sweep.referenceSpp = *o.spp;
    }
    const Scene scene = loadScene(cfg);
    {
        // Pooled runs render every frame from the selection's first to its last.
        Config span = cfg;
        span.frames.picked.clear();
        validateConfigAgainstScene(scene, span);
    }
    refuseVolumesOnGpu(cfg);
    const std::vector<SweepRun> runs = expandSweep(cfg.render, cfg.sweep);
    if (runs.empty()) throw InputError(cfg.sweep.where, "the sweep grid is empty (every combination is invalid)");
    // Every run must fit the GL device before the reference takes its time.
    const auto ctx = gpu::GlContext::create(cfg.render.backend);
    checkRenderFits(cfg, ctx->info().limits);
    for (const SweepRun& run : runs) {
        Config c = cfg;
        c.render = run.settings;
        if (!cfg.sweep.vpls.empty() || !cfg.sweep.unpooledVpls.empty())
            c.render.vplCountWhere = SourceLoc{cfg.sweep.where.file, cfg.sweep.where.line, cfg.sweep.where.column,
                                               "sweep run '" + run.label + "'"};
        checkRenderFits(c, ctx->info().limits);
    }
    const std::string folder = cfg.output.folder;
    // The folder rules and the lock of every output folder (io/sys/folder_rules.h, docs/cli.md).
    OutputFolders folders;
    folders.open(cfg, o.config, scene.sourceFiles);
    const SignalStop signals;  // Ctrl-C ends the sweep after the run in progress, with a report of those done
    std::vector<FrameSetup> frames;
    for (int i = 0; i < cfg.frames.count(); ++i) frames.push_back(resolveFrame(scene, cfg, cfg.frames.at(i)));
    std::fprintf(stderr, "vplpool: sweep of %zu runs over %zu frames at %dx%d into %s\n", runs.size(), frames.size(),
                 cfg.width, cfg.height, folder.c_str());

    // The ground truth, once per frame, written beside the runs for inspection.
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = cfg.sweep.referenceSpp;
    rs.bounces = cfg.sweep.referenceBounces;
    rs.seed = cfg.render.seed;
    std::vector<Frame> reference;
    std::vector<std::vector<float>> referenceIndirect;  // reference minus its direct light
    {
        const ref::ReferenceRenderer tracer(scene, cfg.render, rs, cfg.width, cfg.height);
        ref::ReferenceSettings directOnly = rs;
        directOnly.bounces = 0;
        // Direct light from punctual lights is exact: no sampling; an environment's is sampled.
        if (std::none_of(frames.begin(), frames.end(), [](const FrameSetup& f) { return bool(f.environment); }))
            directOnly.samplesPerPixel = 1;
        const ref::ReferenceRenderer directTracer(scene, cfg.render, directOnly, cfg.width, cfg.height);
        ensureWritableFolder(folder + "/reference");
        for (const FrameSetup& setup : frames) {
            ref::ReferenceImage img = tracer.render(setup);
            const std::string stem = folder + "/reference/" + frameFileStem(cfg.output, setup.frame);
            writeExr(stem + ".exr", ImageRgbF{img.width, img.height, img.linearRgb});
            writePng(stem + ".png", ImageRgba8{img.width, img.height, img.displayRgba8});
            std::fprintf(stderr, "vplpool: reference frame %d: %.2f s (%d spp)\n", setup.frame, img.seconds,
                         rs.samplesPerPixel);
            std::vector<float> indirect = img.linearRgb;
            const ref::ReferenceImage direct = directTracer.render(setup);
            for (std::size_t i = 0; i < indirect.size(); ++i) indirect[i] -= direct.linearRgb[i];
            writeExr(stem + ".indirect.exr", ImageRgbF{img.width, img.height, indirect});
            referenceIndirect.push_back(std::move(indirect));
            reference.push_back({std::move(img.linearRgb), std::move(img.displayRgba8)});
            if (SignalStop::stopRequested()) {
                // No run has been timed yet, so there is nothing to report; the reference frames stay.
                std::fprintf(stderr,
                             "vplpool: interrupted by %s during the reference, after %zu of %zu frames "
                             "(in %s/reference); no run was measured, so no report was written\n",
                             signalName(SignalStop::signal()), reference.size(), frames.size(), folder.c_str());
                return SignalStop::endBySignal(SignalStop::signal());
            }
        }
    }

    SweepReportInfo info;
    info.title = fs::path(o.config).filename().string() + " (" + fs::path(cfg.scenePath).filename().string() + ")";
    info.machine = hostDescription();
    info.glRenderer = ctx->info().glRenderer + " via " + ctx->info().platform;
    info.reference = "vplpool reference, " + std::to_string(rs.samplesPerPixel) + " spp, " +
                     std::to_string(rs.bounces) + " bounce(s), all lights, pixel-centre primary rays (" +
                     ref::ReferenceRenderer::embreeVersion() + ")";
    // The command as given, with the options that change what is measured (not --out: the report lies there).
    info.command = "vplpool sweep " + o.config;
    const ConfigOverrides& ov = o.overrides;
    for (const auto& [flag, value] : {std::pair<const char*, std::string>{"--scene", ov.scene}, {"--frames", ov.frames},
                                      {"--resolution", ov.resolution}, {"--backend", ov.backend},
                                      {"--seed", ov.seed.value_or("")}})
        if (!value.empty()) info.command += std::string(" ") + flag + " " + value;
    if (o.spp) info.command += " --spp " + std::to_string(*o.spp);
    info.frames = int(frames.size());
    info.timedFrames = std::max(1, int(frames.size()) - 1);
    info.width = cfg.width;
    info.height = cfg.height;

    // The frames as a run resolves them: the environment's directional lights
    // follow the run's render.environment_lights (a sweep axis); the rest is the config's.
    std::map<int, std::vector<FrameSetup>> framesByEnvironmentLights{{cfg.render.environmentLights, frames}};
    const auto framesOf = [&](const RenderSettings& settings) -> const std::vector<FrameSetup>& {
        auto it = framesByEnvironmentLights.find(settings.environmentLights);
        if (it != framesByEnvironmentLights.end()) return it->second;
        Config c = cfg;
        c.render.environmentLights = settings.environmentLights;
        std::vector<FrameSetup> out;
        for (int i = 0; i < cfg.frames.count(); ++i) out.push_back(resolveFrame(scene, c, cfg.frames.at(i)));
        return framesByEnvironmentLights.emplace(settings.environmentLights, std::move(out)).first->second;
    };
    // The GPU's direct light at every frame, to take the indirect light out of
    // each run's images (per environment light count, as the runs' frames).
    std::map<int, std::vector<std::vector<float>>> gpuDirectByEnvironmentLights;
    const auto gpuDirectOf = [&](const RenderSettings& settings) -> const std::vector<std::vector<float>>& {
        auto it = gpuDirectByEnvironmentLights.find(settings.environmentLights);
        if (it != gpuDirectByEnvironmentLights.end()) return it->second;
        RenderSettings direct = cfg.render;
        direct.mode = RenderMode::Direct;
        direct.environmentLights = settings.environmentLights;
        gpu::Renderer renderer(scene, direct, cfg.width, cfg.height);
        std::vector<std::vector<float>> out;
        for (const FrameSetup& setup : framesOf(settings)) out.push_back(renderer.render(setup).linearRgb);
        return gpuDirectByEnvironmentLights.emplace(settings.environmentLights, std::move(out)).first->second;
    };

    std::vector<SweepResult> results;
    for (std::size_t k = 0; k < runs.size() && !SignalStop::stopRequested(); ++k) {
        const SweepRun& run = runs[k];
        const std::vector<FrameSetup>& frames = framesOf(run.settings);
        const std::vector<std::vector<float>>& gpuDirect = gpuDirectOf(run.settings);
        Config runCfg = cfg;
        runCfg.render = run.settings;
        gpu::Renderer renderer(scene, run.settings, cfg.width, cfg.height);
        std::vector<double> wall, gpu;
        std::vector<float> previousImage;
        FlickerSum flicker;
        const std::string runFolder = folder + "/runs/" + std::to_string(k);
        ensureWritableFolder(runFolder);
        RadianceErrors errors, indirectErrors;
        RadianceSums indirectSums, referenceIndirectSums, imageSums, referenceSums;
        std::vector<float> de;
        // Pooled runs step their pool from the sequence's first frame, as `render` does: the
        // frames before the selection's first with advance() (its frame, f = 0, is not timed),
        // the frames a selection skips rendered whole, so each timed frame draws only its own
        // VPLs' shadow maps.
        int nextFrame = cfg.frames.sequenceStart();
        for (std::size_t f = 0; f < frames.size(); ++f) {
            if (framesCarryState(run.settings.mode))
                for (; nextFrame < frames[f].frame; ++nextFrame) {
                    const FrameSetup skipped = resolveFrame(scene, runCfg, nextFrame);
                    if (f == 0) renderer.advance(skipped);
                    else renderer.render(skipped);
                }
            nextFrame = frames[f].frame + 1;
            gpu::RenderedFrame out = renderer.render(frames[f]);
            // The first frame fills the pool (capacity shadow maps): not what a frame costs.
            if (f > 0 || frames.size() == 1) {
                wall.push_back(out.frameMs);
                double passes = 0;
                for (const auto& [name, ms] : out.passMs) passes += ms;
                gpu.push_back(passes);
            }
            errors.add(out.linearRgb, reference[f].rgb);
            std::vector<float> indirect = out.linearRgb;
            for (std::size_t i = 0; i < indirect.size(); ++i) indirect[i] -= gpuDirect[f][i];
            indirectErrors.add(indirect, referenceIndirect[f]);
            indirectSums.add(indirect);
            referenceIndirectSums.add(referenceIndirect[f]);
            const auto d = deltaE00PerPixel(out.displayRgba8, reference[f].rgba);
            de.insert(de.end(), d.begin(), d.end());
            imageSums.add(out.linearRgb);
            referenceSums.add(reference[f].rgb);
            if (f > 0) flicker.add(previousImage, out.linearRgb, reference[f - 1].rgb, reference[f].rgb);
            const std::string stem = runFolder + "/" + frameFileStem(cfg.output, frames[f].frame);
            writePng(stem + ".png", ImageRgba8{out.width, out.height, out.displayRgba8});
            // The light the bounce added, beside the reference's: `vplpool compare` and its --diff show where they differ.
            writeExr(stem + ".indirect.exr", ImageRgbF{out.width, out.height, indirect});
            previousImage = std::move(out.linearRgb);
        }
        SweepResult r;
        r.label = run.label;
        r.settings = run.settings;
        r.wallMs = median(wall);
        r.gpuMs = median(gpu);
        r.relMse = errors.relMse();
        r.indirectRelMse = indirectErrors.relMse();
        r.indirectEnergyRatio = referenceIndirectSums.luminance > 0
                                    ? indirectSums.luminance / referenceIndirectSums.luminance
                                    : 0.0;
        r.rmse = errors.rmse();
        r.maxAbs = errors.maxAbs;
        const Distribution dist = distributionOf(de);
        r.de00Mean = dist.mean;
        r.de00P95 = dist.p95;
        for (int c = 0; c < 3; ++c)
            r.channelRatio[c] = referenceSums.rgb[c] > 0 ? imageSums.rgb[c] / referenceSums.rgb[c] : 0.0;
        r.flicker = flicker.mean();
        writeFileAtomic(runFolder + "/label.txt", run.label + "\n");
        std::fprintf(stderr, "vplpool: [%zu/%zu] %s: %.1f ms, rel. MSE %.4g (indirect %.4g, energy %.3f), mean dE00 %.2f\n",
                     k + 1, runs.size(), run.label.c_str(), r.wallMs, r.relMse, r.indirectRelMse, r.indirectEnergyRatio,
                     r.de00Mean);
        results.push_back(r);
    }

    std::vector<SweepPoint> points;
    // The front is on the indirect light's error: the whole image's includes the
    // direct light and its shadow edges, the same in every mode (on a
    // normal-mapped scan it is mostly the reference's unfiltered normal map).
    for (const auto& r : results) points.push_back({r.wallMs, r.indirectRelMse});
    const std::vector<bool> front = paretoFront(points);
    for (std::size_t i = 0; i < results.size(); ++i) results[i].pareto = front[i];
    writeSweepReport(folder, info, results);
    writeSweepReportHtml(folder, info, results);
    std::fprintf(stderr, "vplpool: wrote %s/sweep.csv, sweep.md, sweep.svg and report.html (%zu of %zu runs)\n", folder.c_str(),
                 results.size(), runs.size());
    if (SignalStop::stopRequested()) return SignalStop::endBySignal(SignalStop::signal());
    return 0;
}

}  // namespace vpl::cli
