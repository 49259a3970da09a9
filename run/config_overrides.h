#pragma once
// The command-line overrides that commands rendering a config share (a config
// file, --scene alone or the embedded default, then --scene, --animation, --turntable, --frames,
// --resolution, --mode, --backend, --out, --seed, --vpls, --interleave, --near-field-rays, --exr,
// --exposure, --tonemap, --background, --environment, --ground, --no-reuse, --effects, --allow-folder on top). --scene alone (no config) meters its exposure (exposure_ev: auto).
// Used by `vplpool render`, `reference` and `sweep`, so they read configs alike.
#include "pipeline/config.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vpl {

struct ConfigOverrides {
    std::string scene;       // "" = the config's; "generated:NAME" or a path (made absolute)
    std::optional<std::string> animation;  // --animation: the config's `animation:`
    std::optional<int> turntable;  // N frames of one revolution of the object (before --frames picks from them)
    std::string frames;      // "N" or "A-B"
    std::string resolution;  // "WxH"
    std::string mode;
    std::string backend;
    std::string out;         // output folder (made absolute)
    std::optional<std::string> seed;  // checked as the config's render.seed (parseSeed)
    std::optional<int> vpls;
    std::optional<int> interleave;  // render.interleave, 1..kMaxInterleave
    std::optional<int> nearFieldRays;  // render.near_field_rays, 0..kMaxNearFieldRays
    bool exr = false;
    std::optional<std::string> exposure;  // --exposure auto | EV (render.exposure_ev)
    std::optional<std::string> toneMap;   // --tonemap (render.tonemap)
    std::optional<std::string> background;  // --background transparent | environment | R,G,B (render.background)
    std::optional<std::string> environment;  // --environment FILE | generated:sky | R,G,B (the config's `environment:`)
    std::optional<std::string> ground;       // --ground visible | shadow_catcher | none (the config's `ground:`)
    std::string ocioConfig, ocioDisplay, ocioView;  // --ocio --display --view (render.ocio), all three or none
    std::optional<std::string> effects;  // --effects auto | all | none | NAME[,NAME]: the config's `effects:`
    bool noReuse = false;    // --no-reuse: render.reuse false (every pass on every frame)
    std::vector<std::string> allowFolders;  // --allow-folder: more folders the scene's URIs may reach (made absolute)
    // No option: a farm task's (farm/job.h) sequence's first frame, frames.sequenceStart() of the
    // whole job's selection, which a chunk's own --frames would not give (<= the chunk's start).
    std::optional<int> sequenceStart;
};

// The --allow-folder folders, absolute; throws InputError naming --allow-folder
// for one that is not an existing folder.
std::vector<std::string> allowedFoldersFromCommandLine(const std::vector<std::string>& folders);

// The folder under ./out that a scene given alone renders into: its file name
// without the extension, as one visible component: control characters become
// '_', and so do leading dots ("..glb" renders into out/_, not into out/..).
std::string outputNameOfScene(const std::string& scenePath);

// "WxH" with 1 <= W, H <= 16384. Throws InputError naming --resolution.
void parseResolutionSpec(const std::string& spec, int& width, int& height);

// The config for one run: configPath (a YAML config, or a .gltf/.glb scene
// taken as --scene), else --scene alone (output in ./out/<outputNameOfScene>), else
// the embedded configs/default.yaml; then the overrides. Throws InputError
// naming the option or the config's place.
Config configFromCommandLine(const std::string& configPath, const ConfigOverrides& overrides);

// The overrides on top of a config read from configPath ("" for none), and the
// config's rules checked again over them (--mode pooled may need a pool that
// the config's VPL counts leave no room for). Throws InputError naming the
// option or the config's place; what it leaves in cfg is checked as a config is.
void applyOverrides(Config& cfg, const ConfigOverrides& overrides, const std::string& configPath);

// The default config a bare `vplpool render` uses, embedded at build time.
Config embeddedDefaultConfig();

}  // namespace vpl
