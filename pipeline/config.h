#pragma once
// What a render is asked to do: the parsed YAML config plus command-line
// overrides. io/formats/config_yaml.cpp fills it; it holds no YAML types.
#include "pipeline/animation_choice.h"
#include "pipeline/error.h"
#include "pipeline/keyframes.h"
#include "pipeline/scene.h"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vpl {

enum class RenderMode { Direct, Rsm, Pooled, AllSm };
enum class Backend { Auto, Egl, OSMesa };
enum class ToneMap { Aces, Reinhard, Clamp, PbrNeutral };

const char* toString(RenderMode m);
const char* toString(Backend b);
const char* toString(ToneMap t);
const char* toString(LightType t);  // "point", "spot", "directional" (KHR_lights_punctual's names)
// Parse the names above ("direct", "rsm", "pooled", "allsm"; "auto", "egl",
// "osmesa"; "aces", "reinhard", "clamp"). Return false on an unknown name.
bool parseRenderMode(const std::string& s, RenderMode& out);
bool parseBackend(const std::string& s, Backend& out);
bool parseToneMap(const std::string& s, ToneMap& out);
// A random seed as the config and --seed take it: decimal digits only (no
// sign, no spaces), 0..2^64-1. Returns false for anything else.
bool parseSeed(const std::string& s, std::uint64_t& out);
inline constexpr const char* kSeedRange = "0..18446744073709551615 (2^64-1)";

// Keyframed look-at camera values (docs/config.md#camera-paths); each track
// may be empty (then the camera's static value holds).
struct CameraPath {
    Track<glm::vec3> position, target, up;
    Track<float> yfovRad;
    SourceLoc where;  // camera.path, for errors found at a frame
    bool empty() const { return position.empty() && target.empty() && up.empty() && yfovRad.empty(); }
};

struct CameraSpec {
    enum class Kind { Auto, Gltf, LookAt };
    Kind kind = Kind::Auto;  // Auto: the glTF's first camera if any, else framing the bounds
    std::string gltfName;    // Kind::Gltf
    glm::vec3 position{0.f}, target{0.f, 0.f, -1.f}, up{0.f, 1.f, 0.f};  // Kind::LookAt
    bool upGiven = false;    // up set (statically or by the path): parallel to the view is an error, not replaced
    float yfovRad = 0.8f;
    std::optional<float> znear, zfar;
    CameraPath path;         // Kind::LookAt only
    SourceLoc where;
};

// The object turning under a still camera and still lights, as on a
// turntable (docs/config.md#turntable). Rendered by revolving the camera and
// every light together the other way about `axis` through `pivot`.
struct TurntableSpec {
    bool enabled = false;
    double periodFrames = 1.0;  // frames per revolution (> 0); period_s x fps, or the range's length
    int startFrame = 0;         // the frame at which the object stands at startRad
    float startRad = 0.f;
    glm::vec3 axis{0.f, 1.f, 0.f};   // unit; the object turns counter-clockwise seen from its tip
    std::optional<glm::vec3> pivot;  // default: the centre of the scene's bounds
    SourceLoc where;

    // The object's angle at a frame, in [0, 2 pi). Counted in frames, not
    // seconds, so that a frame a whole number of periods later stands exactly
    // where this one does (a turntable loops without a seam).
    double angleRad(int frame) const;
};

// Keyframed light properties; each track may be empty (then the static value holds).
struct LightPath {
    Track<glm::vec3> position, target, direction, color;
    Track<float> intensity;
};

// A light in the config: either an override of a glTF light (gltfName set) or
// a new light (type set). Unset fields keep the glTF's (or the defaults').
struct LightSpec {
    std::string name;      // for new lights; for overrides, the glTF light's name
    bool overridesGltf = false;
    std::optional<LightType> type;
    std::optional<glm::vec3> position, target, direction, color;
    std::optional<float> intensity, range, innerConeRad, outerConeRad;
    LightPath path;
    SourceLoc where;
};

// The most frames one run renders (a range's count, from the config or --frames):
// 115 hours at 24 fps; resolving each frame up front takes seconds at this size.
inline constexpr int kMaxFramesPerRun = 10000000;
// The farthest a config may place anything from the origin on any axis, in the
// scene's units (metres in glTF): 10,000 km. Within it every product the
// renderers form in single precision (a keyframe curve's overshoot, a squared
// distance, a view matrix) stays finite; past it a camera key at 3e38 would
// overflow into a misleading "target equals position". A volume's placement has
// a tighter bound of its own (kMaxVolumeExtent, io/formats/config_volumes.cpp): its
// transform is inverted.
inline constexpr double kMaxCoordinate = 1e7;

struct FrameRange {
    int start = 0;
    int end = 0;      // inclusive
    float fps = 24.f;
    // The frames of start..end that a run writes when it is not every one of
    // them (--frames 0-99:5, 1,5,10-20): increasing, front() == start, back() ==
    // end, at least two. Empty: every frame of start..end (docs/cli.md#frame-selections).
    std::vector<int> picked;
    // The sequence's first frame when --frames picked frames later than the
    // config's start (-1: start is). Pooled mode's pool starts there, so frame F
    // is the same image in every run that writes it: a chunk --frames 100-199
    // steps the pool through 0..99 first (docs/farm.md).
    int origin = -1;
    int sequenceStart() const { return origin >= 0 && origin < start ? origin : start; }
    int carriedSpanCount() const { return end - sequenceStart() + 1; }  // frames a pooled run steps through
    int count() const { return picked.empty() ? end - start + 1 : int(picked.size()); }  // frames written
    int spanCount() const { return end - start + 1; }  // frames from start to end, written or not
    int at(int i) const { return picked.empty() ? start + i : picked[std::size_t(i)]; }  // the i-th written frame
    bool writes(int frame) const {
        return frame >= start && frame <= end &&
               (picked.empty() || std::binary_search(picked.begin(), picked.end(), frame));
    }
    float timeSec(int frame) const { return float(frame) / fps; }
};

// render.ocio / --ocio CONFIG --display D --view V: an OpenColorIO display and
// view in place of the tone map for the PNGs (io/formats/ocio_display.h); config "" = none.
struct OcioSettings {
    std::string config, display, view;  // config: absolute or as given
    SourceLoc configWhere, displayWhere, viewWhere;
};

// render.environment_lights' defaults and bounds (docs/accuracy.md, "Environment"
// and "The studio rig's environment"): the config's environment, the studio
// rig's dim uniform one (pipeline/studio_rig.h), the most either may have.
inline constexpr int kDefaultEnvironmentLights = 32;
inline constexpr int kStudioEnvironmentLights = 8;
inline constexpr int kMaxEnvironmentLights = 256;

struct RenderSettings {
    RenderMode mode = RenderMode::Pooled;
    Backend backend = Backend::Auto;
    float exposureEv = 0.f;       // image = radiance * 2^exposureEv before tone mapping
    // exposure_ev: auto (pipeline/exposure.h): exposureEv is metered from the
    // first frame's radiance before the sequence and held for every frame.
    bool exposureAuto = false;
    OcioSettings ocio;            // the GPU ignores it: the CLI applies it to the linear frame
    ToneMap toneMap = ToneMap::Clamp;  // chosen by the colour chart (docs/accuracy.md#colour)
    int shadowMapSize = 1024;     // per light (cube faces for point lights)
    float shadowFilterRadius = 1.5f;  // PCF radius in shadow-map texels
    glm::vec3 background{0.f};    // linear radiance behind the scene
    // background: transparent: nothing behind the scene; the frames carry alpha
    // (coverage: PNG straight, EXR premultiplied) and `background` is 0.
    bool transparentBackground = false;
    // background: environment: the environment (Config::environment) is seen
    // behind the scene; the default when the config has one and no background.
    bool environmentBackground = false;
    bool backgroundSet = false;   // the config or --background chose one (else an environment shows)
    SourceLoc backgroundWhere;    // where, for messages
    std::uint64_t seed = 0;
    // The environment light's directional lights on the GPU (pipeline/environment.h
    // environmentLights; the reference integrates the environment exactly).
    // 0: not chosen, the default for the frame's environment (environmentLightsFor).
    int environmentLights = 0;
    int environmentLightsFor(bool studioEnvironment) const {
        return environmentLights > 0 ? environmentLights
                                     : studioEnvironment ? kStudioEnvironmentLights : kDefaultEnvironmentLights;
    }

    // Indirect light (modes rsm, pooled, allsm).
    int vplCount = 256;           // VPLs shaded per frame in every mode
    int unpooledVpls = 32;        // pooled: of vplCount, those drawn fresh without visibility
    int poolMinRemoved = 2;       // pooled: L, retired per frame at least while the light moves
    int poolMaxAdded = 8;         // pooled: U, added (shadow maps rendered) per frame at most
    int rsmSize = 128;            // RSM texels per side (per cube face for point and wide spot lights)
    int vplShadowMapSize = 64;    // texels per side of each of a VPL's five shadow-map faces
    float indirectClamp = 0.02f;  // VPL geometry term stops growing below this distance,
                                  // as a fraction of the scene's bounding radius
    int reweightCells = 8;        // pooled: strata per RSM side for the VPL weights
    bool tiled = false;           // tiled (region) gathering; false = per pixel
    int interleave = 2;           // k: each pixel of a k x k block gathers 1/k^2 of the VPLs, and a
                                  // geometry-aware k x k filter combines them (1 = every pixel, every VPL)
    int nearFieldRays = 0;        // rays per pixel that trace the indirect light exchanged closer than the
                                  // clamp distance (the part indirectClamp removes: Kollig and Keller's
                                  // bias compensation); 0 = off
    int poolCapacity() const { return vplCount - unpooledVpls; }
    // Keep results whose inputs did not change from the frame before (shadow
    // maps, RSM, VPLs, G-buffer, whole frames: pipeline/effect_plan.h). Exact:
    // false renders every pass on every frame and gives the same bytes.
    bool reuse = true;

    // Where vplCount and unpooledVpls come from, for messages
    // (pipeline/render_limits.h): the config's line and key, or the option; a
    // default names the config file and the key. unpooledVplsSet: given in the
    // config (a default or a share carried over by --vpls is not).
    SourceLoc vplCountWhere{"(default config)", 0, 0, "render.vpls"};
    SourceLoc unpooledVplsWhere{"(default config)", 0, 0, "render.unpooled_vpls"};
    bool unpooledVplsSet = false;
};

struct OutputSettings {
    std::string folder = "out";
    SourceLoc folderWhere;  // what chose the folder: the config's output.folder, --out, --scene, or the config file
    std::string pattern = "frame_%04d";  // printf pattern taking the frame index
    bool png = true;
    bool exr = false;
};

// The grid, from the config's `sweep:` section (docs/config.md). Every list
// holds the values to try; an empty list means "the render section's value".
struct SweepSpec {
    std::vector<RenderMode> modes;  // empty: rsm, pooled, allsm
    std::vector<int> vpls, unpooledVpls, poolMinRemoved, poolMaxAdded, vplShadowMapSize, rsmSize;
    std::vector<float> indirectClamp;
    std::vector<bool> tiled;
    std::vector<int> interleave;
    std::vector<int> nearFieldRays;
    std::vector<int> environmentLights;
    int referenceSpp = 256;       // samples per pixel of the ground truth
    int referenceBounces = 1;     // the transport the VPL modes approximate
    bool present = false;         // the config had a sweep section
    SourceLoc where;
};

// A participating medium in the config's `volumes:` list (docs/volumes.md):
// an OpenVDB fog grid read from `file`, or a constant-density box the project
// generates itself. io/formats/scene_source turns each into a pipeline Volume.
struct VolumeSpec {
    enum class Kind { Vdb, Box };
    Kind kind = Kind::Box;
    std::string file;              // Kind::Vdb: resolved against the config's folder
    std::string grid = "density";  // Kind::Vdb: the fog grid's name
    glm::vec3 boxMin{-0.5f}, boxMax{0.5f};  // Kind::Box, in the volume's own space
    float boxDensity = 1.f;        // Kind::Box
    // Volume space -> world: translation * rotation * scale, or the matrix given.
    glm::mat4 worldFromVolume{1.f};
    float sigmaS = 1.f, sigmaA = 0.f;  // per unit density (pipeline/volume.h rule 3)
    float g = 0.f;                 // Henyey-Greenstein anisotropy
    SourceLoc where;               // the list entry
    SourceLoc fileWhere;           // its `file:` (or `box:`) value
    SourceLoc gridWhere;           // its `grid:` value, or the entry when defaulted
};

// The config's `environment:` (docs/config.md, "Environment"): an
// equirectangular image (`file`, .exr or .hdr or anything OpenImageIO reads,
// or generated:sky) or a uniform `color`, times `intensity`, turned by
// `rotation_deg` about +Y. io/formats/environment_source turns it into Scene::environment.
struct EnvironmentSpec {
    bool present = false;
    std::string file;              // resolved against the config's folder, or "generated:sky"; empty: uniform
    glm::vec3 color{1.f};          // uniform radiance (linear), when `file` is empty
    float intensity = 1.f;
    float rotationDeg = 0.f;
    SourceLoc where;               // the `environment:` key (or --environment)
    SourceLoc fileWhere;           // its file (or the key)
};

// The config's `ground:` (docs/config.md, "Ground"; pipeline/ground.h): a
// horizontal disc under the scene, seen as a surface or, as a shadow catcher,
// only through the shadows and the bounce light it receives.
struct GroundSpec {
    bool present = false;
    std::optional<float> height;   // world y; unset: the bottom of the scene's bounds
    std::optional<float> radius;   // the disc's; unset: kGroundExtentRadii x the bounds' radius
    glm::vec3 color{0.8f};         // linear albedo
    bool shadowCatcher = false;
    SourceLoc where;               // the `ground:` key
};

// Which of the optional effects a render runs (docs/effects.md#skipping-on-the-probe):
// `effects: all | auto | [list]` and `effects_probe:` in the config, --effects on
// the command line. The decision rule is pipeline/effect_choice.h.
struct EffectsSettings {
    enum class Choice { All, Auto, List };
    Choice choice = Choice::All;  // All: every effect the structural rules turn on runs, as before
    bool listIndirect = false;    // Choice::List: the indirect bounce is named
    bool listVolumes = false;     // Choice::List: volumes are named
    // Choice::Auto: the probe renders the sequence's first frame at probeSize x
    // probeSize with and without each effect; an effect is skipped only when both
    // its mean and its 95th-percentile CIEDE2000 are below these.
    int probeSize = 64;
    double maxMeanDe00 = 0.5;
    double maxP95De00 = 1.0;
    SourceLoc where;  // the config's `effects:` or --effects
};

struct Config {
    std::string sourcePath;   // the YAML file, empty when built from the command line alone
    std::string scenePath;    // resolved against the config's folder, or "generated:NAME"
    SourceLoc sceneWhere;
    // --allow-folder: folders besides the scene's own that its buffer and image
    // URIs may lead into (absolute); not a config key, and not part of the render.
    std::vector<std::string> sceneAllowFolders;
    AnimationChoice animation;  // the glTF animations that play (pipeline/animation_choice.h)
    CameraSpec camera;
    bool gltfLights = true;   // keep the glTF's lights that are not overridden
    std::vector<LightSpec> lights;
    // lights: studio: the studio rig (pipeline/studio_rig.h) lights every frame,
    // after the glTF's lights (as gltf_lights says); `lights` is then empty.
    bool studioLights = false;
    FrameRange frames;
    TurntableSpec turntable;
    int width = 256, height = 256;
    SourceLoc resolutionWhere{"(default config)", 0, 0, "resolution"};  // the config's line, or --resolution
    RenderSettings render;
    OutputSettings output;
    SweepSpec sweep;          // only `vplpool sweep` reads it
    std::vector<VolumeSpec> volumes;  // empty: a scene without media
    EnvironmentSpec environment;
    GroundSpec ground;
    EffectsSettings effects;
};

}  // namespace vpl
