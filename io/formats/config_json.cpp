#include "io/formats/config_json.h"

#include "pipeline/effect_choice.h"
#include "pipeline/sequence.h"

#include <optional>
#include <type_traits>

namespace vpl {

namespace {

nlohmann::json vec(const glm::vec3& v) { return {v.x, v.y, v.z}; }

template <class T>
nlohmann::json optional(const std::optional<T>& v) {
    if (!v) return nullptr;
    if constexpr (std::is_same_v<T, glm::vec3>) return vec(*v);
    else return *v;
}

const char* interpolationName(Interpolation i) {
    switch (i) {
        case Interpolation::Step: return "step";
        case Interpolation::Linear: return "linear";
        case Interpolation::CatmullRom: return "catmull_rom";
        case Interpolation::CubicSpline: return "cubic_spline";
    }
    return "?";
}

template <class T>
nlohmann::json track(const Track<T>& t) {
    if (t.empty()) return nullptr;
    nlohmann::json values = nlohmann::json::array();
    for (const auto& v : t.values) {
        if constexpr (std::is_same_v<T, glm::vec3>) values.push_back(vec(v));
        else values.push_back(v);
    }
    return {{"interpolation", interpolationName(t.interpolation)}, {"times_s", t.timesSec}, {"values", values}};
}

// "selected" only where the range has gaps, so a range's record reads as it always did.
nlohmann::json framesJson(const FrameRange& f) {
    nlohmann::json j = {{"start", f.start}, {"end", f.end}, {"fps", f.fps}};
    if (!f.picked.empty()) j["selected"] = frameSelectionSpec(f);
    if (f.sequenceStart() != f.start) j["sequence_start"] = f.sequenceStart();  // pooled mode's pool starts there
    return j;
}

nlohmann::json volumesJson(const std::vector<VolumeSpec>& volumes) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : volumes) {
        nlohmann::json j;
        if (v.kind == VolumeSpec::Kind::Vdb) {
            j["file"] = v.file;
            j["grid"] = v.grid;
        } else {
            j["box"] = {{"min", vec(v.boxMin)}, {"max", vec(v.boxMax)}, {"density", v.boxDensity}};
        }
        nlohmann::json m = nlohmann::json::array();
        for (int i = 0; i < 16; ++i) m.push_back(v.worldFromVolume[i / 4][i % 4]);
        j["matrix"] = m;
        j["scattering"] = v.sigmaS;
        j["absorption"] = v.sigmaA;
        j["anisotropy"] = v.g;
        out.push_back(j);
    }
    return out;
}

nlohmann::json turntableJson(const TurntableSpec& t) {
    if (!t.enabled) return nullptr;
    return {{"period_frames", t.periodFrames}, {"start_frame", t.startFrame}, {"start_rad", t.startRad},
            {"axis", vec(t.axis)}, {"pivot", optional(t.pivot)}};
}

}  // namespace

nlohmann::json configJson(const Config& c) {
    nlohmann::json lights = nlohmann::json::array();
    for (const auto& l : c.lights) {
        nlohmann::json j = {{"name", l.name}, {"overrides_gltf", l.overridesGltf}};
        if (l.type) j["type"] = toString(*l.type);
        j["intensity"] = optional(l.intensity);
        j["color"] = optional(l.color);
        j["position"] = optional(l.position);
        j["target"] = optional(l.target);
        j["direction"] = optional(l.direction);
        j["range"] = optional(l.range);
        j["inner_cone_rad"] = optional(l.innerConeRad);
        j["outer_cone_rad"] = optional(l.outerConeRad);
        j["keyframed"] = !l.path.position.empty() || !l.path.target.empty() || !l.path.direction.empty() ||
                         !l.path.color.empty() || !l.path.intensity.empty();
        j["path"] = {{"position", track(l.path.position)},
                     {"target", track(l.path.target)},
                     {"direction", track(l.path.direction)},
                     {"color", track(l.path.color)},
                     {"intensity", track(l.path.intensity)}};
        lights.push_back(j);
    }
    const CameraSpec& cam = c.camera;
    nlohmann::json camera = {
        {"kind", cam.kind == CameraSpec::Kind::Auto ? "auto" : cam.kind == CameraSpec::Kind::Gltf ? "gltf" : "look_at"}};
    if (cam.kind == CameraSpec::Kind::Gltf) camera["gltf"] = cam.gltfName;
    if (cam.kind == CameraSpec::Kind::LookAt) {
        camera["position"] = vec(cam.position);
        camera["target"] = vec(cam.target);
        camera["up"] = vec(cam.up);
        camera["yfov_rad"] = cam.yfovRad;
        // Keyed values replace the static ones; both are here, so --resume sees a changed path.
        if (!cam.path.empty())
            camera["path"] = {{"position", track(cam.path.position)},
                              {"target", track(cam.path.target)},
                              {"up", track(cam.path.up)},
                              {"yfov_rad", track(cam.path.yfovRad)}};
    }
    camera["near"] = optional(cam.znear);
    camera["far"] = optional(cam.zfar);
    nlohmann::json out = {
        {"config", c.sourcePath},
        {"scene", c.scenePath},
        {"animation", c.animation.spec},
        {"camera", camera},
        {"gltf_lights", c.gltfLights},
        {"lights", c.studioLights ? nlohmann::json("studio") : lights},
        {"frames", framesJson(c.frames)},
        {"turntable", turntableJson(c.turntable)},
        {"resolution", {c.width, c.height}},
        {"render",
         {{"mode", toString(c.render.mode)},
          {"backend", toString(c.render.backend)},
          {"exposure_ev", c.render.exposureEv},
          {"exposure", c.render.exposureAuto ? "auto" : "fixed"},
          {"ocio", c.render.ocio.config.empty() ? nlohmann::json(nullptr)
                                                : nlohmann::json{{"config", c.render.ocio.config},
                                                                 {"display", c.render.ocio.display},
                                                                 {"view", c.render.ocio.view}}},
          {"tonemap", toString(c.render.toneMap)},
          {"shadow_map_size", c.render.shadowMapSize},
          {"shadow_filter_radius", c.render.shadowFilterRadius},
          {"background", c.render.transparentBackground   ? nlohmann::json("transparent")
                         : c.render.environmentBackground ? nlohmann::json("environment")
                                                          : vec(c.render.background)},
          {"seed", c.render.seed},
          {"vpls", c.render.vplCount},
          {"unpooled_vpls", c.render.unpooledVpls},
          {"pool_min_removed", c.render.poolMinRemoved},
          {"pool_max_added", c.render.poolMaxAdded},
          {"rsm_size", c.render.rsmSize},
          {"vpl_shadow_map_size", c.render.vplShadowMapSize},
          {"indirect_clamp", c.render.indirectClamp},
          {"reweight_cells", c.render.reweightCells},
          {"tiled", c.render.tiled},
          {"interleave", c.render.interleave},
          {"near_field_rays", c.render.nearFieldRays},
          {"reuse", c.render.reuse}}},
        {"output",
         {{"folder", c.output.folder}, {"pattern", c.output.pattern}, {"png", c.output.png}, {"exr", c.output.exr}}},
        {"volumes", volumesJson(c.volumes)},
        // What effects: auto decides from (with the scene and the GL renderer): a resumed run or a
        // farm chunk that would decide otherwise is not the same render.
        {"effects",
         {{"choice", describeEffects(c.effects)},
          {"probe_size", c.effects.probeSize},
          {"max_mean_de00", c.effects.maxMeanDe00},
          {"max_p95_de00", c.effects.maxP95De00}}},
    };
    // Only with an environment, so that run.json of a render without one is as it was.
    if (c.ground.present) {
        const GroundSpec& g = c.ground;
        out["ground"] = {{"height", g.height ? nlohmann::json(*g.height) : nlohmann::json(nullptr)},  // null: the default
                         {"radius", g.radius ? nlohmann::json(*g.radius) : nlohmann::json(nullptr)},
                         {"color", vec(g.color)},
                         {"shadow_catcher", g.shadowCatcher}};
    }
    if (c.environment.present) {
        const EnvironmentSpec& e = c.environment;
        out["environment"] = {{"file", e.file.empty() ? nlohmann::json(nullptr) : nlohmann::json(e.file)},
                              {"color", e.file.empty() ? vec(e.color) : nlohmann::json(nullptr)},
                              {"intensity", e.intensity},
                              {"rotation_deg", e.rotationDeg}};
        out["render"]["environment_lights"] = c.render.environmentLightsFor(false);
    }
    return out;
}

nlohmann::json referenceConfigJson(const Config& c) {
    nlohmann::json j = configJson(c);
    nlohmann::json render;
    for (const char* key : {"exposure_ev", "tonemap", "background", "seed"}) render[key] = j["render"][key];
    j["render"] = render;
    j.erase("effects");  // the path tracer renders every effect
    j["output"]["exr"] = true;
    return j;
}

}  // namespace vpl
