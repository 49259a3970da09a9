// `vplpool reference`: the CPU ground truth for a config, in the folder layout
// `vplpool render` writes (frame PNGs and linear EXRs, run.json), so that
// `vplpool compare` can pair the two folders frame by frame.
#include "cli/commands.h"
#include "io/formats/config_json.h"
#include "io/formats/image_io.h"
#include "io/formats/scene_source.h"
#include "pipeline/sequence.h"
#include "reference/reference_renderer.h"
#include "run/batch.h"
#include "run/output_folders.h"
#include "run/run_session.h"
#include "run/render_inputs.h"
#include "run/signal_stop.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace vpl::cli {

namespace {


RunOutcome referenceOne(Config cfg, const ReferenceOptions& o, OutputFolders& folders, const std::string& configPath) {
    const std::optional<Scene> checked = loadCheckedScene(cfg);
    if (!checked) return {false, 0};
    const Scene& scene = *checked;
    // The folder rules and another writer's lock, before the ray tracer's scene is built.
    folders.check(cfg, scene.sourceFiles);
    // The metrics need radiance, so the EXR is always written.
    cfg.output.exr = true;

    ref::ReferenceSettings rs;
    rs.samplesPerPixel = o.spp;
    rs.bounces = o.bounces;
    rs.jitter = o.aa;
    rs.threads = o.threads;
    rs.seed = cfg.render.seed;
    if (o.indirectLights == "all") rs.indirectFromAllLights = true;
    else if (o.indirectLights == "primary") rs.indirectFromAllLights = false;
    else throw InputError(SourceLoc{"--indirect-lights"}, "expected all or primary, got '" + o.indirectLights + "'");
    if (o.threads < 0) throw InputError(SourceLoc{"--threads"}, "expected 0 (all cores) or more threads");
    if (!o.bounceRange.empty()) {
        const std::size_t colon = o.bounceRange.find(':');
        auto side = [&](const std::string& text, float empty) {
            if (text.empty()) return empty;
            std::size_t used = 0;
            float v = 0.f;
            try {
                v = std::stof(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != text.size() || !std::isfinite(v))
                throw InputError(SourceLoc{"--bounce-range"}, "expected MIN:MAX (numbers, either may be empty), got '" +
                                                                  o.bounceRange + "'");
            return v;
        };
        if (colon == std::string::npos)
            throw InputError(SourceLoc{"--bounce-range"}, "expected MIN:MAX, got '" + o.bounceRange + "'");
        rs.bounceMin = side(o.bounceRange.substr(0, colon), 0.f);
        rs.bounceMax = side(o.bounceRange.substr(colon + 1), std::numeric_limits<float>::infinity());
        if (!(rs.bounceMin >= 0.f && rs.bounceMax > rs.bounceMin))
            throw InputError(SourceLoc{"--bounce-range"}, "expected 0 <= MIN < MAX, got '" + o.bounceRange + "'");
    }
    rs.indirectClamp = float(o.indirectClamp);
    const ref::ReferenceRenderer renderer(scene, cfg.render, rs, cfg.width, cfg.height);

    const std::string& folder = cfg.output.folder;
    RunSession session(cfg, configPath, folders, scene.sourceFiles);
    session.start({
        {"vplpool_version", VPLPOOL_VERSION},
        {"build_type", VPLPOOL_BUILD_TYPE},
        {"renderer", "reference"},
        {"ray_tracer", ref::ReferenceRenderer::embreeVersion()},
        {"resolved_config", referenceConfigJson(cfg)},
        {"spp", rs.samplesPerPixel},
        {"bounces", rs.bounces},
        {"primary_rays", rs.jitter ? "jittered" : "pixel_centre"},
        {"indirect_lights", rs.indirectFromAllLights ? "all" : "primary"},
        {"bounce_range", o.bounceRange.empty() ? nlohmann::json() : nlohmann::json(o.bounceRange)},
        {"indirect_clamp", o.indirectClamp},
        {"scene_triangles", scene.triangleCount()},
        {"scene_warnings", printableWarnings(scene)},
        {"frames", nlohmann::json::array()},
    }, std::nullopt);
    RunRecord& record = session.record();
    nlohmann::json& run = record.members();

    double renderSeconds = 0;
    std::uint64_t totalRays = 0;
    SequenceHooks hooks;
    hooks.renderFrame = [&](const FrameSetup& setup) {
        ref::ReferenceImage img = renderer.render(setup);
        const std::string stem = folder + "/" + frameFileStem(cfg.output, setup.frame);
        if (cfg.output.png) writePng(stem + ".png", ImageRgba8{img.width, img.height, std::move(img.displayRgba8)});
        writeExr(stem + ".exr", ImageRgbF{img.width, img.height, std::move(img.linearRgb), std::move(img.alpha)});
        renderSeconds += img.seconds;
        totalRays += img.rays;
        run["threads"] = img.threads;
        run["frames"].push_back({{"frame", setup.frame},
                                 {"seconds", img.seconds},
                                 {"rays", img.rays},
                                 {"rays_per_second", img.seconds > 0 ? double(img.rays) / img.seconds : 0.0}});
        record.write();
        FrameStats s;
        s.frameMs = img.seconds * 1000.0;
        return s;
    };
    hooks.stopRequested = &SignalStop::stopRequested;
    hooks.progress = [&](int n, int of, const FrameStats& s) {
        const auto& last = run["frames"].back();
        std::fprintf(stderr, "vplpool: reference frame %d (%d/%d) %.2f s, %.2f M rays/s\n", s.frame, n, of,
                     last["seconds"].get<double>(), last["rays_per_second"].get<double>() * 1e-6);
    };
    const RunRecord::Frames ran = session.runFrames(scene, hooks);
    const std::vector<FrameStats>& stats = ran.stats;
    const bool stopped = ran.stopped;
    const double seconds = ran.seconds;
    run["render_seconds"] = renderSeconds;
    run["rays"] = totalRays;
    run["rays_per_second"] = renderSeconds > 0 ? double(totalRays) / renderSeconds : 0.0;
    session.finish(ran, /*report=*/false, /*ffmpeg=*/"");
    std::fprintf(stderr, "vplpool: %s %zu of %d reference frames to %s (%.2f s, %d spp, %d bounce%s, %.2f M rays/s)\n",
                 stopped ? "interrupted: wrote" : "wrote", stats.size(), cfg.frames.count(), folder.c_str(), seconds,
                 rs.samplesPerPixel, rs.bounces, rs.bounces == 1 ? "" : "s",
                 renderSeconds > 0 ? double(totalRays) / renderSeconds * 1e-6 : 0.0);
    return {!stopped, int(stats.size())};
}

}  // namespace

int runReference(const ReferenceOptions& options) {
    if (options.configs.size() > 1 && !options.overrides.out.empty())
        throw InputError(SourceLoc{"--out"}, "--out names one folder; with several configs, each goes to its own");
    OutputFolders folders;
    return runBatch(options.configs, "references", [&](const std::string& path) {
        Config cfg = configFromCommandLine(path, options.overrides);
        // Beside the GPU render's folder, never in it: the file names are the same.
        if (options.overrides.out.empty()) cfg.output.folder += "_reference";
        return referenceOne(cfg, options, folders, path);
    });
}

}  // namespace vpl::cli
