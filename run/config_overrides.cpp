#include "run/config_overrides.h"

#include "io/formats/config_yaml.h"
#include "io/formats/environment_source.h"
#include "io/formats/scene_gen.h"
#include "pipeline/effect_choice.h"
#include "pipeline/render_limits.h"
#include "pipeline/sequence.h"
#include "pipeline/text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <utility>

namespace vpl {
extern const std::pair<std::string_view, std::string_view> kEmbeddedConfigs[];
extern const int kEmbeddedConfigsCount;
}  // namespace vpl

namespace vpl {

namespace fs = std::filesystem;

void parseResolutionSpec(const std::string& spec, int& width, int& height) {
    long w = -1, h = -1;
    const auto x = spec.find('x');
    if (x != std::string::npos && x > 0 && x + 1 < spec.size()) {
        char* end = nullptr;
        w = std::strtol(spec.c_str(), &end, 10);
        if (end != spec.c_str() + x) w = -1;
        h = std::strtol(spec.c_str() + x + 1, &end, 10);
        if (*end != '\0') h = -1;
    }
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
        throw InputError(SourceLoc{"--resolution"},
                         "expected WxH with 1 <= W, H <= 16384 (e.g. 640x480), got '" + spec + "'");
    width = int(w);
    height = int(h);
}

std::vector<std::string> allowedFoldersFromCommandLine(const std::vector<std::string>& folders) {
    std::vector<std::string> out;
    for (const auto& f : folders) {
        std::error_code ec;
        if (!fs::is_directory(f, ec))
            throw InputError(SourceLoc{"--allow-folder"}, "'" + f + "' is not a folder");
        out.push_back(fs::absolute(f).string());
    }
    return out;
}

std::string outputNameOfScene(const std::string& scenePath) {
    std::string name = fs::path(scenePath).stem().string();
    // A control character would hide in listings and messages.
    for (char& c : name)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '_';
    // "..glb" and "...glb" have the stems "." and "..": out/. and out/.. are not folders of their own.
    for (char& c : name) {
        if (c != '.') break;
        c = '_';
    }
    return name.empty() ? "_" : name;
}

Config embeddedDefaultConfig() {
    for (int i = 0; i < kEmbeddedConfigsCount; ++i) {
        if (kEmbeddedConfigs[i].first == "default.yaml") {
            // Paths in it resolve as if configs/default.yaml were read from the
            // current folder: its output lands in ./out/default.
            const auto base = fs::current_path() / "configs";
            return parseConfigText(std::string(kEmbeddedConfigs[i].second), "configs/default.yaml (embedded)",
                                   base.string());
        }
    }
    throw RuntimeFailure("this binary was built without configs/default.yaml");
}

namespace {

bool isSceneFile(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".gltf" || ext == ".glb";
}

}  // namespace

namespace {

// Paths and names from the command line go into run.json and the report: UTF-8 only,
// refused here (exit 2, naming the option) rather than after GL has started.
void refuseNonUtf8(const std::string& configPath, const ConfigOverrides& o) {
    const auto check = [](const std::string& text, const char* where) {
        if (!isUtf8(text))
            throw InputError(SourceLoc{where}, "'" + printableText(text) +
                                                   "' is not UTF-8 text; vplpool records paths in UTF-8 (rename "
                                                   "the file or folder)");
    };
    check(configPath, configPath.empty() ? "the config" : "the config's path");
    for (const auto& [text, where] :
         {std::pair{&o.scene, "--scene"}, std::pair{&o.out, "--out"}, std::pair{&o.ocioConfig, "--ocio"},
          std::pair{&o.ocioDisplay, "--display"}, std::pair{&o.ocioView, "--view"}, std::pair{&o.frames, "--frames"},
          std::pair{&o.resolution, "--resolution"}, std::pair{&o.mode, "--mode"}, std::pair{&o.backend, "--backend"}})
        check(*text, where);
    for (const auto& f : o.allowFolders) check(f, "--allow-folder");
    if (o.seed) check(*o.seed, "--seed");
    if (o.exposure) check(*o.exposure, "--exposure");
    if (o.toneMap) check(*o.toneMap, "--tonemap");
    if (o.background) check(*o.background, "--background");
    if (o.environment) check(*o.environment, "--environment");
    if (o.ground) check(*o.ground, "--ground");
    if (o.effects) check(*o.effects, "--effects");
}

// R,G,B: three finite numbers >= 0; false for anything else.
bool parseRgb(const std::string& text, glm::vec3& rgb) {
    std::size_t start = 0;
    for (int c = 0; c < 3; ++c) {
        const std::size_t end = c < 2 ? text.find(',', start) : text.size();
        if (end == std::string::npos) return false;
        const std::string part = text.substr(start, end - start);
        char* stop = nullptr;
        const float v = std::strtof(part.c_str(), &stop);
        if (part.empty() || stop != part.c_str() + part.size() || !std::isfinite(v) || v < 0.f) return false;
        rgb[c] = v;
        start = end + 1;
    }
    return true;
}

// --background transparent, environment, or R,G,B (linear radiance).
void applyBackground(const std::string& text, RenderSettings& render) {
    render.backgroundSet = true;
    render.backgroundWhere = SourceLoc{"--background"};
    render.transparentBackground = text == "transparent";
    render.environmentBackground = text == "environment";
    render.background = glm::vec3(0.f);
    if (render.transparentBackground || render.environmentBackground) return;
    if (!parseRgb(text, render.background))
        throw InputError(SourceLoc{"--background"}, "expected transparent, environment or R,G,B (three numbers >= 0, "
                                                    "linear radiance), got '" + text + "'");
}

// --environment FILE (an .exr or .hdr image), generated:sky, or R,G,B (uniform radiance):
// in place of the config's `environment:`, seen behind the scene unless a background was chosen.
void applyEnvironment(const std::string& text, Config& cfg) {
    const SourceLoc where{"--environment"};
    if (text.empty()) throw InputError(where, "must not be empty (an .exr or .hdr file, generated:sky or R,G,B)");
    EnvironmentSpec env;
    env.present = true;
    env.where = env.fileWhere = where;
    glm::vec3 rgb(0.f);
    if (text.rfind(kGeneratedPrefix, 0) == 0) {
        if (text != kGeneratedSky)
            throw InputError(where, "unknown generated environment '" + text + "'; known: " + kGeneratedSky);
        env.file = text;
    } else if (text.find(',') != std::string::npos && !fs::exists(text)) {
        if (!parseRgb(text, rgb))
            throw InputError(where, "expected a file, generated:sky or R,G,B (three numbers >= 0), got '" + text + "'");
        env.color = rgb;
    } else {
        env.file = fs::absolute(text).string();
    }
    cfg.environment = env;
    if (!cfg.render.backgroundSet) {
        cfg.render.environmentBackground = true;
        cfg.render.transparentBackground = false;
        cfg.render.background = glm::vec3(0.f);
    }
}

}  // namespace

Config configFromCommandLine(const std::string& configPath, const ConfigOverrides& o) {
    refuseNonUtf8(configPath, o);
    // A scene in place of a config: rendered as with --scene alone.
    if (isSceneFile(configPath)) {
        if (!o.scene.empty())
            throw InputError(SourceLoc{"--scene"}, "'" + configPath + "' is a scene already: give scenes either as "
                                                   "arguments or with --scene, not both");
        ConfigOverrides withScene = o;
        withScene.scene = configPath;
        Config cfg = configFromCommandLine("", withScene);
        cfg.sceneWhere = SourceLoc{configPath};
        if (o.out.empty()) cfg.output.folderWhere = SourceLoc{configPath};
        return cfg;
    }
    Config cfg;
    if (!configPath.empty()) cfg = loadConfigFile(configPath);
    else if (o.scene.empty()) cfg = embeddedDefaultConfig();
    else {
        cfg.output.folder = (fs::current_path() / "out" / outputNameOfScene(o.scene)).string();
        cfg.output.folderWhere = SourceLoc{"--scene"};
        // A scan alone has no exposure chosen for it: meter it (docs/config.md).
        cfg.render.exposureAuto = true;
    }
    applyOverrides(cfg, o, configPath);
    return cfg;
}

void applyOverrides(Config& cfg, const ConfigOverrides& o, const std::string& configPath) {
    if (!o.scene.empty()) {
        const bool generated = o.scene.rfind("generated:", 0) == 0;
        cfg.scenePath = generated ? o.scene : fs::absolute(o.scene).string();
        cfg.sceneWhere = SourceLoc{"--scene"};
    }
    if (o.turntable) {
        if (*o.turntable < 1 || *o.turntable > 100000)
            throw InputError(SourceLoc{"--turntable"}, "expected 1..100000 frames per revolution");
        // The config's turntable keys (start, axis, pivot) stay; the range becomes one revolution.
        cfg.frames.start = 0;
        cfg.frames.origin = -1;
        cfg.frames.end = *o.turntable - 1;
        cfg.turntable.enabled = true;
        cfg.turntable.startFrame = 0;
        cfg.turntable.periodFrames = *o.turntable;
        if (cfg.turntable.where.file.empty()) cfg.turntable.where = SourceLoc{"--turntable"};
    }
    if (!o.frames.empty()) cfg.frames = selectFrames(cfg.frames, o.frames);
    if (o.sequenceStart) cfg.frames.origin = *o.sequenceStart;
    if (!o.resolution.empty()) {
        parseResolutionSpec(o.resolution, cfg.width, cfg.height);
        cfg.resolutionWhere = SourceLoc{"--resolution"};
    }
    if (!o.mode.empty() && !parseRenderMode(o.mode, cfg.render.mode))
        throw InputError(SourceLoc{"--mode"}, "unknown mode '" + o.mode + "' (direct, rsm, pooled, allsm)");
    if (!o.backend.empty() && !parseBackend(o.backend, cfg.render.backend))
        throw InputError(SourceLoc{"--backend"}, "unknown back end '" + o.backend + "' (auto, egl, osmesa)");
    if (!o.out.empty()) {
        cfg.output.folder = fs::absolute(o.out).string();
        cfg.output.folderWhere = SourceLoc{"--out"};
    }
    if (cfg.output.folderWhere.file.empty())
        cfg.output.folderWhere = SourceLoc{configPath.empty() ? "(default config)" : configPath};
    if (o.seed && !parseSeed(*o.seed, cfg.render.seed))
        throw InputError(SourceLoc{"--seed"}, std::string("expected an integer ") + kSeedRange +
                                                  ", the range of the config's render.seed, got '" + *o.seed + "'");
    if (o.vpls) {
        // The config's share of unpooled VPLs carries over to the new count, leaving the pool room.
        const double unpooledShare = double(cfg.render.unpooledVpls) / cfg.render.vplCount;
        const int n = std::clamp(*o.vpls, kMinVpls, kMaxVpls);  // out of range: refused below, as --vpls
        cfg.render.unpooledVpls = std::clamp(int(unpooledShare * n + 0.5), 0, n - 1);
        cfg.render.unpooledVplsSet = false;
        cfg.render.vplCount = *o.vpls;
        cfg.render.vplCountWhere = SourceLoc{"--vpls"};
    }
    if (o.interleave) {
        if (*o.interleave < 1 || *o.interleave > kMaxInterleave)
            throw InputError(SourceLoc{"--interleave"}, "must be in 1.." + std::to_string(kMaxInterleave) + ", got " +
                                                            std::to_string(*o.interleave));
        cfg.render.interleave = *o.interleave;
    }
    if (o.nearFieldRays) {
        if (*o.nearFieldRays < 0 || *o.nearFieldRays > kMaxNearFieldRays)
            throw InputError(SourceLoc{"--near-field-rays"}, "must be in 0.." + std::to_string(kMaxNearFieldRays) +
                                                                 ", got " + std::to_string(*o.nearFieldRays));
        cfg.render.nearFieldRays = *o.nearFieldRays;
    }
    // The config's rules again, over the overrides: --mode pooled may need a pool
    // that the config's counts leave no room for.
    checkVplCounts(cfg.render);
    // Pooled mode steps its pool from the sequence's first frame: that span is what a run goes through.
    if (framesCarryState(cfg.render.mode) && cfg.frames.carriedSpanCount() > kMaxFramesPerRun)
        throw InputError(SourceLoc{o.frames.empty() ? configPath : "--frames"},
                         std::string(toString(cfg.render.mode)) + " mode steps its VPL pool through frames " +
                             std::to_string(cfg.frames.sequenceStart()) + "-" + std::to_string(cfg.frames.end) +
                             " (from the sequence's first frame), more than the " + std::to_string(kMaxFramesPerRun) +
                             " a run renders at most");
    if (o.exr) cfg.output.exr = true;
    if (o.exposure) {
        char* end = nullptr;
        const double ev = std::strtod(o.exposure->c_str(), &end);
        if (*o.exposure == "auto") {
            cfg.render.exposureAuto = true;
        } else if (!o.exposure->empty() && *end == '\0' && std::isfinite(ev) && ev >= -64.0 && ev <= 64.0) {
            cfg.render.exposureAuto = false;
            cfg.render.exposureEv = float(ev);
        } else {
            throw InputError(SourceLoc{"--exposure"}, "expected auto or an EV in [-64, 64], got '" + *o.exposure + "'");
        }
    }
    if (!o.ocioConfig.empty() || !o.ocioDisplay.empty() || !o.ocioView.empty()) {
        if (o.ocioConfig.empty() || o.ocioDisplay.empty() || o.ocioView.empty())
            throw InputError(SourceLoc{o.ocioConfig.empty() ? "--ocio" : o.ocioDisplay.empty() ? "--display" : "--view"},
                             "--ocio CONFIG needs --display D and --view V, all three together");
        cfg.render.ocio = {fs::absolute(o.ocioConfig).string(), o.ocioDisplay, o.ocioView,
                           SourceLoc{"--ocio"}, SourceLoc{"--display"}, SourceLoc{"--view"}};
    }
    if (o.toneMap && !parseToneMap(*o.toneMap, cfg.render.toneMap))
        throw InputError(SourceLoc{"--tonemap"},
                         "unknown tone map '" + *o.toneMap + "' (aces, reinhard, clamp, pbr_neutral)");
    if (o.background) applyBackground(*o.background, cfg.render);
    if (o.environment) applyEnvironment(*o.environment, cfg);
    if (o.ground) {
        // In place of the config's `ground:`, at the bounds' bottom and of its default radius.
        const SourceLoc where{"--ground"};
        if (*o.ground != "visible" && *o.ground != "shadow_catcher" && *o.ground != "none")
            throw InputError(where, "expected visible, shadow_catcher or none, got '" + *o.ground + "'");
        cfg.ground = GroundSpec{};
        cfg.ground.present = *o.ground != "none";
        cfg.ground.shadowCatcher = *o.ground == "shadow_catcher";
        cfg.ground.where = where;
    }
    if (cfg.render.environmentBackground && !cfg.environment.present)
        throw InputError(cfg.render.backgroundWhere, "background environment needs an environment "
                                                     "(the config's `environment:` or --environment)");
    if (o.noReuse) cfg.render.reuse = false;
    if (o.animation) {
        if (o.animation->empty())
            throw InputError(SourceLoc{"--animation"}, "must not be empty (all, an animation's index or its name)");
        cfg.animation = AnimationChoice{*o.animation, SourceLoc{"--animation"}};
    }
    if (o.effects) {
        std::string error;
        if (!parseEffectsSpec(*o.effects, cfg.effects, error)) throw InputError(SourceLoc{"--effects"}, error);
        cfg.effects.where = SourceLoc{"--effects"};
    }
    cfg.sceneAllowFolders = allowedFoldersFromCommandLine(o.allowFolders);
    if (cfg.scenePath.empty())
        throw InputError(SourceLoc{configPath.empty() ? "--scene" : configPath},
                         "no scene given (set `scene:` or --scene)");
}

}  // namespace vpl
