// `vplpool render`: config and overrides in, frames and statistics out.
#include "cli/commands.h"
#include "cli/effect_probe.h"
#include "cli/plan_command.h"
#include "gpu/context.h"
#include "gpu/exposure_meter.h"
#include "gpu/renderer.h"
#include "io/formats/config_json.h"
#include "io/formats/config_yaml.h"
#include "io/formats/image_io.h"
#include "io/formats/ocio_display.h"
#include "io/formats/scene_source.h"
#include "io/record/run_folder.h"
#include "io/record/run_report.h"
#include "io/sys/host_info.h"
#include "pipeline/display.h"
#include "pipeline/effect_choice.h"
#include "pipeline/exposure.h"
#include "pipeline/frame.h"
#include "pipeline/render_limits.h"
#include "pipeline/sequence.h"
#include "run/batch.h"
#include "run/output_folders.h"
#include "run/render_inputs.h"
#include "run/run_session.h"
#include "run/signal_stop.h"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace vpl::cli {

namespace {


void showProgress(int done, int total, const FrameStats& s, bool tty) {
    if (tty) {
        const int width = 30, filled = total ? done * width / total : width;
        std::fprintf(stderr, "\r[%s%s] %d/%d  frame %d  %.1f ms ", std::string(filled, '#').c_str(),
                     std::string(width - filled, ' ').c_str(), done, total, s.frame, s.frameMs);
        if (done == total) std::fputc('\n', stderr);
    } else {
        std::fprintf(stderr, "vplpool: frame %d (%d/%d) %.1f ms\n", s.frame, done, total, s.frameMs);
    }
    std::fflush(stderr);
}

FrameStats statsOf(const gpu::RenderedFrame& img) {
    FrameStats s;
    s.frameMs = img.frameMs;
    s.passMs = img.passMs;
    s.pool = img.pool;
    const auto joined = [](const std::vector<std::string>& names) {
        std::string out;
        for (const auto& n : names) out += (out.empty() ? "" : "+") + n;
        return out;
    };
    s.passesRun = joined(img.passesRun);
    s.passesReused = joined(img.passesReused);
    return s;
}

// exposure_ev: auto: the sequence's first frame (frames.sequenceStart(), whatever
// --frames picks) metered (gpu/exposure_meter.h), and the EV held for every frame. Deterministic, so
// --resume and every chunk of a farm job meter the same EV. A run that starts at that frame meters
// it as it renders it (`renderer`, then Renderer::reexpose: no second render) and returns the
// frame to write; any other (--resume, a chunk, a selection that starts later) renders it apart.
std::optional<gpu::RenderedFrame> meterExposure(const Scene& scene, Config& cfg, gpu::Renderer* renderer) {
    const auto t0 = std::chrono::steady_clock::now();
    const FrameSetup setup = resolveFrame(scene, cfg, cfg.frames.sequenceStart());
    std::optional<gpu::RenderedFrame> first;
    std::optional<float> ev;
    if (renderer) {
        first = renderer->render(setup);
        ev = gpu::meterRenderedFrame(*renderer, *first);
        if (ev) {
            gpu::RenderedFrame shown = renderer->reexpose(setup, *ev);
            first->linearRgb = std::move(shown.linearRgb);
            first->displayRgba8 = std::move(shown.displayRgba8);
        }
    } else {
        ev = gpu::meterExposureEv(scene, cfg.render, cfg.width, cfg.height, setup);
    }
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (ev) {
        cfg.render.exposureEv = *ev;
        std::fprintf(stderr, "vplpool: exposure auto: EV %+.2f, metered from frame %d (%.2f s%s)\n", double(*ev),
                     cfg.frames.sequenceStart(), sec, renderer ? ", the frame the run writes first" : "");
    } else {
        std::fprintf(stderr, "vplpool: exposure auto: frame %d shows no lit geometry to meter: EV %+.2f kept\n",
                     cfg.frames.sequenceStart(), double(cfg.render.exposureEv));
    }
    return first;
}

// Renders one config; `ffmpeg` (its path, or "" without --video) encodes the finished sequence.
// `check`: the goldens of --check-against, which the output folder keeps apart from.
RunOutcome renderOne(const Config& config, bool resume, OutputFolders& folders, const std::string& configPath,
                     const std::string& ffmpeg, const GoldenCheck& check) {
    Config cfg = config;  // exposure_ev: auto sets its exposureEv below; effects: skipped ones are turned off
    // Everything that can be wrong with the input is found before any output exists.
    std::optional<RenderInputs> inputs = loadRenderInputs(cfg);
    if (!inputs) return {false, 0};
    Scene& scene = inputs->scene;
    const std::unique_ptr<OcioDisplay> ocio = std::move(inputs->ocio);
    // Where this run writes, before it spends time on a probe or on metering (io/sys/folder_rules.h).
    std::vector<FolderUse> apart;
    if (!check.folder.empty()) {
        const FolderUse goldens{check.folder, SourceLoc{"--check-against"}, "goldens folder"};
        if (check.update)
            checkFolderToWrite(goldens, scene.sourceFiles, "the scene " + cfg.scenePath + " reads",
                               {FolderUse{cfg.output.folder, cfg.output.folderWhere, "output folder"}});
        apart.push_back(goldens);
    }
    folders.check(cfg, scene.sourceFiles, apart);

    const auto ctx = gpu::GlContext::create(cfg.render.backend);
    const auto& info = ctx->info();
    std::fprintf(stderr, "vplpool: back end %s (%s), GL_RENDERER %s\n", toString(info.backend), info.platform.c_str(),
                 info.glRenderer.c_str());
    checkRenderFits(cfg, info.limits);  // before the renderer allocates anything
    // effects: all | auto | a list (pipeline/effect_choice.h): under auto the probe runs
    // here, before any output; the render then runs the same settings with what it
    // skips turned off (the bounce: mode direct; volumes: none).
    EffectPlan plan = planEffects(scene, cfg, &SignalStop::stopRequested);
    const EffectsDecision effects = decideEffects(scene, cfg, plan);
    if (cfg.effects.choice != EffectsSettings::Choice::All) {
        std::string said = "vplpool: effects " + describeEffects(cfg.effects);
        if (effects.probe)
            said += " (probe: frame " + std::to_string(effects.probe->frame) + " at " +
                    std::to_string(effects.probe->width) + "x" + std::to_string(effects.probe->height) + ")";
        std::fprintf(stderr, "%s\n%s", said.c_str(), decisionText(effects, "vplpool:   ").c_str());
    }
    Config asked = cfg;  // what was asked, as run.json's resolved_config records it
    if (effects.skipsAny()) {
        cfg = applyEffectChoices(cfg, effects.choices);
        if (effects.skips(SwitchableEffect::Volumes)) scene.volumes.clear();
        plan = planEffects(scene, cfg, &SignalStop::stopRequested);
    }
    const bool meterFirstFrame = cfg.render.exposureAuto && !resume && cfg.frames.at(0) == cfg.frames.sequenceStart();
    if (cfg.render.exposureAuto && !meterFirstFrame) meterExposure(scene, cfg, nullptr);
    gpu::Renderer renderer(scene, cfg.render, cfg.width, cfg.height);
    std::optional<gpu::RenderedFrame> first;  // the run's first frame, drawn to meter it
    double firstSeconds = 0;                  // its drawing and metering, part of the frames' wall time
    if (meterFirstFrame) {
        const auto t0 = std::chrono::steady_clock::now();
        first = meterExposure(scene, cfg, &renderer);
        firstSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    if (cfg.render.exposureAuto) asked.render.exposureEv = cfg.render.exposureEv;

    const std::string& folder = cfg.output.folder;
    RunSession session(cfg, configPath, folders, scene.sourceFiles, apart);

    // Everything the images and statistics depend on; --resume compares it with the earlier run's.
    nlohmann::json run = {
        {"vplpool_version", VPLPOOL_VERSION},
        {"build_type", VPLPOOL_BUILD_TYPE},
        {"backend", toString(info.backend)},
        {"gl_renderer", info.glRenderer},
        {"gl_version", info.glVersion},
        {"scene_fingerprint", sceneFingerprint(cfg.scenePath, scene.sourceFiles)},
        {"resolved_config", configJson(asked)},
        // Which optional effects run: the decision effects: auto made, so a resumed run that
        // would decide otherwise is refused (it is deterministic: the same frame, reuse off).
        {"effects", decisionIdentity(effects)},
    };
    // The look, by its bytes: the same config path may hold another look tomorrow.
    if (ocio) run["ocio_fingerprint"] = ocio->fingerprint();
    const bool carry = framesCarryState(cfg.render.mode);
    if (resume) session.resume(run, kResumeIgnores, carry);
    // A finished sequence stays as it is, its report included; --video adds a missing video,
    // and its record to the run.json that describes the folder.
    if (session.finishedBefore()) {
        session.addMissingVideo(ffmpeg);
        return {true, 0};
    }
    const int done = session.framesDone(), total = cfg.frames.count();
    const bool replay = session.replays();
    // The plan, after the resume check: how frames are computed is not what they are.
    annotatePlan(plan, effects);
    nlohmann::json planRecord = planJson(plan);
    annotatePlanJson(planRecord, effects);
    run["effect_plan"] = planRecord;
    run["effects_decision"] = decisionJson(effects, cfg.effects);
    run["platform"] = info.platform;
    run["gl_vendor"] = info.glVendor;
    run["scene_triangles"] = scene.triangleCount();
    run["scene_warnings"] = printableWarnings(scene);
    if (resume) {
        run["resumed_frames"] = done;
        run["replayed_frames"] = replay ? done : 0;
    }
    session.start(std::move(run), gpu::Renderer::passNames());

    const bool tty = ::isatty(STDERR_FILENO);
    SequenceHooks hooks;
    hooks.renderFrame = [&](const FrameSetup& setup) {
        gpu::RenderedFrame img = first ? std::move(*first) : renderer.render(setup);
        first.reset();
        const std::string stem = folder + "/" + frameFileStem(cfg.output, setup.frame);
        FrameStats s = statsOf(img);
        if (ocio && cfg.output.png) {
            img.displayRgba8 = ocio->displayRgba8(straightRgb(img.linearRgb, img.alpha), cfg.render.exposureEv);
            putAlpha(img.displayRgba8, img.alpha);
        }
        if (cfg.output.png) writePng(stem + ".png", ImageRgba8{img.width, img.height, std::move(img.displayRgba8)});
        if (cfg.output.exr)
            writeExr(stem + ".exr", ImageRgbF{img.width, img.height, std::move(img.linearRgb), std::move(img.alpha)});
        return s;
    };
    // Pooled mode steps its pool (Renderer::advance, no image) through the frames a resumed
    // run completed, the frames a selection skips and those before it from the sequence's
    // first, so that each written frame is the one of a run that wrote them all.
    double replaySeconds = 0, stepSeconds = 0;
    int steppedFrames = 0;
    if (carry)
        hooks.replayFrame = [&](const FrameSetup& setup) {
            const auto t0 = std::chrono::steady_clock::now();
            FrameStats s = statsOf(renderer.advance(setup));
            const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (cfg.frames.writes(setup.frame)) replaySeconds += dt;
            else {
                stepSeconds += dt;
                ++steppedFrames;
            }
            return s;
        };
    if (carry && cfg.frames.carriedSpanCount() > total)
        std::fprintf(stderr,
                     "vplpool: %s mode carries its VPL pool from frame to frame: it steps the pool through the %d "
                     "other frames of %d-%d, drawing nothing (docs/cli.md#frame-selections)\n",
                     toString(cfg.render.mode), cfg.frames.carriedSpanCount() - total, cfg.frames.sequenceStart(), cfg.frames.end);
    hooks.stopRequested = &SignalStop::stopRequested;
    hooks.progress = [&](int n, int of, const FrameStats& s) { showProgress(n, of, s, tty); };
    RunRecord::Frames ran;
    try {
        ran = session.runFrames(scene, hooks);
    } catch (const std::exception&) {
        if (tty) std::fputc('\n', stderr);
        throw;
    }
    const std::vector<FrameStats>& stats = ran.stats;
    const bool stopped = ran.stopped;
    const double seconds = ran.seconds + firstSeconds;
    if (stopped && tty) std::fputc('\n', stderr);
    RunRecord& record = session.record();
    if (firstSeconds > 0) record.members()["wall_seconds"] = seconds;
    if (replay) record.members()["replay_seconds"] = replaySeconds;
    if (steppedFrames > 0) {
        record.members()["stepped_frames"] = steppedFrames;
        record.members()["step_seconds"] = stepSeconds;
    }
    session.finish(ran, /*report=*/true, ffmpeg);
    const int rendered = int(stats.size()) - done;
    if (stopped)
        std::fprintf(stderr, "vplpool: interrupted by %s: %s complete in %s; continue with --resume\n",
                     signalName(SignalStop::signal()),
                     stats.empty() ? "no frame" : firstFrames(cfg.frames, int(stats.size())).c_str(), folder.c_str());
    else if (rendered > 0 && (replay || steppedFrames > 0)) {
        const double stepping = replaySeconds + stepSeconds;
        std::fprintf(stderr,
                     "vplpool: wrote %d frames to %s (%.2f s: %.2f s stepping the pool through %d frames, %.1f ms per "
                     "written frame)\n",
                     rendered, folder.c_str(), seconds, stepping, (replay ? done : 0) + steppedFrames,
                     (seconds - stepping) * 1000.0 / rendered);
    }
    else if (rendered > 0)
        std::fprintf(stderr, "vplpool: wrote %d frames to %s (%.2f s, %.1f ms per frame)\n", rendered, folder.c_str(),
                     seconds, seconds * 1000.0 / rendered);
    return {!stopped, rendered};
}

}  // namespace

int runRender(const RenderOptions& options) {
    if (options.configs.size() > 1 && !options.overrides.out.empty())
        throw InputError(SourceLoc{"--out"}, "--out names one folder; with several configs, set output.folder in each");
    OutputFolders folders;
    const GoldenCheck& check = options.check;
    if (check.folder.empty() && (check.maxDe00 || check.maxRelMse || check.update))
        throw InputError(SourceLoc{check.update ? "--update-goldens" : check.maxDe00 ? "--max-de00" : "--max-relmse"},
                         "needs --check-against DIR");
    if (!check.folder.empty() && options.configs.size() > 1)
        throw InputError(SourceLoc{"--check-against"}, "names one folder of golden frames; check one config at a time");
    for (const auto& [name, value] : {std::pair{"--max-de00", check.maxDe00}, std::pair{"--max-relmse", check.maxRelMse}})
        if (value && !(*value >= 0 && std::isfinite(*value)))
            throw InputError(SourceLoc{name}, "expected a finite number >= 0");
    // Before rendering: a run whose check cannot start is not worth rendering.
    std::error_code ec;
    if (!check.folder.empty() && !check.update && !std::filesystem::is_directory(check.folder, ec))
        throw InputError(SourceLoc{"--check-against"}, "'" + check.folder +
                                                           "' is not a folder; render with --update-goldens to make it "
                                                           "from this run");
    // Before rendering too: hours of frames should not end in "ffmpeg is not installed".
    std::string ffmpeg;
    if (options.video) {
        ffmpeg = findOnPath("ffmpeg");
        if (ffmpeg.empty())
            throw InputError(SourceLoc{"--video"}, "needs ffmpeg, which is not installed (no ffmpeg on PATH; on Debian: "
                                                   "apt-get install ffmpeg); render without --video for the image "
                                                   "sequence alone");
    }
    return runBatch(options.configs, "renders", [&](const std::string& path) {
        const Config cfg = configFromCommandLine(path, options.overrides);
        if (options.video && !cfg.output.png)
            throw InputError(cfg.output.folderWhere, "--video encodes the PNG frames, and this config writes none "
                                                     "(output.png: false)");
        if (!check.folder.empty() && !cfg.output.png)
            throw InputError(cfg.output.folderWhere, "--check-against compares the PNG frames, and this config "
                                                     "writes none (output.png: false)");
        RunOutcome outcome = renderOne(cfg, options.resume, folders, path, ffmpeg, check);
        if (outcome.finished && !check.folder.empty()) {
            std::vector<std::string> stems;
            for (int i = 0; i < cfg.frames.count(); ++i) stems.push_back(frameFileStem(cfg.output, cfg.frames.at(i)));
            outcome.checkPassed = checkAgainstGoldens(cfg.output.folder, stems, cfg.output.exr, check);
        }
        return outcome;
    });
}

}  // namespace vpl::cli
