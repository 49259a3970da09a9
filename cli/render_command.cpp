// `vplpool render`: config and overrides in, frames and statistics out.
#include "cli/commands.h"

#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/atomic_file.h"
#include "io/config_yaml.h"
#include "io/image_io.h"
#include "io/scene_source.h"
#include "pipeline/sequence.h"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

namespace vpl::cli {

namespace {

namespace fs = std::filesystem;

void parseResolution(const std::string& spec, int& w, int& h) {
    const auto x = spec.find('x');
    char* end = nullptr;
    long a = -1, b = -1;
    if (x != std::string::npos) {
        a = std::strtol(spec.c_str(), &end, 10);
        if (end != spec.c_str() + x) a = -1;
        b = std::strtol(spec.c_str() + x + 1, &end, 10);
        if (*end != '\0') b = -1;
    }
    if (a < 1 || b < 1 || a > 16384 || b > 16384)
        throw InputError(SourceLoc{"--resolution"}, "expected WxH with 1 <= W, H <= 16384 (e.g. 640x480), got '" + spec + "'");
    w = int(a);
    h = int(b);
}

// The config for one render: a file, --scene alone, or the embedded default; then overrides.
Config buildConfig(const std::string& configPath, const RenderOptions& o) {
    Config cfg;
    if (!configPath.empty()) {
        cfg = loadConfigFile(configPath);
    } else if (o.scene.empty()) {
        cfg = embeddedDefaultConfig();
    } else {
        cfg.output.folder = (fs::current_path() / "out" / fs::path(o.scene).stem()).string();
    }
    if (!o.scene.empty()) {
        const bool generated = o.scene.rfind("generated:", 0) == 0;
        cfg.scenePath = generated ? o.scene : fs::absolute(o.scene).string();
        cfg.sceneWhere = SourceLoc{"--scene"};
    }
    if (!o.frames.empty()) cfg.frames = selectFrames(cfg.frames, o.frames);
    if (!o.resolution.empty()) parseResolution(o.resolution, cfg.width, cfg.height);
    if (!o.mode.empty() && !parseRenderMode(o.mode, cfg.render.mode))
        throw InputError(SourceLoc{"--mode"}, "unknown mode '" + o.mode + "' (direct, rsm, pooled, allsm)");
    if (!o.backend.empty() && !parseBackend(o.backend, cfg.render.backend))
        throw InputError(SourceLoc{"--backend"}, "unknown back end '" + o.backend + "' (auto, egl, osmesa)");
    if (!o.out.empty()) cfg.output.folder = fs::absolute(o.out).string();
    if (o.seed) cfg.render.seed = *o.seed;
    if (o.vpls) {
        if (*o.vpls < 2 || *o.vpls > 4096) throw InputError(SourceLoc{"--vpls"}, "expected 2..4096 VPLs");
        // Keep the config's split between pooled and unpooled VPLs.
        const double unpooledShare = double(cfg.render.unpooledVpls) / cfg.render.vplCount;
        cfg.render.vplCount = *o.vpls;
        cfg.render.unpooledVpls = std::min(*o.vpls - 1, int(unpooledShare * *o.vpls + 0.5));
    }
    if (o.exr) cfg.output.exr = true;
    if (cfg.scenePath.empty())
        throw InputError(SourceLoc{configPath.empty() ? "--scene" : configPath}, "no scene given (set `scene:` or --scene)");
    return cfg;
}

nlohmann::json vec(const glm::vec3& v) { return {v.x, v.y, v.z}; }

nlohmann::json configJson(const Config& c) {
    nlohmann::json lights = nlohmann::json::array();
    for (const auto& l : c.lights) {
        nlohmann::json j = {{"name", l.name}, {"overrides_gltf", l.overridesGltf}};
        if (l.intensity) j["intensity"] = *l.intensity;
        if (l.color) j["color"] = vec(*l.color);
        if (l.position) j["position"] = vec(*l.position);
        j["keyframed"] = !l.path.position.empty() || !l.path.target.empty() || !l.path.direction.empty() ||
                         !l.path.color.empty() || !l.path.intensity.empty();
        lights.push_back(j);
    }
    return {
        {"config", c.sourcePath},
        {"scene", c.scenePath},
        {"camera", c.camera.kind == CameraSpec::Kind::Auto ? "auto"
                   : c.camera.kind == CameraSpec::Kind::Gltf ? "gltf:" + c.camera.gltfName
                                                             : "look_at"},
        {"gltf_lights", c.gltfLights},
        {"lights", lights},
        {"frames", {{"start", c.frames.start}, {"end", c.frames.end}, {"fps", c.frames.fps}}},
        {"resolution", {c.width, c.height}},
        {"render",
         {{"mode", toString(c.render.mode)},
          {"backend", toString(c.render.backend)},
          {"exposure_ev", c.render.exposureEv},
          {"tonemap", toString(c.render.toneMap)},
          {"shadow_map_size", c.render.shadowMapSize},
          {"shadow_filter_radius", c.render.shadowFilterRadius},
          {"background", vec(c.render.background)},
          {"seed", c.render.seed},
          {"vpls", c.render.vplCount},
          {"unpooled_vpls", c.render.unpooledVpls},
          {"pool_min_removed", c.render.poolMinRemoved},
          {"pool_max_added", c.render.poolMaxAdded},
          {"rsm_size", c.render.rsmSize},
          {"vpl_shadow_map_size", c.render.vplShadowMapSize},
          {"indirect_clamp", c.render.indirectClamp},
          {"reweight_cells", c.render.reweightCells},
          {"tiled", c.render.tiled}}},
        {"output",
         {{"folder", c.output.folder}, {"pattern", c.output.pattern}, {"png", c.output.png}, {"exr", c.output.exr}}},
    };
}

void writeStats(const std::string& folder, const std::vector<FrameStats>& all) {
    std::string csv = statsCsvHeader(gpu::Renderer::passNames()) + "\n";
    std::string jsonl;
    for (const auto& s : all) {
        csv += statsCsvRow(s) + "\n";
        jsonl += statsJsonLine(s) + "\n";
    }
    writeFileAtomic(folder + "/stats.csv", csv);
    writeFileAtomic(folder + "/stats.jsonl", jsonl);
}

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

void renderOne(const Config& cfg) {
    // Everything that can be wrong with the input is found before any output exists.
    const Scene scene = loadScene(cfg.scenePath);
    validateConfigAgainstScene(scene, cfg);
    for (const auto& w : scene.warnings) std::fprintf(stderr, "vplpool: warning: %s: %s\n", cfg.scenePath.c_str(), w.c_str());

    const auto ctx = gpu::GlContext::create(cfg.render.backend);
    const auto& info = ctx->info();
    std::fprintf(stderr, "vplpool: back end %s (%s), GL_RENDERER %s\n", toString(info.backend), info.platform.c_str(),
                 info.glRenderer.c_str());
    gpu::Renderer renderer(scene, cfg.render, cfg.width, cfg.height);

    const std::string& folder = cfg.output.folder;
    ensureWritableFolder(folder);
    nlohmann::json run = {
        {"vplpool_version", VPLPOOL_VERSION},
        {"build_type", VPLPOOL_BUILD_TYPE},
        {"backend", toString(info.backend)},
        {"platform", info.platform},
        {"gl_renderer", info.glRenderer},
        {"gl_vendor", info.glVendor},
        {"gl_version", info.glVersion},
        {"resolved_config", configJson(cfg)},
        {"scene_triangles", scene.triangleCount()},
        {"status", "running"},
    };
    writeFileAtomic(folder + "/run.json", run.dump(2) + "\n");

    const bool tty = ::isatty(STDERR_FILENO);
    SequenceHooks hooks;
    hooks.renderFrame = [&](const FrameSetup& setup) {
        gpu::RenderedFrame img = renderer.render(setup);
        const std::string stem = folder + "/" + frameFileStem(cfg.output, setup.frame);
        if (cfg.output.png) writePng(stem + ".png", ImageRgba8{img.width, img.height, std::move(img.displayRgba8)});
        if (cfg.output.exr) writeExr(stem + ".exr", ImageRgbF{img.width, img.height, std::move(img.linearRgb)});
        FrameStats s;
        s.frameMs = img.frameMs;
        s.passMs = std::move(img.passMs);
        s.poolSize = img.poolSize;
        s.vplAdded = img.vplAdded;
        s.vplRemovedOccluded = img.vplRemovedOccluded;
        s.vplRemovedAged = img.vplRemovedAged;
        s.shadowMapsRendered = img.shadowMapsRendered;
        s.unpooledVpls = img.unpooledVpls;
        s.meanVplAge = img.meanVplAge;
        s.maxVplAge = img.maxVplAge;
        s.totalVplFlux = img.totalVplFlux;
        return s;
    };
    hooks.statsChanged = [&](const std::vector<FrameStats>& all) { writeStats(folder, all); };
    hooks.progress = [&](int done, int total, const FrameStats& s) { showProgress(done, total, s, tty); };
    const auto t0 = std::chrono::steady_clock::now();
    const auto stats = runSequence(scene, cfg, hooks);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    run["status"] = "complete";
    run["frames_written"] = stats.size();
    run["wall_seconds"] = seconds;
    writeFileAtomic(folder + "/run.json", run.dump(2) + "\n");
    std::fprintf(stderr, "vplpool: wrote %zu frames to %s (%.2f s, %.1f ms per frame)\n", stats.size(), folder.c_str(),
                 seconds, stats.empty() ? 0.0 : seconds * 1000.0 / double(stats.size()));
}

}  // namespace

int runRender(const RenderOptions& options) {
    std::vector<std::string> configs = options.configs;
    if (configs.empty()) configs.push_back("");
    if (configs.size() > 1 && !options.out.empty())
        throw InputError(SourceLoc{"--out"}, "--out names one folder; with several configs, set output.folder in each");
    // A batch keeps going past a failing config and reports every failure at the end.
    std::vector<std::string> failures;
    bool anyRuntimeFailure = false;
    for (const auto& path : configs) {
        try {
            renderOne(buildConfig(path, options));
        } catch (const InputError& e) {
            if (configs.size() == 1) throw;
            std::fprintf(stderr, "vplpool: error: %s\n", e.what());
            failures.push_back(e.what());
        } catch (const RuntimeFailure& e) {
            if (configs.size() == 1) throw;
            std::fprintf(stderr, "vplpool: failed: %s\n", e.what());
            failures.push_back(e.what());
            anyRuntimeFailure = true;
        }
    }
    if (failures.empty()) return 0;
    std::fprintf(stderr, "vplpool: %zu of %zu renders failed:\n", failures.size(), configs.size());
    for (const auto& f : failures) std::fprintf(stderr, "  %s\n", f.c_str());
    return anyRuntimeFailure ? 1 : 2;
}

}  // namespace vpl::cli
