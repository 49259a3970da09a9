#pragma once
// The effect plan (docs/effects.md): which effects a render calls for, decided
// from the scene and the settings by structural rules, and on which frames
// each effect's result is computed or kept from the frame rendered before.
// Plain C++: gpu/ follows the reuse rules below (frameReuse) and reports what
// it ran; cli/ prints the plan (`vplpool plan`) and records it in run.json.
//
// Reuse is exact by construction: a result is kept only when everything it is
// computed from is bit for bit what it was, so keeping it gives the same bytes
// as computing it again. What decides is the camera, the lights, the geometry
// (FrameSetup::pose: a frame whose meshes moved keeps nothing drawn of them;
// a turntable moves the camera and the lights instead), and the state a mode
// carries from frame to frame.
//
// Failures: planEffects throws what resolveFrame throws (InputError for a
// config the scene does not fit); nothing else is thrown on purpose.
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/scene.h"

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace vpl {

// The effects the renderer can run or skip. Direct light and shadow maps are
// per light; the others per scene.
enum class Effect { DirectLight, ShadowMap, Indirect, AlphaTest, NormalMap, Emission, Volume };
// "direct", "shadow_map", "indirect", "alpha_test", "normal_map", "emission", "volume".
const char* toString(Effect e);

// A light's pose as its shadow map and views see it: type, position,
// direction and outer cone, compared exactly.
bool sameLightPose(const FrameLight& a, const FrameLight& b);
// Pose and everything the light's flux depends on (colour, intensity, range,
// inner cone): what its RSM and its direct light are computed from.
bool sameLight(const FrameLight& a, const FrameLight& b);
// Every field of the camera, exactly: what the G-buffer is computed from.
bool sameCamera(const FrameCamera& a, const FrameCamera& b);
// The lights the indirect bounce comes from: every light with intensity > 0, in order.
std::vector<int> litLights(const FrameSetup& frame);

// Whether the mode's indirect result at a frame depends on the frames before it:
// pooled carries its VPL pool, which keeps changing on a frame whose light holds
// still (ages advance, and a pool not yet full adds up to U VPLs, each
// shifting the others' weights), so its VPLs are never kept by rule.
bool indirectCarriesState(RenderMode mode);

// What a frame may keep from the frame rendered just before it. `previous` is
// that frame's setup, or null (the first frame, or reuse turned off).
struct FrameReuse {
    bool gbuffer = false;         // the same camera: the G-buffer (and what it holds: alpha test, normal maps, emission)
    std::vector<bool> shadowMap;  // per light: the same pose (a light whose map was never drawn has none to keep)
    std::vector<bool> rsmOf;      // per light: on in both frames and unchanged in every respect: its RSM
    bool rsm = false;             // a light is on, and every light that is on keeps its RSM (rsmOf)
    bool vpls = false;            // rsm and allsm: rsm, over the same lights on: the VPLs drawn from the kept RSMs
                                  // and their shadow maps (same seed)
    bool lightsSame = false;      // every light unchanged in every respect (sameLight), none added or gone, over the same geometry
    bool frame = false;           // the whole image: camera and every light unchanged, in a mode without carried state
    bool geometrySame = false;    // every primitive where it was (FrameSetup::pose equal); false: nothing above is kept
};
FrameReuse frameReuse(RenderMode mode, const FrameSetup* previous, const FrameSetup& current);

// Keeps a light's shadow map when the pose it was last drawn for (null: never
// drawn) is the light's pose now, over the same geometry (`poseDrawn`, the
// FrameSetup::pose it was drawn for, equals `poseNow`). The renderer keeps
// a map across frames in which the light was off, so this compares with the
// last drawn pose, not the previous frame's.
bool keepsShadowMap(const FrameLight* lastDrawn, const FrameLight& now, const GeometryPose& poseDrawn,
                    const GeometryPose& poseNow);

// Inclusive ranges of frame numbers, increasing, for "frames 0-9, 20".
using FrameRanges = std::vector<std::pair<int, int>>;
// "0-9, 20, 30-35"; at most `maxItems` ranges, then "... (N more)". "none" when empty.
std::string describeFrames(const FrameRanges& ranges, int maxItems = 8);
int countFrames(const FrameRanges& ranges);
// Frames in both (each increasing and disjoint, as addFrame makes them).
int countOverlap(const FrameRanges& a, const FrameRanges& b);

struct PlannedEffect {
    Effect effect = Effect::DirectLight;
    std::string name;     // "direct light 'key'", "shadow map 'key'", "indirect bounce", ...
    int light = -1;       // per-light effects: index in the frame's lights
    bool on = false;
    std::string reason;   // the rule that turned it on or off
    std::string passes;   // the render passes that carry it (stats columns ms_<pass>)
    FrameRanges computed; // frames on which its result is computed; on the others (when on) it is kept
    std::string reuse;    // when its result is kept, in words
};

struct EffectPlan {
    RenderMode mode = RenderMode::Pooled;
    bool reuse = true;           // render.reuse
    FrameRanges frames;          // the frames the renderer renders, in order (written or stepped)
    std::vector<PlannedEffect> effects;
    FrameRanges gbufferComputed;    // frames whose G-buffer is rendered (the rest keep the one before)
    FrameRanges rsmComputed;        // frames whose RSM is rendered (indirect modes; the rest keep it)
    FrameRanges vplsComputed;       // rsm, allsm: frames whose VPLs (allsm: and their shadow maps) are drawn anew
    FrameRanges wholeFrameKept;     // frames kept whole from the frame before (never by rule in pooled mode)
    // pooled: frames stepped over unwritten (a selection skips them, or they come before it):
    // the RSM (unless kept) and the pool step only; the next written frame draws everything.
    FrameRanges steppedFrames;
    std::string wholeFrameRule;     // why frames are or are not kept whole, in words
};

// The plan for a config's render of `scene`: every frame the renderer renders
// is resolved (resolveFrame) and compared with the one before it. `stop`
// (SIGINT) is asked every few thousand frames; the plan returned when it
// stopped covers the frames resolved so far.
EffectPlan planEffects(const Scene& scene, const Config& config, const std::function<bool()>& stop = {});

// The frames a render steps through in order: start..end for a mode that carries
// state (every frame between the selected ones is rendered unwritten), else the
// selected frames alone (pipeline/sequence.h).
std::vector<int> renderedFrames(const Config& config);

}  // namespace vpl
