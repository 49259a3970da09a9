#include "pipeline/effect_plan.h"

#include "pipeline/sequence.h"

#include <algorithm>
#include <cstdio>

namespace vpl {

const char* toString(Effect e) {
    switch (e) {
        case Effect::DirectLight: return "direct";
        case Effect::ShadowMap: return "shadow_map";
        case Effect::Indirect: return "indirect";
        case Effect::AlphaTest: return "alpha_test";
        case Effect::NormalMap: return "normal_map";
        case Effect::Emission: return "emission";
        case Effect::Volume: return "volume";
    }
    return "?";
}

bool sameLightPose(const FrameLight& a, const FrameLight& b) {
    return a.type == b.type && a.position == b.position && a.direction == b.direction &&
           a.outerConeRad == b.outerConeRad;
}

bool sameLight(const FrameLight& a, const FrameLight& b) {
    return sameLightPose(a, b) && a.color == b.color && a.intensity == b.intensity && a.range == b.range &&
           a.innerConeRad == b.innerConeRad;
}

bool sameCamera(const FrameCamera& a, const FrameCamera& b) {
    return a.viewFromWorld == b.viewFromWorld && a.clipFromView == b.clipFromView && a.position == b.position &&
           a.znear == b.znear && a.zfar == b.zfar && a.perspective == b.perspective && a.yfovRad == b.yfovRad;
}

std::vector<int> litLights(const FrameSetup& frame) {
    std::vector<int> out;
    for (size_t i = 0; i < frame.lights.size(); ++i)
        if (frame.lights[i].intensity > 0.f) out.push_back(int(i));
    return out;
}

bool indirectCarriesState(RenderMode mode) { return mode == RenderMode::Pooled; }

FrameReuse frameReuse(RenderMode mode, const FrameSetup* previous, const FrameSetup& current) {
    FrameReuse r;
    r.shadowMap.assign(current.lights.size(), false);
    r.rsmOf.assign(current.lights.size(), false);
    if (!previous) return r;
    const FrameSetup& prev = *previous;
    r.geometrySame = prev.pose == current.pose;
    if (!r.geometrySame) return r;  // every view of the meshes changed: nothing is kept
    r.gbuffer = sameCamera(prev.camera, current.camera);
    const bool sameCount = prev.lights.size() == current.lights.size();
    bool allSame = sameCount;
    for (size_t i = 0; sameCount && i < current.lights.size(); ++i) {
        r.shadowMap[i] = sameLightPose(prev.lights[i], current.lights[i]);
        allSame = allSame && sameLight(prev.lights[i], current.lights[i]);
    }
    const std::vector<int> lit = litLights(current);
    const bool bounces = mode != RenderMode::Direct && sameCount;
    r.rsm = bounces && !lit.empty();
    for (int i : lit) {
        r.rsmOf[size_t(i)] = bounces && prev.lights[size_t(i)].intensity > 0.f &&
                             sameLight(prev.lights[size_t(i)], current.lights[size_t(i)]);
        r.rsm = r.rsm && r.rsmOf[size_t(i)];
    }
    r.vpls = r.rsm && litLights(prev) == lit && (mode == RenderMode::Rsm || mode == RenderMode::AllSm);
    r.lightsSame = allSame;
    r.frame = r.gbuffer && allSame && !indirectCarriesState(mode);
    return r;
}

bool keepsShadowMap(const FrameLight* lastDrawn, const FrameLight& now, const GeometryPose& poseDrawn,
                    const GeometryPose& poseNow) {
    return lastDrawn && sameLightPose(*lastDrawn, now) && poseDrawn == poseNow;
}

namespace {

void addFrame(FrameRanges& r, int frame) {
    if (!r.empty() && r.back().second + 1 == frame) r.back().second = frame;
    else r.emplace_back(frame, frame);
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string plural(int n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// "frame 0", "frames 0-9, 20".
std::string framesWord(const FrameRanges& r) {
    return (countFrames(r) == 1 ? "frame " : "frames ") + describeFrames(r);
}

const char* unit(LightType t) { return t == LightType::Directional ? "lx" : "cd"; }

// Which primitives use a material that `pred` picks, and the first such material's name.
template <class Pred>
int primitivesWith(const Scene& scene, Pred pred, std::string& firstName) {
    int n = 0;
    for (const auto& p : scene.primitives) {
        if (p.material < 0 || p.material >= int(scene.materials.size()) || p.indices.empty()) continue;
        const Material& m = scene.materials[size_t(p.material)];
        if (!pred(m)) continue;
        if (n++ == 0) firstName = m.name.empty() ? "materials[" + std::to_string(p.material) + "]" : m.name;
    }
    return n;
}

}  // namespace

std::string describeFrames(const FrameRanges& ranges, int maxItems) {
    if (ranges.empty()) return "none";
    std::string out;
    for (size_t i = 0; i < ranges.size(); ++i) {
        if (int(i) == maxItems) return out + ", ... (" + std::to_string(ranges.size() - i) + " more)";
        if (!out.empty()) out += ", ";
        const auto [a, b] = ranges[i];
        out += a == b ? std::to_string(a) : std::to_string(a) + "-" + std::to_string(b);
    }
    return out;
}

int countFrames(const FrameRanges& ranges) {
    int n = 0;
    for (const auto& [a, b] : ranges) n += b - a + 1;
    return n;
}

int countOverlap(const FrameRanges& a, const FrameRanges& b) {
    int n = 0;
    for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
        const int lo = std::max(a[i].first, b[j].first), hi = std::min(a[i].second, b[j].second);
        if (lo <= hi) n += hi - lo + 1;
        if (a[i].second < b[j].second) ++i;
        else ++j;
    }
    return n;
}

std::vector<int> renderedFrames(const Config& config) {
    std::vector<int> out;
    const FrameRange& f = config.frames;
    if (framesCarryState(config.render.mode))
        for (int i = f.sequenceStart(); i <= f.end; ++i) out.push_back(i);
    else
        for (int i = 0; i < f.count(); ++i) out.push_back(f.at(i));
    return out;
}

EffectPlan planEffects(const Scene& scene, const Config& config, const std::function<bool()>& stop) {
    EffectPlan plan;
    const RenderMode mode = config.render.mode;
    plan.mode = mode;
    plan.reuse = config.render.reuse;
    const bool indirectMode = mode != RenderMode::Direct;
    const bool hasGeometry = scene.triangleCount() > 0;

    // Walk the frames as the renderer will, recording what each computes.
    std::vector<FrameRanges> directComputed, shadowComputed;
    std::vector<int> litFrames;
    std::vector<float> maxIntensity;
    std::vector<std::string> names;
    std::vector<LightType> types;
    FrameRanges indirectComputed, volumeComputed;
    FrameRanges maskedComputed;  // frames where a pass that tests alpha masks draws
    std::vector<FrameLight> lastDrawn;
    std::vector<GeometryPose> poseDrawn;  // per light: the geometry its map was last drawn over
    std::vector<bool> drawn;
    std::vector<bool> studio;  // per light: the studio rig's (pipeline/studio_rig.h)
    std::vector<bool> fromEnvironment;  // per light: one of the environment's (pipeline/environment.h)
    std::string environmentSource;      // the frames' environment (FrameSetup::environment), for the reasons
    FrameSetup previous;
    bool hasPrevious = false;
    bool targetsCurrent = false;  // the image targets hold `previous`'s image (not after a stepped frame)
    const bool carry = framesCarryState(mode);
    int n = 0;
    for (int f : renderedFrames(config)) {
        if (stop && (++n % 4096) == 0 && stop()) break;
        const FrameSetup cur = resolveFrame(scene, config, f);
        if (names.empty()) {
            for (const auto& l : cur.lights) {
                names.push_back(l.name);
                types.push_back(l.type);
                studio.push_back(l.studio);
                fromEnvironment.push_back(l.environment);
            }
            if (cur.environment) environmentSource = cur.environment->source;
            directComputed.resize(cur.lights.size());
            shadowComputed.resize(cur.lights.size());
            litFrames.assign(cur.lights.size(), 0);
            maxIntensity.assign(cur.lights.size(), 0.f);
            lastDrawn.resize(cur.lights.size());
            poseDrawn.resize(cur.lights.size());
            drawn.assign(cur.lights.size(), false);
        }
        addFrame(plan.frames, f);
        FrameReuse r = frameReuse(mode, hasPrevious && plan.reuse ? &previous : nullptr, cur);
        if (!targetsCurrent) r.frame = r.gbuffer = false;
        // A frame pooled mode steps over unwritten (Renderer::advance): the RSM and the pool step, nothing drawn.
        const bool stepped = carry && !config.frames.writes(f);
        targetsCurrent = !stepped;
        if (stepped) addFrame(plan.steppedFrames, f);
        if (stepped) {
            const bool lit = !litLights(cur).empty();
            for (size_t i = 0; i < cur.lights.size() && i < names.size(); ++i)
                if (cur.lights[i].intensity > 0.f) {
                    ++litFrames[i];
                    maxIntensity[i] = std::max(maxIntensity[i], cur.lights[i].intensity);
                }
            if (indirectMode && hasGeometry && lit && !r.rsm) {
                addFrame(plan.rsmComputed, f);
                addFrame(maskedComputed, f);
            }
            previous = cur;
            hasPrevious = true;
            continue;
        }
        if (r.frame) addFrame(plan.wholeFrameKept, f);
        if (!r.gbuffer && !r.frame) addFrame(plan.gbufferComputed, f);
        bool masksDrawn = !r.gbuffer && !r.frame;
        for (size_t i = 0; i < cur.lights.size() && i < names.size(); ++i) {
            const FrameLight& l = cur.lights[i];
            if (l.intensity <= 0.f) continue;
            ++litFrames[i];
            maxIntensity[i] = std::max(maxIntensity[i], l.intensity);
            if (!r.frame) addFrame(directComputed[i], f);
            if (!hasGeometry) continue;
            if (!(plan.reuse && keepsShadowMap(drawn[i] ? &lastDrawn[i] : nullptr, l, poseDrawn[i], cur.pose))) {
                addFrame(shadowComputed[i], f);
                masksDrawn = true;
            }
            lastDrawn[i] = l;
            poseDrawn[i] = cur.pose;
            drawn[i] = true;
        }
        const bool anyOn = !litLights(cur).empty();
        if (indirectMode && hasGeometry && anyOn && !r.frame) {
            addFrame(indirectComputed, f);
            masksDrawn = true;  // the RSM, or the VPLs' shadow maps
            if (!r.rsm) addFrame(plan.rsmComputed, f);
            if (mode != RenderMode::Pooled && !r.vpls) addFrame(plan.vplsComputed, f);
        }
        if (!scene.volumes.empty() && !r.frame) addFrame(volumeComputed, f);
        if (masksDrawn) addFrame(maskedComputed, f);
        previous = cur;
        hasPrevious = true;
    }
    const int total = countFrames(plan.frames);
    const std::string keptWhole = " and on frames kept whole";

    for (size_t i = 0; i < names.size(); ++i) {
        PlannedEffect d;
        d.effect = Effect::DirectLight;
        d.name = "direct light " + quoted(names[i]);
        d.light = int(i);
        d.on = litFrames[i] > 0;
        d.reason = d.on ? "on at up to " + num(maxIntensity[i]) + " " + unit(types[i]) + " on " +
                              std::to_string(litFrames[i]) + " of " + std::to_string(total) + " frames"
                        : "intensity 0 on every frame: no pass";
        if (studio[i])
            d.reason = std::string(config.studioLights ? "the studio rig, as lights: studio asks"
                                                       : "the studio rig, added: nothing else lights the frame") +
                       " (placed from the camera's view); " + d.reason;
        if (fromEnvironment[i])
            d.reason = "the environment (" + environmentSource + "): one of its " +
                       std::to_string(std::count(fromEnvironment.begin(), fromEnvironment.end(), true)) +
                       " directional lights (render.environment_lights); " + d.reason;
        d.passes = "direct";
        d.computed = directComputed[i];
        d.reuse = "kept only with the whole frame";
        plan.effects.push_back(d);

        PlannedEffect s;
        s.effect = Effect::ShadowMap;
        s.name = "shadow map " + quoted(names[i]);
        s.light = int(i);
        s.on = d.on && hasGeometry;
        s.reason = !d.on ? "the light is off on every frame" : !hasGeometry ? "no geometry casts a shadow"
                                                                            : "every light that is on casts shadows";
        s.passes = "shadow";
        s.computed = shadowComputed[i];
        s.reuse = plan.reuse ? "kept while the light's pose (position, direction, cone) holds still" : "reuse off";
        plan.effects.push_back(s);
    }

    PlannedEffect ind;
    ind.effect = Effect::Indirect;
    ind.name = "indirect bounce";
    ind.passes = mode == RenderMode::Pooled ? "rsm, validation, vpl_shadow, indirect"
                 : mode == RenderMode::AllSm ? "rsm, vpl_shadow, indirect"
                                             : "rsm, indirect";
    bool anyLit = false;
    for (int c : litFrames) anyLit = anyLit || c > 0;
    ind.on = indirectMode && hasGeometry && anyLit;
    if (!indirectMode) ind.reason = "mode direct renders no bounce";
    else if (!hasGeometry) ind.reason = "no geometry to bounce from";
    else if (!anyLit) ind.reason = "no light is on on any frame";
    else
        ind.reason = std::string("mode ") + toString(mode) +
                     " asks for one bounce from every light that is on, the VPLs shared among them by the flux they "
                     "reflect; structure cannot tell how much it adds";
    ind.computed = indirectComputed;
    if (!plan.reuse) ind.reuse = "reuse off";
    else if (mode == RenderMode::Pooled)
        ind.reuse = std::string("each light's RSM kept while it holds still (RSMs rendered on ") +
                    framesWord(plan.rsmComputed) + "); the pool step runs every frame, since the pool changes on a "
                    "still frame too (ages advance, a pool not yet full adds VPLs), so the VPLs and the gather are not "
                    "kept by rule";
    else
        ind.reuse = "RSM and VPLs" + std::string(mode == RenderMode::AllSm ? " with their shadow maps" : "") +
                    " kept while every light that is on holds still and no light turns on or off (RSMs drawn on " + framesWord(plan.rsmComputed) +
                    "); the gather runs unless the whole frame is kept";
    plan.effects.push_back(ind);

    std::string first;
    PlannedEffect alpha;
    alpha.effect = Effect::AlphaTest;
    alpha.name = "alpha test";
    const int masked = primitivesWith(scene, [](const Material& m) { return m.alphaMode == AlphaMode::Mask; }, first);
    alpha.on = masked > 0;
    alpha.reason = alpha.on ? plural(masked, "primitive uses", "primitives use") + " an alpha-masked material (" +
                                  quoted(first) + ")"
                            : "no primitive uses an alpha-masked material";
    alpha.passes = "gbuffer, rsm, shadow, vpl_shadow (a discard in their shaders; masked casters get shadow programs of their own)";
    alpha.computed = alpha.on ? maskedComputed : FrameRanges{};
    alpha.reuse = "kept with the G-buffer, RSM and shadow maps it is drawn into";
    plan.effects.push_back(alpha);

    PlannedEffect normal;
    normal.effect = Effect::NormalMap;
    normal.name = "normal mapping";
    const int mapped = primitivesWith(scene, [](const Material& m) { return m.normalTexture.valid(); }, first);
    normal.on = mapped > 0;
    normal.reason = normal.on ? plural(mapped, "primitive has", "primitives have") + " a normal map (" + quoted(first) + ")"
                              : "no material has a normal map";
    normal.passes = "gbuffer";
    normal.computed = normal.on ? plan.gbufferComputed : FrameRanges{};
    normal.reuse = "kept with the G-buffer";
    plan.effects.push_back(normal);

    PlannedEffect emission;
    emission.effect = Effect::Emission;
    emission.name = "emission";
    const int emissive = primitivesWith(
        scene, [](const Material& m) { return m.emissiveFactor.x > 0.f || m.emissiveFactor.y > 0.f || m.emissiveFactor.z > 0.f; },
        first);
    emission.on = emissive > 0;
    emission.reason = emission.on ? plural(emissive, "primitive is", "primitives are") + " emissive (" + quoted(first) + ")"
                                  : "no material emits (every emissiveFactor is 0)";
    emission.passes = "gbuffer, resolve";
    emission.computed = emission.on ? plan.gbufferComputed : FrameRanges{};
    emission.reuse = "kept with the G-buffer";
    plan.effects.push_back(emission);

    PlannedEffect vol;
    vol.effect = Effect::Volume;
    vol.name = "volume";
    vol.on = !scene.volumes.empty();
    vol.reason = vol.on ? plural(int(scene.volumes.size()), "volume", "volumes") + " in the config"
                        : "no volumes: no volume code runs";
    vol.passes = "direct (in-scattering), resolve (attenuation)";
    vol.computed = volumeComputed;
    vol.reuse = "kept only with the whole frame";
    plan.effects.push_back(vol);

    if (!plan.reuse) plan.wholeFrameRule = "reuse off (render.reuse: false): every pass runs on every frame";
    else if (indirectCarriesState(mode))
        plan.wholeFrameRule = "pooled: never by rule, since the pool may change on a still frame; the renderer keeps a "
                              "frame whole only when camera and lights hold still and the pool step left its VPLs "
                              "exactly as they were (passes_reused in the statistics)";
    else
        plan.wholeFrameRule = std::string("kept whole when the camera and every light hold still (mode ") +
                              toString(mode) + " carries no state)";
    return plan;
}

}  // namespace vpl
