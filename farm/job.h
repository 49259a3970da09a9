#pragma once
// A farm job (docs/farm.md): configs split into tasks of a few frames each,
// written once into a job folder as tasks.json, which every task and the merge
// read back. Each task renders its chunk of one config into a folder of its own
// under the config's output folder (chunks/frames_A-B), as `render --resume`
// would, so a task that ran before continues where it stopped; pooled mode
// steps its pool from the sequence's first frame (FrameRange::origin), so every
// chunk's frames are the sequential run's. The merge moves them into the output
// folder and writes the statistics and run.json of the whole sequence.
#include "run/config_overrides.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vpl {

// Its file in the job folder.
inline constexpr const char* kFarmTasksName = "tasks.json";

// The most tasks one job holds. Kubernetes Indexed Jobs take up to 100,000
// completions; Slurm's MaxArraySize is 1001 by default (indices 0-1000), which
// `farm slurm` checks against the cluster's own value before it writes anything.
inline constexpr std::size_t kMaxFarmTasks = 100000;
// A tasks.json this program writes for kMaxFarmTasks tasks is some 30 MiB.
inline constexpr std::uint64_t kMaxFarmJobBytes = std::uint64_t(64) << 20;

struct FarmConfig {
    std::string config;         // the config file (absolute), or "" for --scene alone / the default config
    ConfigOverrides overrides;  // the command line's, --frames and --out included
    std::string outputFolder;   // where the merged sequence goes (absolute)
    std::string frames;         // the sequence's frames, as run.json records them (frameSelectionSpec)
    int sequenceStart = 0;      // its frames.sequenceStart(), which every chunk keeps
};

struct FarmTask {
    int config = 0;       // index into FarmJob::configs
    std::string frames;   // the chunk's frames: a selection in --frames' syntax
    std::string folder;   // where the chunk renders (absolute): outputFolder/chunks/frames_A-B
    int firstFrame = 0, lastFrame = 0;
};

struct FarmJob {
    std::string jobFolder;  // absolute
    std::string binary;     // the vplpool that wrote it, which the scripts run (absolute)
    int chunk = 0;          // frames per task
    std::vector<FarmConfig> configs;
    std::vector<FarmTask> tasks;
};

// The frames (written frames, in order) split into consecutive chunks of at
// most `chunk` frames, each as a range: start, end and the frames it writes.
std::vector<FrameRange> splitFrames(const FrameRange& frames, int chunk);

// The job for `configs` (an empty list: --scene alone or the default config)
// with `overrides` on each: every config read as `render` reads it (InputError
// at the config's place), the tasks made. Refuses two configs with one output
// folder, a chunk < 1, and more than kMaxFarmTasks tasks (counted before any
// is made). `check`, when given, is called with each config as it is planned
// (farm prepare loads and checks what each would render).
FarmJob planFarmJob(const std::vector<std::string>& configs, const ConfigOverrides& overrides, int chunk,
                    const std::string& jobFolder, const std::string& binary,
                    const std::function<void(const Config&, const std::string& path)>& check = {});

// The tasks of config `configIndex` (its output folder `outputFolder`, its
// frames `frames`) in chunks of `chunk`: each chunk's folder is
// outputFolder/chunks/frames_A-B, derived here and nowhere else.
std::vector<FarmTask> tasksOfConfig(int configIndex, const std::string& outputFolder, const FrameRange& frames,
                                    int chunk);

// Config `c` of the job as a task or the merge renders it, checked against
// what the job says of it: its output folder, its frames and its tasks (folders
// included) must be the ones the config gives now. Throws InputError at
// tasks.json naming the first difference (an edited job file, or a config
// edited since the job was prepared: prepare it again).
Config jobConfig(const FarmJob& job, int c);

// What task `t` renders: its config's command line, the chunk's frames and
// folder in place of --frames and --out, and the sequence's first frame kept.
ConfigOverrides taskOverrides(const FarmJob& job, const FarmTask& t);

// tasks.json, and back. readFarmJob throws InputError naming the file (and
// the JSON path of a bad value) for a file this program did not write: not a
// regular file, over kMaxFarmJobBytes, not JSON, values of the wrong type, no
// configs or no tasks, a task of a config it does not list.
std::string farmJobJson(const FarmJob& job);
FarmJob readFarmJob(const std::string& jobFolder);

// ConfigOverrides as a JSON object, and back (the keys are the fields' names);
// overridesFromJson throws InputError at `where` and the member's JSON path.
nlohmann::json overridesJson(const ConfigOverrides& o);
ConfigOverrides overridesFromJson(const nlohmann::json& j, const std::string& where);

}  // namespace vpl
