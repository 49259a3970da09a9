#pragma once
// Sub-commands of the vplpool binary. Each returns the process exit code:
// 0 success, 2 bad input or usage, 1 any other failure. Errors are thrown as
// vpl::InputError / vpl::RuntimeFailure and turned into messages in main.cpp.
#include "cli/golden_check.h"
#include "pipeline/config.h"
#include "run/config_overrides.h"

#include <optional>
#include <string>
#include <vector>

namespace vpl::cli {

struct RenderOptions {
    std::vector<std::string> configs;  // empty: --scene alone, or the embedded default config
    ConfigOverrides overrides;         // --scene --frames --resolution --mode --backend --out --seed --vpls --exr
    bool resume = false;  // continue the sequence already in the output folder (docs/cli.md)
    GoldenCheck check;    // --check-against DIR [--max-relmse X] [--max-de00 Y] [--update-goldens]
    bool video = false;   // --video: video.mp4 of the finished sequence (ffmpeg; checked before rendering)
};

// Ends with the interrupting signal itself (a shell's $? is 128 + signal:
// 130 for SIGINT, 143 for SIGTERM) when SIGINT or SIGTERM stopped it.
int runRender(const RenderOptions& options);
// allowFolders: --allow-folder, folders besides the scene's own that its URIs may reach.
int runInspect(const std::string& scenePath, const std::vector<std::string>& allowFolders = {});

// `vplpool plan`: prints the effect plan of each config (or --scene, or the
// embedded default) on standard output, before any render: each effect on or
// off and why, the frames on which it is computed or kept, the expected work
// (docs/effects.md). Needs no GL.
struct PlanOptions {
    std::vector<std::string> configs;  // as for render
    ConfigOverrides overrides;         // --scene --turntable --frames --resolution --mode --vpls --no-reuse --allow-folder
    bool probe = false;                // --probe: measure the indirect bounce and volumes on a small frame (needs GL)
};
int runPlan(const PlanOptions& options);

// `vplpool reference`: the CPU path-traced ground truth (docs/reference.md).
struct ReferenceOptions {
    std::vector<std::string> configs;  // as for render
    ConfigOverrides overrides;         // --scene --frames --resolution --out --seed --exr
    int spp = 64;                      // indirect paths (and, with aa, camera rays) per pixel
    int bounces = 1;                   // diffuse bounces; 0 = direct light only
    bool aa = false;                   // jitter camera rays within the pixel
    std::string indirectLights = "all";  // all | primary (the GPU's choice)
    std::string bounceRange;           // MIN:MAX, either side may be empty (ReferenceSettings::bounceMin/Max)
    double indirectClamp = 0;          // ReferenceSettings::indirectClamp
    int threads = 0;                   // 0 = every core
};
int runReference(const ReferenceOptions& options);

// `vplpool compare A B`: image metrics between two images or two folders of
// frames (docs/reference.md). A run folder's frames are the files its
// run.json's output pattern names (a render's contact sheet is no frame);
// the frames both folders hold are compared, and those one side holds alone
// are counted in a note, or refused with `strict`. Returns 0 within the
// thresholds, 3 past one, 2 for bad input (missing file, size mismatch, no
// frame in both folders).
struct CompareOptions {
    std::string image, reference;
    std::optional<double> maxRelMse;  // per frame, on the EXRs
    std::optional<double> maxDe00;    // per frame mean CIEDE2000, on the PNGs
    std::string diff;                 // false-colour difference image (file) or folder of them
    bool strict = false;              // --strict: a frame in one folder only is bad input
};
int runCompare(const CompareOptions& options);
// `vplpool sweep CONFIG`: every mode across the grid of the config's sweep
// section, timed and measured against the reference (docs/accuracy.md).
struct SweepOptions {
    std::string config;
    ConfigOverrides overrides;  // --scene --frames --resolution --backend --out --seed
    std::optional<int> spp;     // replaces sweep.reference_spp
};
int runSweep(const SweepOptions& options);

// `vplpool chart`: the colour chart rendered by the reference and every GPU
// mode, scored per patch for every tone map (cli/colour_chart_run.h); the
// Markdown report on stdout, or written to --out.
struct ChartCommandOptions {
    std::string resolution = "144x96";
    int spp = 256;
    int vpls = 256;
    std::string backend;
    std::string out;  // "" = stdout
};
int runChart(const ChartCommandOptions& options);
int runGenerate(const std::string& name, const std::string& outPath);

// `vplpool farm task`: renders the task farm/farm.h names (farmTaskRender).
int runFarmTask(const std::string& jobFolder, std::optional<int> index);
int printVersion();

}  // namespace vpl::cli
