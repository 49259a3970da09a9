#pragma once
// Sub-commands of the vplpool binary. Each returns the process exit code:
// 0 success, 2 bad input or usage, 1 any other failure. Errors are thrown as
// vpl::InputError / vpl::RuntimeFailure and turned into messages in main.cpp.
#include "cli/config_overrides.h"
#include "cli/golden_check.h"
#include "io/folder_rules.h"
#include "io/ocio_display.h"
#include "pipeline/config.h"

#include <functional>
#include <map>
#include <memory>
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
inline constexpr int kExitPastThreshold = 3;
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

// `vplpool farm` (cli/farm_job.h, docs/farm.md). prepare writes the job folder
// (tasks.json, task.sh, merge.sh); slurm prepares it and submits task.sh as a
// job array and merge.sh to run after it; task renders one task (its index from
// the argument, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX); merge moves the
// complete chunks into each config's output folder with the statistics of the
// whole sequence (exit 1 naming the tasks to resubmit while some are not).
struct FarmOptions {
    std::vector<std::string> configs;   // as for render
    ConfigOverrides overrides;          // render's
    int chunk = 12;                     // frames per task
    std::string jobFolder = "vplpool-farm";
    std::vector<std::string> sbatchOptions;  // --sbatch: more #SBATCH lines for both scripts
    bool wait = false;                  // slurm --wait: until the merge job ends, exit by its status
};
int runFarmPrepare(const FarmOptions& options);
int runFarmSlurm(const FarmOptions& options);
int runFarmTask(const std::string& jobFolder, std::optional<int> index);
int runFarmMerge(const std::string& jobFolder);
int printVersion();

// SIGINT and SIGTERM for commands that write frame sequences. While a
// SignalStop lives, the first signal only sets a flag (the command finishes
// the frame in progress, writes its statistics and run.json, then stops:
// pass stopRequested() to runSequence and check it between batch items); a
// second one removes the temporary files being written and ends the process
// at once. A signal ignored when the scope opened (nohup) stays ignored.
class SignalStop {
public:
    SignalStop();   // installs the handlers; resets the flag
    ~SignalStop();  // restores the previous handlers
    SignalStop(const SignalStop&) = delete;
    SignalStop& operator=(const SignalStop&) = delete;

    static bool stopRequested();  // async-signal-safe flag read
    static int signal();          // 0, or the first signal received
    // Ends the process by `sig` with its default action, as a shell expects of
    // a program stopped by Ctrl-C (so a shell loop around it stops too).
    // Returns 128 + sig only when the process survives that.
    static int endBySignal(int sig);
};

// The config's scene, loaded and checked against the config's frames
// (validateConfigAgainstScene) before any output exists, its warnings
// printed. A long range says it is being checked (from 200,000 frames on);
// a SIGINT/SIGTERM while checking gives nullopt, having said so.
std::optional<Scene> loadCheckedScene(const Config& cfg);

// What a GPU render reads, loaded and checked once, by every command that plans
// one (render before it starts GL, plan, farm prepare for each config): the
// scene, loaded and checked against the frames (loadCheckedScene), at most one
// volume (refuseVolumesOnGpu), the frame's buffers within the memory budget
// (checkRenderFits without the device's limits, which render checks again once
// its context is up), and the OpenColorIO display/view, built. Throws
// InputError at the setting's place; nullopt when a signal stopped the check.
struct RenderInputs {
    Scene scene;
    std::unique_ptr<OcioDisplay> ocio;  // null without render.ocio
};
std::optional<RenderInputs> loadRenderInputs(const Config& cfg);

// The GPU renderer renders one volume (docs/volumes.md): a config with more
// is refused for `render` and `sweep` (InputError at its second volume) rather
// than rendered without some of its media. `reference` renders them all.
void refuseVolumesOnGpu(const Config& cfg);

// "SIGINT", "SIGTERM" or "a signal", for messages and run.json.
const char* signalName(int sig);

// What one config's run did: whether it reached its last frame (false: a
// signal stopped it part way) and how many frames it wrote.
struct RunOutcome {
    bool finished = true;
    int framesWritten = 0;
    bool checkPassed = true;  // render --check-against: every frame within the thresholds
};

// Runs `one` for each config of a batch (an empty list: one run with the
// default config) while a SignalStop is held: keeps going past a config that
// fails (a single config's error is thrown instead); after SIGINT/SIGTERM
// starts no further config. A batch of several ends with a summary: configs,
// frames written, time, and each failure with its reason, each config not
// started. `what` names the runs in messages ("renders"). Returns the exit
// code: 0, 2 when every failure was bad input, 1 otherwise, 3
// (kExitPastThreshold) when all ran but a check failed; a signal ends the
// process by it.
int runBatch(const std::vector<std::string>& configs, const char* what,
             const std::function<RunOutcome(const std::string& configPath)>& one);

// The output folders of a batch. open() readies one config's folder right
// before its first file is written (a config that failed earlier wrote
// nothing and holds no folder), and refuses with an InputError at what chose
// the folder (the config's output.folder, --out, --scene, or the file), the
// batch going on with the next config:
// - a folder an earlier config of the batch writes into, since this config
//   would overwrite that one's frames;
// - a folder that holds a file the scene reads (`sceneFiles`: the glTF, its
//   buffers and images), which the run's outputs could overwrite, or that is,
//   contains or lies inside a folder of `apart` (io/folder_rules.h);
// - a folder another vplpool process is writing into: each folder is locked
//   (flock on its .vplpool.lock, which holds the writer's PID) until this
//   OutputFolders ends, so a second render or reference into it is refused.
// Then the folder is made and checked writable (RuntimeFailure otherwise);
// temporary files of this program's outputs (isOwnOutputName) that a killed
// run left are removed; frame files of an earlier run that this one will not overwrite are
// named in a warning: they stay, but run.json and the statistics describe this run.
// The PID of the vplpool process holding `folder`'s lock (as text, "unknown"
// when the lock file holds none), or nullopt when none does.
std::optional<std::string> folderLockHolder(const std::string& folder);

class OutputFolders {
public:
    OutputFolders() = default;
    ~OutputFolders();  // releases the locks
    OutputFolders(const OutputFolders&) = delete;
    OutputFolders& operator=(const OutputFolders&) = delete;

    // `apart`: folders this config's output folder must keep apart from (io/folder_rules.h rule 2),
    // such as the goldens of --check-against.
    void open(const Config& cfg, const std::string& configPath, const std::vector<std::string>& sceneFiles,
              const std::vector<FolderUse>& apart = {});
    // open()'s refusals without its effects (nothing is made or locked), for a
    // command to call before it spends time on a probe or on metering.
    void check(const Config& cfg, const std::vector<std::string>& sceneFiles,
               const std::vector<FolderUse>& apart = {}) const;

private:
    std::map<std::string, std::string> owners_;  // folder (canonical) -> the config that writes there
    std::vector<int> locks_;                     // open descriptors of the folders' lock files
};

}  // namespace vpl::cli
