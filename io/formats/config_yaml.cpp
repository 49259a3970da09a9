#include "io/formats/config_yaml.h"

#include "io/formats/config_environment.h"
#include "io/formats/config_ground.h"
#include "io/formats/config_volumes.h"
#include "io/formats/scene_gen.h"
#include "io/formats/yaml_reader.h"
#include "io/sys/regular_file.h"
#include "pipeline/effect_choice.h"
#include "pipeline/render_limits.h"
#include "pipeline/sequence.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>

namespace vpl {
namespace {

namespace fs = std::filesystem;
using yaml::describe;
using yaml::Fields;
using yaml::lower;
using yaml::Val;

constexpr float kDegToRad = 0.017453292519943295f;
constexpr int kMaxResolution = 16384;
// Frames per second: from one frame per ~2.8 hours (time-lapse of a sun path) to 1e6.
constexpr double kMinFps = 1e-4, kMaxFps = 1e6;

class Parser : public yaml::Reader {
public:
    Parser(std::string file, std::string baseDir) : Reader(std::move(file)), baseDir_(std::move(baseDir)) {}

    Config parse(const std::string& text);

private:
    std::string baseDir_;

    // Relative to the config's folder; "generated:NAME" as it is.
    std::string resolvePath(const std::string& p) const;

    void parseCamera(const Val& v, CameraSpec& cam) const;
    LightSpec parseLight(const Val& v, std::size_t index) const;
    Interpolation pathInterpolation(const Fields& path) const;
    // A path's `keys`: a non-empty list sorted by time, each key setting at
    // least one of properties; perKey(time, the key's fields) for each.
    void forEachKey(const Val& v, const Fields& path, const std::vector<const char*>& properties,
                    const std::function<void(float, const Fields&)>& perKey) const;
    void parsePath(const Val& v, LightSpec& spec) const;
    void parseCameraPath(const Val& v, CameraSpec& cam) const;
    void parseFrames(const Val& v, FrameRange& frames) const;
    void parseTurntable(const Val& v, const FrameRange& frames, TurntableSpec& turntable) const;
    void parseResolution(const Val& v, Config& config) const;
    void parseRender(const Val& v, RenderSettings& render) const;
    void parseOutput(const Val& v, OutputSettings& output) const;
    void parseSweep(const Val& v, SweepSpec& sweep) const;
    void parseEffects(const Val& v, EffectsSettings& effects) const;
    void parseEffectsProbe(const Val& v, EffectsSettings& effects) const;
    // A pattern with Blender/Nuke's `#` padding or `{frame}` / `{frame:0N}`,
    // as the printf form frame names are made from (`%` then literal: `%%`);
    // a printf pattern as it is.
    std::string printfPattern(const Val& v, const std::string& pattern) const;
    void checkPattern(const Val& v, const std::string& pattern) const;
};

void Parser::parseSweep(const Val& v, SweepSpec& sweep) const {
    Fields f = fields(v, {"modes", "vpls", "unpooled_vpls", "pool_min_removed", "pool_max_added",
                          "vpl_shadow_map_size", "rsm_size", "indirect_clamp", "tiled", "interleave",
                          "near_field_rays", "environment_lights", "reference_spp", "reference_bounces"});
    auto ints = [&](const char* key, long long lo, long long hi, std::vector<int>& out) {
        if (const Val* p = f.get(key)) out = listOf<int>(*p, [&](const Val& e) { return intIn(e, lo, hi); });
    };
    if (const Val* p = f.get("modes"))
        sweep.modes = listOf<RenderMode>(*p, [&](const Val& e) {
            RenderMode m;
            const std::string s = string(e);
            if (!parseRenderMode(s, m)) fail(e, "unknown mode '" + s + "'; expected direct | rsm | pooled | allsm");
            return m;
        });
    ints("vpls", kMinVpls, kMaxVpls, sweep.vpls);
    ints("unpooled_vpls", 0, 4096, sweep.unpooledVpls);
    ints("pool_min_removed", 0, 4096, sweep.poolMinRemoved);
    ints("pool_max_added", 1, 4096, sweep.poolMaxAdded);
    ints("vpl_shadow_map_size", 4, 1024, sweep.vplShadowMapSize);
    ints("rsm_size", 8, 2048, sweep.rsmSize);
    if (const Val* p = f.get("indirect_clamp"))
        sweep.indirectClamp = listOf<float>(*p, [&](const Val& e) { return floatIn(e, 0.0, 1.0); });
    if (const Val* p = f.get("tiled")) sweep.tiled = listOf<bool>(*p, [&](const Val& e) { return boolean(e); });
    ints("interleave", 1, kMaxInterleave, sweep.interleave);
    ints("near_field_rays", 0, kMaxNearFieldRays, sweep.nearFieldRays);
    ints("environment_lights", 1, kMaxEnvironmentLights, sweep.environmentLights);
    if (const Val* p = f.get("reference_spp")) sweep.referenceSpp = intIn(*p, 1, 1 << 20);
    if (const Val* p = f.get("reference_bounces")) sweep.referenceBounces = intIn(*p, 0, 64);
}

void Parser::parseEffects(const Val& v, EffectsSettings& effects) const {
    effects.where = v.where;
    if (v.node.IsSequence()) {
        effects.choice = EffectsSettings::Choice::List;
        effects.listIndirect = effects.listVolumes = false;
        for (std::size_t i = 0; i < v.node.size(); ++i) {
            const Val e = element(v, i);
            const std::string name = string(e);
            SwitchableEffect which;
            if (!parseSwitchableEffect(name, which))
                fail(e, "unknown effect '" + name + "'; the effects a list can name: " + kSwitchableEffectNames);
            (which == SwitchableEffect::Indirect ? effects.listIndirect : effects.listVolumes) = true;
        }
        return;
    }
    const std::string s = scalar(v, "auto, all or a list of effects");
    if (s == "all") effects.choice = EffectsSettings::Choice::All;
    else if (s == "auto") effects.choice = EffectsSettings::Choice::Auto;
    else
        fail(v, "expected auto, all or a list of effects to run ([" + std::string(kSwitchableEffectNames) + "]), got " +
                    describe(v.node));
}

void Parser::parseEffectsProbe(const Val& v, EffectsSettings& effects) const {
    Fields f = fields(v, {"size", "max_mean_de00", "max_p95_de00"});
    // 8 px is the smallest frame with a 95th percentile of more than a handful of pixels.
    if (const Val* p = f.get("size")) effects.probeSize = intIn(*p, 8, 1024);
    if (const Val* p = f.get("max_mean_de00")) effects.maxMeanDe00 = floatIn(*p, 0.0, 100.0);
    if (const Val* p = f.get("max_p95_de00")) effects.maxP95De00 = floatIn(*p, 0.0, 100.0);
}

std::string Parser::resolvePath(const std::string& p) const {
    if (p.rfind(kGeneratedPrefix, 0) == 0) return p;
    fs::path path(p);
    if (path.is_absolute() || baseDir_.empty()) return path.lexically_normal().string();
    return (fs::path(baseDir_) / path).lexically_normal().string();
}

void Parser::parseCamera(const Val& v, CameraSpec& cam) const {
    Fields f = fields(v, {"gltf", "position", "target", "up", "fov_deg", "near", "far", "path"});
    cam.where = f.where;
    if (const Val* g = f.get("gltf")) {
        for (const char* k : {"position", "target", "up", "fov_deg", "path"})
            if (f.has(k))
                fail(f.keyLoc(k), "camera." + std::string(k) + " cannot be combined with camera.gltf "
                                  "(a glTF camera keeps its own pose and field of view)");
        cam.kind = CameraSpec::Kind::Gltf;
        cam.gltfName = string(*g);
        cam.where = g->where;
    } else if (f.has("position") || f.has("target") || f.has("path")) {
        cam.kind = CameraSpec::Kind::LookAt;
        if (const Val* p = f.get("path")) parseCameraPath(*p, cam);
        // Each of position and target is static, keyed in the path, or both (the keys win).
        const char* keyed = f.has("path") ? " (static or keyed in camera.path)" : "";
        if (!f.has("position") && cam.path.position.empty())
            fail(f.where, std::string("camera: a look-at camera needs position as well as target") + keyed);
        if (!f.has("target") && cam.path.target.empty())
            fail(f.where, std::string("camera: a look-at camera needs target as well as position") + keyed);
        if (const Val* p = f.get("position")) cam.position = position(*p);
        if (const Val* p = f.get("target")) cam.target = position(*p);
        const bool staticPose = cam.path.position.empty() && cam.path.target.empty();
        if (staticPose && glm::length(cam.target - cam.position) < 1e-6f)
            fail(*f.get("target"), "must differ from camera.position");
        if (const Val* up = f.get("up")) {
            cam.up = nonZeroVec3(*up);
            const glm::vec3 forward = staticPose ? glm::normalize(cam.target - cam.position) : glm::vec3(0.f);
            if (staticPose && glm::length(glm::cross(forward, glm::normalize(cam.up))) < 1e-4f)
                fail(*up, "must not be parallel to the view direction (target - position)");
        }
        // A keyed pose is checked at every frame of the range, before rendering.
        cam.upGiven = f.has("up") || !cam.path.up.empty();
        if (const Val* fov = f.get("fov_deg")) cam.yfovRad = floatIn(*fov, 0.0, 179.0, true) * kDegToRad;
    } else {
        for (const char* k : {"up", "fov_deg"})
            if (f.has(k))
                fail(f.keyLoc(k), "camera." + std::string(k) + " needs camera.position and camera.target "
                                  "(the automatic camera chooses its own)");
        cam.kind = CameraSpec::Kind::Auto;
    }
    if (const Val* n = f.get("near")) cam.znear = floatIn(*n, 0.0, 1e30, true);
    if (const Val* n = f.get("far")) {
        cam.zfar = floatIn(*n, 0.0, 1e30, true);
        if (cam.znear && *cam.zfar <= *cam.znear) fail(*n, "must be greater than camera.near");
    }
}

Interpolation Parser::pathInterpolation(const Fields& f) const {
    const Val* i = f.get("interpolation");
    if (!i) return Interpolation::Linear;
    const std::string s = string(*i);
    if (s == "step") return Interpolation::Step;
    if (s == "linear") return Interpolation::Linear;
    if (s == "catmull_rom") return Interpolation::CatmullRom;
    fail(*i, "unknown interpolation '" + s + "'; expected step | linear | catmull_rom");
}

void Parser::forEachKey(const Val& v, const Fields& f, const std::vector<const char*>& properties,
                        const std::function<void(float, const Fields&)>& perKey) const {
    const Val* keysVal = f.get("keys");
    if (!keysVal) fail(f.where, v.path + ": needs keys (a list of {time: seconds, property: value})");
    if (!keysVal->node.IsSequence() || keysVal->node.size() == 0)
        fail(*keysVal, "expected a non-empty list of keys, got " + describe(keysVal->node));
    std::vector<const char*> allowed = {"time"};
    allowed.insert(allowed.end(), properties.begin(), properties.end());
    std::string give;  // "a, b or c"
    for (std::size_t i = 0; i < properties.size(); ++i)
        give += std::string(i == 0 ? "" : i + 1 == properties.size() ? " or " : ", ") + properties[i];
    float previousTime = -std::numeric_limits<float>::infinity();
    for (std::size_t k = 0; k < keysVal->node.size(); ++k) {
        Val keyVal = element(*keysVal, k);
        Fields kf = fields(keyVal, allowed);
        const Val* timeVal = kf.get("time");
        if (!timeVal) fail(kf.where, keyVal.path + ": needs time (seconds)");
        float t = finiteFloat(*timeVal);
        if (t < previousTime) {
            std::ostringstream msg;
            msg << "keys must be sorted by time: " << t << " comes after " << previousTime;
            fail(*timeVal, msg.str());
        }
        previousTime = t;
        if (kf.entries.size() < 2) fail(kf.where, keyVal.path + ": sets no property; give " + give);
        perKey(t, kf);
    }
}

void Parser::parsePath(const Val& v, LightSpec& spec) const {
    Fields f = fields(v, {"interpolation", "keys"});
    const Interpolation interp = pathInterpolation(f);
    LightPath& path = spec.path;
    for (auto* t : {&path.position, &path.target, &path.direction, &path.color})
        t->interpolation = interp;
    path.intensity.interpolation = interp;

    // The first key setting target or direction, copied: each key's Fields
    // (which its Vals live in) is gone by the next key.
    std::optional<Val> firstAim;
    std::string firstAimKind;
    forEachKey(v, f, {"position", "target", "direction", "color", "intensity"}, [&](float t, const Fields& kf) {
        if (kf.has("target") && kf.has("direction"))
            fail(*kf.get("direction"), "cannot be combined with target in the same key");
        for (const char* aim : {"target", "direction"}) {
            const Val* a = kf.get(aim);
            if (!a) continue;
            if (!firstAim) {
                firstAim = *a;
                firstAimKind = aim;
            } else if (firstAimKind != aim) {
                fail(*a, "a path aims with either target or direction in every key; " + firstAim->path +
                             " (line " + std::to_string(firstAim->where.line) + ") uses " + firstAimKind);
            }
        }
        if (const Val* p = kf.get("position")) {
            path.position.timesSec.push_back(t);
            path.position.values.push_back(position(*p));
        }
        if (const Val* p = kf.get("target")) {
            glm::vec3 target = position(*p);
            if (kf.has("position") && glm::length(target - path.position.values.back()) < 1e-6f)
                fail(*p, "must differ from this key's position");
            path.target.timesSec.push_back(t);
            path.target.values.push_back(target);
        }
        if (const Val* p = kf.get("direction")) {
            path.direction.timesSec.push_back(t);
            path.direction.values.push_back(nonZeroVec3(*p));
        }
        if (const Val* p = kf.get("color")) {
            path.color.timesSec.push_back(t);
            path.color.values.push_back(nonNegativeVec3(*p));
        }
        if (const Val* p = kf.get("intensity")) {
            path.intensity.timesSec.push_back(t);
            path.intensity.values.push_back(floatIn(*p, 0.0, 1e30));
        }
    });
}

void Parser::parseCameraPath(const Val& v, CameraSpec& cam) const {
    Fields f = fields(v, {"interpolation", "keys"});
    const Interpolation interp = pathInterpolation(f);
    CameraPath& path = cam.path;
    path.where = v.where;
    for (auto* t : {&path.position, &path.target, &path.up}) t->interpolation = interp;
    path.yfovRad.interpolation = interp;
    forEachKey(v, f, {"position", "target", "up", "fov_deg"}, [&](float t, const Fields& kf) {
        if (const Val* p = kf.get("position")) {
            path.position.timesSec.push_back(t);
            path.position.values.push_back(position(*p));
        }
        if (const Val* p = kf.get("target")) {
            const glm::vec3 target = position(*p);
            if (kf.has("position") && glm::length(target - path.position.values.back()) < 1e-6f)
                fail(*p, "must differ from this key's position");
            path.target.timesSec.push_back(t);
            path.target.values.push_back(target);
        }
        if (const Val* p = kf.get("up")) {
            path.up.timesSec.push_back(t);
            path.up.values.push_back(nonZeroVec3(*p));
        }
        if (const Val* p = kf.get("fov_deg")) {
            path.yfovRad.timesSec.push_back(t);
            path.yfovRad.values.push_back(floatIn(*p, 0.0, 179.0, true) * kDegToRad);
        }
    });
}

LightSpec Parser::parseLight(const Val& v, std::size_t index) const {
    Fields f = fields(v, {"gltf", "name", "type", "position", "target", "direction", "color", "intensity", "range",
                          "inner_cone_deg", "outer_cone_deg", "path"});
    LightSpec spec;
    spec.where = f.where;
    if (const Val* g = f.get("gltf")) {
        if (f.has("name"))
            fail(f.keyLoc("name"), v.path + ": use either gltf (override the glTF light of that name) or name "
                                            "(add a new light), not both");
        spec.overridesGltf = true;
        spec.name = string(*g);
        spec.where = g->where;
    } else {
        spec.name = f.has("name") ? string(*f.get("name")) : "light" + std::to_string(index);
        if (!f.has("type"))
            fail(f.where, v.path + ": a new light needs type: spot | point | directional "
                                   "(or gltf: NAME to override a glTF light)");
    }
    if (const Val* t = f.get("type")) {
        std::string s = string(*t);
        if (s == "spot") spec.type = LightType::Spot;
        else if (s == "point") spec.type = LightType::Point;
        else if (s == "directional") spec.type = LightType::Directional;
        else fail(*t, "unknown light type '" + s + "'; expected spot | point | directional");
    }
    if (f.has("target") && f.has("direction")) {
        std::string later;  // whichever of the two comes second in the file
        for (const auto& e : f.entries)
            if (e.first == "target" || e.first == "direction") later = e.first;
        fail(*f.get(later), "cannot be combined with " + std::string(later == "target" ? "direction" : "target") +
                                " (give one way of aiming the light)");
    }
    if (const Val* p = f.get("position")) spec.position = position(*p);
    if (const Val* p = f.get("target")) {
        spec.target = position(*p);
        if (spec.position && glm::length(*spec.target - *spec.position) < 1e-6f)
            fail(*p, "must differ from the light's position");
    }
    if (const Val* p = f.get("direction")) spec.direction = nonZeroVec3(*p);
    if (const Val* p = f.get("color")) spec.color = nonNegativeVec3(*p);
    if (const Val* p = f.get("intensity")) spec.intensity = floatIn(*p, 0.0, 1e30);
    if (const Val* p = f.get("range")) spec.range = floatIn(*p, 0.0, 1e30);

    const Val* inner = f.get("inner_cone_deg");
    const Val* outer = f.get("outer_cone_deg");
    if (spec.type && *spec.type != LightType::Spot && (inner || outer))
        fail(inner ? *inner : *outer, "only spot lights have cones");
    if (inner) spec.innerConeRad = floatIn(*inner, 0.0, 90.0) * kDegToRad;
    if (outer) spec.outerConeRad = floatIn(*outer, 0.0, 90.0, true) * kDegToRad;
    if (inner && !spec.overridesGltf) {
        // A new spot's unset outer cone is the glTF default (45 degrees); overrides are checked against the scene.
        float outerRad = spec.outerConeRad ? *spec.outerConeRad : Light{}.outerConeRad;
        if (*spec.innerConeRad > outerRad + 1e-7f)
            fail(*inner, "must not exceed outer_cone_deg (" + std::to_string(int(std::lround(outerRad / kDegToRad))) +
                             (outer ? ")" : ", the default)"));
    } else if (inner && outer && *spec.innerConeRad > *spec.outerConeRad + 1e-7f) {
        fail(*inner, "must not exceed outer_cone_deg");
    }
    if (const Val* p = f.get("path")) parsePath(*p, spec);
    return spec;
}

void Parser::parseFrames(const Val& v, FrameRange& frames) const {
    // A selection in --frames' syntax (docs/cli.md#frame-selections), its
    // errors placed at the config's value rather than at "--frames".
    const auto select = [&](const Val& at, const std::string& spec) {
        try {
            const float fps = frames.fps;
            frames = selectFrames(FrameRange{}, spec);
            frames.fps = fps;
            frames.origin = -1;  // the config's selection is the sequence; --frames picks from it
        } catch (const InputError& e) {
            fail(at, e.message());
        }
    };
    if (v.node.IsScalar()) {
        const std::string text = v.node.Scalar();
        if (text.find_first_of(",-:") != std::string::npos) {
            select(v, text);  // frames: 0-99:5 or frames: 1,5,10-20
            return;
        }
        int count = intIn(v, 1, kMaxFramesPerRun);
        frames.start = 0;
        frames.end = count - 1;
        return;
    }
    if (!v.node.IsMap()) fail(v, "expected a frame count, a selection such as 0-99:5 or {start, end, step, fps}, got " + describe(v.node));
    Fields f = fields(v, {"start", "end", "step", "pick", "fps"});
    if (const Val* fps = f.get("fps")) frames.fps = floatIn(*fps, kMinFps, kMaxFps);
    if (const Val* pick = f.get("pick")) {
        for (const char* key : {"start", "end", "step"})
            if (const Val* other = f.get(key))
                fail(*other, std::string("cannot be given with frames.pick, which lists the frames itself"));
        if (!pick->node.IsScalar()) fail(*pick, "expected a frame list such as \"1,5,10-20\", got " + describe(pick->node));
        const std::string list = pick->node.Scalar();
        // One frame alone is that frame here (a bare number at the top level is a count).
        select(*pick, list.find_first_of(",-:") == std::string::npos ? list + "-" + list : list);
        return;
    }
    if (const Val* s = f.get("start")) frames.start = intIn(*s, 0, 100000000);
    frames.end = frames.start;
    if (const Val* e = f.get("end")) {
        frames.end = intIn(*e, 0, 100000000);
        if (frames.end < frames.start)
            fail(*e, "must not be before frames.start (" + std::to_string(frames.start) + "), got " +
                         std::to_string(frames.end));
        if (frames.spanCount() > kMaxFramesPerRun)
            fail(*e, "makes " + std::to_string(frames.spanCount()) + " frames; a run renders at most " +
                         std::to_string(kMaxFramesPerRun));
    }
    if (const Val* step = f.get("step")) {
        const int by = intIn(*step, 1, 100000000);
        if (by > 1) {
            if (!f.get("end")) fail(*step, "needs frames.end: a step picks from start to end");
            // The frames start, start + step, ... up to end, as --frames start-end:step picks them.
            select(*step, std::to_string(frames.start) + "-" + std::to_string(frames.end) + ":" + std::to_string(by));
        }
    }
}

void Parser::parseResolution(const Val& v, Config& config) const {
    config.resolutionWhere = SourceLoc{v.where.file, v.where.line, v.where.column, v.path};
    if (v.node.IsScalar()) {
        config.width = config.height = intIn(v, 1, kMaxResolution);
        return;
    }
    if (!v.node.IsSequence() || v.node.size() != 2)
        fail(v, "expected [width, height] (2 integers), got " + describe(v.node));
    config.width = intIn(element(v, 0), 1, kMaxResolution);
    config.height = intIn(element(v, 1), 1, kMaxResolution);
}

void Parser::parseRender(const Val& v, RenderSettings& render) const {
    Fields f = fields(v, {"mode", "backend", "exposure_ev", "tonemap", "shadow_map_size", "shadow_filter_radius",
                          "background", "seed", "vpls", "unpooled_vpls", "pool_min_removed", "pool_max_added",
                          "rsm_size", "vpl_shadow_map_size", "indirect_clamp", "reweight_cells", "tiled", "interleave",
                          "near_field_rays", "environment_lights", "ocio", "reuse"});
    if (const Val* p = f.get("mode")) {
        std::string s = string(*p);
        if (!parseRenderMode(s, render.mode))
            fail(*p, "unknown mode '" + s + "'; expected direct | rsm | pooled | allsm");
    }
    if (const Val* p = f.get("backend")) {
        std::string s = string(*p);
        if (!parseBackend(s, render.backend)) fail(*p, "unknown backend '" + s + "'; expected auto | egl | osmesa");
    }
    if (const Val* p = f.get("exposure_ev")) {
        render.exposureAuto = p->node.IsScalar() && p->node.Tag() != "!" && p->node.Scalar() == "auto";
        if (!render.exposureAuto) {
            double ev = 0;
            if (p->node.IsScalar() && !YAML::convert<double>::decode(p->node, ev))
                fail(*p, "expected a number or auto, got " + describe(p->node));
            render.exposureEv = floatIn(*p, -64.0, 64.0);
        }
    }
    if (const Val* p = f.get("ocio")) {
        const Fields o = fields(*p, {"config", "display", "view"});
        const char* keys[] = {"config", "display", "view"};
        for (const char* k : keys)
            if (!o.get(k)) fail(*p, std::string("render.ocio needs `") + k + "` (config, display and view)");
        render.ocio.config = resolvePath(string(*o.get("config")));
        render.ocio.configWhere = o.get("config")->where;
        render.ocio.display = string(*o.get("display"));
        render.ocio.displayWhere = o.get("display")->where;
        render.ocio.view = string(*o.get("view"));
        render.ocio.viewWhere = o.get("view")->where;
    }
    if (const Val* p = f.get("tonemap")) {
        std::string s = string(*p);
        if (!parseToneMap(s, render.toneMap)) fail(*p, "unknown tonemap '" + s + "'; expected aces | reinhard | clamp | pbr_neutral");
    }
    if (const Val* p = f.get("shadow_map_size")) render.shadowMapSize = intIn(*p, 16, 8192);
    if (const Val* p = f.get("shadow_filter_radius")) render.shadowFilterRadius = floatIn(*p, 0.0, 64.0);
    if (const Val* p = f.get("background")) {
        render.backgroundSet = true;
        render.backgroundWhere = p->where;
        const std::string word = p->node.IsScalar() ? p->node.Scalar() : "";
        render.transparentBackground = word == "transparent";
        render.environmentBackground = word == "environment";
        if (render.transparentBackground || render.environmentBackground) render.background = glm::vec3(0.f);
        else if (p->node.IsScalar())
            fail(*p, "expected transparent, environment or [r, g, b] (linear radiance), got '" + word + "'");
        else render.background = nonNegativeVec3(*p);
    }
    if (const Val* p = f.get("environment_lights"))
        render.environmentLights = intIn(*p, 1, kMaxEnvironmentLights);
    if (const Val* p = f.get("vpls")) {
        render.vplCount = intIn(*p, kMinVpls, kMaxVpls);
        render.vplCountWhere = SourceLoc{p->where.file, p->where.line, p->where.column, p->path};
    }
    if (const Val* p = f.get("unpooled_vpls")) {
        render.unpooledVpls = intIn(*p, 0, kMaxUnpooledVpls);
        render.unpooledVplsWhere = SourceLoc{p->where.file, p->where.line, p->where.column, p->path};
        render.unpooledVplsSet = true;
    }
    if (const Val* p = f.get("pool_min_removed")) render.poolMinRemoved = intIn(*p, 0, 4096);
    if (const Val* p = f.get("pool_max_added")) render.poolMaxAdded = intIn(*p, 1, 4096);
    if (const Val* p = f.get("rsm_size")) render.rsmSize = intIn(*p, 8, 2048);
    if (const Val* p = f.get("vpl_shadow_map_size")) render.vplShadowMapSize = intIn(*p, 4, 1024);
    if (const Val* p = f.get("indirect_clamp")) render.indirectClamp = floatIn(*p, 0.0, 1.0);
    if (const Val* p = f.get("reweight_cells")) render.reweightCells = intIn(*p, 1, 256);
    if (const Val* p = f.get("tiled")) render.tiled = boolean(*p);
    if (const Val* p = f.get("interleave")) render.interleave = intIn(*p, 1, kMaxInterleave);
    if (const Val* p = f.get("near_field_rays")) render.nearFieldRays = intIn(*p, 0, kMaxNearFieldRays);
    if (const Val* p = f.get("reuse")) render.reuse = boolean(*p);
    checkVplCounts(render);
    if (const Val* p = f.get("seed")) {
        std::string s = scalar(*p, "a non-negative integer");
        const char* begin = s.c_str();
        char* end = nullptr;
        errno = 0;
        unsigned long long n = std::strtoull(begin, &end, 10);
        if (p->node.Tag() == "!" || end == begin || *end != '\0' || s.find('-') != std::string::npos ||
            std::isspace(static_cast<unsigned char>(s[0])))
            fail(*p, "expected a non-negative integer, got " + describe(p->node));
        if (errno == ERANGE) fail(*p, "is out of range: " + s);
        render.seed = n;
    }
}

std::string Parser::printfPattern(const Val& v, const std::string& pattern) const {
    const bool hashes = pattern.find('#') != std::string::npos, braces = pattern.find("{frame") != std::string::npos;
    if (!hashes && !braces) return pattern;
    if (hashes && braces) fail(v, "uses both # and {frame}; give the frame number once, got \"" + pattern + "\"");
    std::string out;
    int placeholders = 0;
    for (std::size_t i = 0; i < pattern.size();) {
        if (pattern[i] == '%') {
            out += "%%";
            ++i;
        } else if (hashes && pattern[i] == '#') {
            std::size_t n = 0;
            while (i + n < pattern.size() && pattern[i + n] == '#') ++n;
            if (n > 99) fail(v, "field width in \"" + pattern + "\" is too large (at most 99 #)");
            out += n == 1 ? std::string("%d") : "%0" + std::to_string(n) + "d";
            ++placeholders;
            i += n;
        } else if (braces && pattern.compare(i, 6, "{frame") == 0) {
            const std::size_t close = pattern.find('}', i);
            const std::string spec = close == std::string::npos ? "" : pattern.substr(i + 6, close - i - 6);
            // "" or ":0N", zero-padded to N digits (N of at most 2 digits).
            const bool digits = spec.size() >= 3 && spec.size() <= 4 && spec[0] == ':' && spec[1] == '0' &&
                                std::all_of(spec.begin() + 2, spec.end(),
                                            [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
            if (close == std::string::npos || !(spec.empty() || digits))
                fail(v, "expected {frame} or {frame:04} in \"" + pattern + "\"");
            out += spec.empty() ? std::string("%d") : "%0" + std::to_string(std::stoi(spec.substr(1))) + "d";
            ++placeholders;
            i = close + 1;
        } else {
            out += pattern[i++];
        }
    }
    if (placeholders != 1)
        fail(v, "must give the frame number exactly once, got \"" + pattern + "\" with " + std::to_string(placeholders));
    return out;
}

void Parser::checkPattern(const Val& v, const std::string& pattern) const {
    if (pattern.empty()) fail(v, "must not be empty");
    // A NUL would end the name where printf stops (every frame into one file); other
    // control characters make names no shell or listing shows faithfully.
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(pattern[i]);
        if (c < 0x20 || c == 0x7f) {
            char code[8];
            std::snprintf(code, sizeof code, "0x%02x", c);
            fail(v, std::string("must not hold control characters (") + code + " at character " + std::to_string(i + 1) +
                        "): frame file names are printable text");
        }
    }
    if (pattern.find('/') != std::string::npos || pattern.find('\\') != std::string::npos)
        fail(v, "must be a file name without folders (put folders in output.folder), got \"" + v.node.Scalar() + "\"");
    std::string l = lower(pattern);
    for (const char* ext : {".png", ".exr"})
        if (l.size() >= 4 && l.compare(l.size() - 4, 4, ext) == 0)
            fail(v, "must not end in an extension (.png / .exr are added per format), got \"" + v.node.Scalar() + "\"");
    int conversions = 0;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        std::size_t j = i + 1;
        if (j < pattern.size() && pattern[j] == '0') ++j;
        std::size_t widthStart = j;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j;
        if (j - widthStart > 2)
            fail(v, "field width in \"" + v.node.Scalar() + "\" is too large (at most 2 digits, e.g. %04d)");
        if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i'))
            fail(v, "must contain exactly one integer conversion such as %d or %04d (use %% for a literal %), got \"" +
                        v.node.Scalar() + "\"");
        ++conversions;
        i = j;
    }
    if (conversions != 1)
        fail(v, "must contain exactly one integer conversion such as %d or %04d, got \"" + v.node.Scalar() + "\" with " +
                    std::to_string(conversions));
}

void Parser::parseTurntable(const Val& v, const FrameRange& frames, TurntableSpec& t) const {
    t.enabled = true;
    t.where = v.where;
    // One revolution over the config's frame range unless period_s says otherwise:
    // the frame after the last would repeat the first, so the sequence loops.
    // Stepped frames (0-71:6) continue at the step: frame 72 would repeat frame 0.
    int step = 1;
    if (frames.picked.size() >= 2) {
        step = frames.picked[1] - frames.picked[0];
        for (std::size_t i = 2; i < frames.picked.size(); ++i)
            if (frames.picked[i] - frames.picked[i - 1] != step) step = 1;
    }
    t.startFrame = frames.start;
    t.periodFrames = frames.spanCount() - 1 + step;
    if (v.node.IsNull()) return;  // `turntable:` alone: every default
    Fields f = fields(v, {"period_s", "start_deg", "axis", "pivot"});
    if (const Val* p = f.get("period_s")) t.periodFrames = double(floatIn(*p, 0.0, 1e9, true)) * frames.fps;
    if (const Val* p = f.get("start_deg")) t.startRad = floatIn(*p, -360.0, 360.0) * kDegToRad;
    if (const Val* p = f.get("axis")) t.axis = glm::normalize(nonZeroVec3(*p));
    if (const Val* p = f.get("pivot")) t.pivot = position(*p);
}

void Parser::parseOutput(const Val& v, OutputSettings& output) const {
    Fields f = fields(v, {"folder", "pattern", "png", "exr"});
    if (const Val* p = f.get("folder")) {
        std::string folder = string(*p);
        if (folder.empty()) fail(*p, "must not be empty");
        output.folder = folder;
        output.folderWhere = p->where;
    }
    if (const Val* p = f.get("pattern")) {
        output.pattern = printfPattern(*p, string(*p));
        checkPattern(*p, output.pattern);
    }
    if (const Val* p = f.get("png")) output.png = boolean(*p);
    if (const Val* p = f.get("exr")) output.exr = boolean(*p);
}

Config Parser::parse(const std::string& text) {
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        SourceLoc where{file_, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.mark.column >= 0 ? e.mark.column + 1 : 0, {}};
        throw InputError(where, "YAML syntax error: " + e.msg);
    } catch (const YAML::Exception& e) {
        SourceLoc where{file_, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.mark.column >= 0 ? e.mark.column + 1 : 0, {}};
        throw InputError(where, "cannot read YAML: " + e.msg);
    }
    SourceLoc fileLoc{file_, 0, 0, {}};
    if (root.IsNull()) fail(fileLoc, "the config is empty; it needs at least `scene:`");
    Val rootVal{root, loc(root, SourceLoc{file_, 1, 1, {}}), ""};
    if (!root.IsMap()) fail(rootVal.where, "expected a map of settings at the top level, got " + describe(root));
    Fields f = fields(rootVal,
                      {"scene", "animation", "camera", "gltf_lights", "lights", "frames", "turntable", "resolution",
                       "render", "output", "sweep", "volumes", "environment", "ground", "effects",
                       "effects_probe"});

    Config config;
    config.sourcePath = file_;
    // Defaults are reported at the file with the key's name; given values at their line.
    config.resolutionWhere = SourceLoc{file_, 0, 0, "resolution"};
    config.render.vplCountWhere = SourceLoc{file_, 0, 0, "render.vpls"};
    config.render.unpooledVplsWhere = SourceLoc{file_, 0, 0, "render.unpooled_vpls"};
    const Val* scene = f.get("scene");
    if (!scene) fail(rootVal.where, "missing key 'scene' (a .glb/.gltf path or generated:NAME)");
    std::string scenePath = string(*scene);
    if (scenePath.empty()) fail(*scene, "must not be empty");
    if (scenePath == kGeneratedPrefix)
        fail(*scene, "needs a generator name after 'generated:', e.g. generated:relic_room");
    if (scenePath.rfind(kGeneratedPrefix, 0) == 0) {
        // The generators are known now: name a wrong one at its line rather than at render time.
        const std::string name = scenePath.substr(std::strlen(kGeneratedPrefix));
        const auto known = generatedSceneNames();
        if (std::find(known.begin(), known.end(), name) == known.end()) {
            std::string list;
            for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
            fail(*scene, "unknown generated scene '" + name + "'; known: " + list);
        }
    }
    config.scenePath = resolvePath(scenePath);
    config.sceneWhere = scene->where;

    config.animation.where = SourceLoc{file_, 0, 0, "animation"};
    if (const Val* p = f.get("animation")) {
        config.animation.spec = scalar(*p, "all, an animation's index or its name");
        config.animation.where = p->where;
        if (config.animation.spec.empty()) fail(*p, "must not be empty (all, an animation's index or its name)");
    }
    if (const Val* p = f.get("camera")) {
        config.camera.where = p->where;
        if (!p->node.IsNull()) parseCamera(*p, config.camera);
    }
    if (const Val* p = f.get("gltf_lights")) config.gltfLights = boolean(*p);
    if (const Val* p = f.get("lights")) {
        if (p->node.IsScalar() && p->node.Scalar() == "studio") {
            config.studioLights = true;
        } else if (!p->node.IsNull()) {
            if (!p->node.IsSequence())
                fail(*p, "expected a list of lights or studio (the automatic key, fill and rim), got " + describe(p->node));
            for (std::size_t i = 0; i < p->node.size(); ++i) config.lights.push_back(parseLight(element(*p, i), i));
            // Two overrides of one glTF light would silently fight: refuse the second.
            for (std::size_t i = 0; i < config.lights.size(); ++i)
                for (std::size_t j = 0; j < i; ++j)
                    if (config.lights[i].overridesGltf && config.lights[j].overridesGltf &&
                        config.lights[i].name == config.lights[j].name)
                        fail(config.lights[i].where, "glTF light '" + config.lights[i].name +
                                                         "' is already overridden at line " +
                                                         std::to_string(config.lights[j].where.line));
        }
    }
    if (const Val* p = f.get("frames")) parseFrames(*p, config.frames);
    if (const Val* p = f.get("turntable")) parseTurntable(*p, config.frames, config.turntable);
    if (const Val* p = f.get("resolution")) parseResolution(*p, config);
    // A section written with nothing under it (`render:`) keeps its defaults, like `camera:`.
    if (const Val* p = f.get("render"); p && !p->node.IsNull()) parseRender(*p, config.render);
    if (const Val* p = f.get("output"); p && !p->node.IsNull()) parseOutput(*p, config.output);
    if (const Val* p = f.get("sweep")) {
        config.sweep.present = true;
        config.sweep.where = p->where;
        if (!p->node.IsNull()) parseSweep(*p, config.sweep);
    }
    if (const Val* p = f.get("volumes")) config.volumes = parseVolumes(*this, *p, baseDir_);
    if (const Val* p = f.get("ground")) config.ground = parseGround(*this, *p);
    if (const Val* p = f.get("environment")) {
        config.environment = parseEnvironment(*this, *p, [this](const std::string& path) { return resolvePath(path); });
        // Seen behind the scene unless render.background says otherwise.
        if (!config.render.backgroundSet) config.render.environmentBackground = true;
    }
    if (config.render.environmentBackground && !config.environment.present)
        throw InputError(config.render.backgroundWhere,
             "render.background: environment needs an `environment:` (a file, generated:sky or a color)");
    config.effects.where = SourceLoc{file_, 0, 0, "effects"};
    if (const Val* p = f.get("effects")) parseEffects(*p, config.effects);
    if (const Val* p = f.get("effects_probe"); p && !p->node.IsNull()) parseEffectsProbe(*p, config.effects);
    config.output.folder = resolvePath(config.output.folder);
    return config;
}

}  // namespace

Config parseConfigText(const std::string& text, const std::string& name, const std::string& baseDir) {
    return Parser(name, baseDir).parse(text);
}

Config loadConfigFile(const std::string& path) {
    SourceLoc where{path, 0, 0, {}};
    // On the opened descriptor: a device, pipe or socket could be endless (/dev/zero) or
    // block (a FIFO with no writer); at most one byte past the limit is read.
    RegularFileRead file = readRegularFile(path, kMaxConfigBytes);
    using Problem = RegularFileRead::Problem;
    switch (file.problem) {
    case Problem::None: break;
    case Problem::Missing: throw InputError(where, "config file not found");
    case Problem::NotRegular:
        if (file.why.find("a folder") != std::string::npos) throw InputError(where, "is a folder, not a config file");
        throw InputError(where, file.why + "; a config must be a YAML file");
    case Problem::TooLarge:
        throw InputError(where, "the config is " + (file.sizeBytes > kMaxConfigBytes ? std::to_string(file.sizeBytes) +
                                                                                           " bytes"
                                                                                     : std::string("over the limit")) +
                                    "; a config may be at most " + std::to_string(kMaxConfigBytes / (1024 * 1024)) +
                                    " MiB (" + std::to_string(kMaxConfigBytes) + " bytes)");
    case Problem::Unreadable: throw InputError(where, "config file " + file.why);
    }
    return parseConfigText(file.bytes, path, fs::path(path).parent_path().string());
}

}  // namespace vpl
