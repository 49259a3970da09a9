#pragma once
// `vplpool farm` (farm/job.h, docs/farm.md). prepare writes the job folder
// (tasks.json, task.sh, merge.sh); slurm prepares it and submits task.sh as a
// job array and merge.sh to run after it; task renders one task (its index from
// the argument, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX); merge moves the
// complete chunks into each config's output folder with the statistics of the
// whole sequence (exit 1 naming the tasks to resubmit while some are not).
// Each returns the process exit code, as the commands do (cli/commands.h).
#include "run/config_overrides.h"

#include <optional>
#include <string>
#include <vector>

namespace vpl {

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
int runFarmMerge(const std::string& jobFolder);

// What `farm task` renders: one config (empty: the default one) with the job's
// overrides for the task's frames and folder, resumed (a task run again
// continues where it stopped). nullopt, having said so, when the task's config
// is merged already and there is nothing to render. The render itself is the
// caller's (cli/farm_command.cpp runs `render` with it).
struct FarmTaskRender {
    std::string config;
    ConfigOverrides overrides;
};
std::optional<FarmTaskRender> farmTaskRender(const std::string& jobFolder, std::optional<int> index);

}  // namespace vpl
