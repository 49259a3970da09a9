// `vplpool farm`: a sequence (or a batch of configs) split into tasks of a few
// frames each that a cluster runs in parallel (farm/job.h, docs/farm.md).
//   farm prepare  writes the job folder: tasks.json, task.sh, merge.sh
//   farm slurm    prepares and submits task.sh as a Slurm job array, merge.sh after it
//   farm task     renders one task (Slurm's or a Kubernetes Indexed Job's index)
//   farm merge    checks the chunks, puts their frames into the output folder, writes the statistics
#include "farm/farm.h"

#include "farm/job.h"
#include "farm/merge.h"
#include "io/sys/atomic_file.h"
#include "io/sys/folder_rules.h"
#include "io/sys/host_info.h"
#include "io/sys/subprocess.h"
#include "pipeline/sequence.h"
#include "pipeline/text.h"
#include "run/render_inputs.h"
#include "run/signal_stop.h"

#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <tuple>

namespace vpl {

namespace {

namespace fs = std::filesystem;

// A word for the shell: single-quoted, with any ' closed, escaped and reopened.
std::string shellQuoted(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string selfPath() {
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw RuntimeFailure("cannot tell where this vplpool binary is (/proc/self/exe): " + ec.message());
    return p.string();
}

void writeScript(const std::string& path, const std::string& text) {
    writeFileAtomic(path, text);
    if (::chmod(path.c_str(), 0755) != 0) throw RuntimeFailure("cannot make " + path + " executable");
}

std::string arrayScript(const FarmJob& job, const std::vector<std::string>& sbatch) {
    std::string s = "#!/bin/bash\n"
                    "# One task of the vplpool farm job in this folder (tasks.json) per array index:\n"
                    "#   sbatch task.sh                 every task (as `vplpool farm slurm` submitted it)\n"
                    "#   sbatch --array=3,7 task.sh     only tasks 3 and 7 again; then: sbatch merge.sh\n"
                    "# Outside Slurm, set the index yourself: JOB_COMPLETION_INDEX=3 ./task.sh\n";
    s += "#SBATCH --job-name=vplpool\n";
    s += "#SBATCH --array=0-" + std::to_string(job.tasks.size() - 1) + "\n";
    s += "#SBATCH --output=" + job.jobFolder + "/logs/task_%a.log\n";
    for (const auto& o : sbatch) s += "#SBATCH " + o + "\n";
    s += "exec " + shellQuoted(job.binary) + " farm task " + shellQuoted(job.jobFolder) + "\n";
    return s;
}

std::string mergeScript(const FarmJob& job, const std::vector<std::string>& sbatch) {
    std::string s = "#!/bin/bash\n"
                    "# The merge of the vplpool farm job in this folder: checks that every task is complete,\n"
                    "# then moves each config's frames into its output folder with the merged statistics.\n";
    s += "#SBATCH --job-name=vplpool-merge\n";
    s += "#SBATCH --output=" + job.jobFolder + "/logs/merge.log\n";
    for (const auto& o : sbatch) s += "#SBATCH " + o + "\n";
    s += "exec " + shellQuoted(job.binary) + " farm merge " + shellQuoted(job.jobFolder) + "\n";
    return s;
}

std::string sbatchOrThrow() {
    const std::string sbatch = findOnPath("sbatch");
    if (sbatch.empty())
        throw InputError(SourceLoc{"farm slurm"}, "needs Slurm's sbatch, which is not on PATH (on Debian: apt-get "
                                                  "install slurm-client); `vplpool farm prepare` writes the job "
                                                  "without submitting it");
    return sbatch;
}

// The job id sbatch --parsable prints: "ID" or "ID;CLUSTER".
std::string parsedJobId(const std::string& output) {
    std::string id = output.substr(0, output.find_first_of(";\n"));
    if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
        throw RuntimeFailure("sbatch printed no job id (it said '" + output + "')");
    return id;
}

std::string indexList(const std::vector<int>& tasks) {
    std::string s;
    for (int t : tasks) {
        if (!s.empty()) s += ',';
        s += std::to_string(t);
    }
    return s;
}

// Anything written into a script is one line of plain text: a control character (a newline
// above all) would end the #SBATCH header or run as a command of its own.
void refuseControlCharacters(const std::string& text, const SourceLoc& where) {
    const auto at = std::find_if(text.begin(), text.end(), [](char ch) { return (unsigned char)ch < 0x20 || ch == 0x7f; });
    if (at == text.end()) return;
    throw InputError(where, "'" + printableName(text) + "' holds a control character (" +
                                printableName(std::string(1, *at)) + "), which a line of the job's scripts cannot hold");
}

// Slurm's largest array: indices 0..MaxArraySize-1, from the cluster's configuration
// (`scontrol show config`), or Slurm's default of 1001 where that does not answer.
std::size_t slurmMaxArraySize(std::string& source) {
    source = "Slurm's default";
    const std::string scontrol = findOnPath("scontrol");
    if (scontrol.empty()) return 1001;
    const ProgramResult r = runProgram(scontrol, {"show", "config"}, &SignalStop::stopRequested);
    if (r.exitCode != 0) return 1001;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("MaxArraySize", 0) != 0) continue;
        const auto eq = line.find('=');
        if (eq == std::string::npos) break;
        const long long n = std::atoll(line.c_str() + eq + 1);
        if (n > 0) {
            source = "this cluster's MaxArraySize";
            return std::size_t(n);
        }
    }
    return 1001;
}

// Writes the job folder whole or not at all: everything is planned and checked first (every
// config as render checks it, the job folder against the scenes and output folders), then the
// files are written; a failure while writing removes what this call wrote. `maxTasks`: the
// most the scheduler takes (farm slurm: the cluster's MaxArraySize).
FarmJob prepareFarmJob(const FarmOptions& options, std::size_t maxTasks, const std::string& maxTasksSource) {
    const std::string folder = fs::absolute(options.jobFolder).lexically_normal().string();
    const SourceLoc jobWhere{"--job-dir"};
    // #SBATCH lines take no quoting: a path with white space in them would be cut there.
    refuseControlCharacters(folder, jobWhere);
    if (folder.find_first_of(" \t") != std::string::npos)
        throw InputError(jobWhere, "'" + folder + "' holds white space, which Slurm's #SBATCH lines "
                                   "cannot quote; give a folder without it");
    for (const std::string& o : options.sbatchOptions) {
        refuseControlCharacters(o, SourceLoc{"--sbatch"});
        if (o.find_first_of(" \t") != std::string::npos)
            throw InputError(SourceLoc{"--sbatch"}, "'" + o + "' holds white space, which an #SBATCH line cannot "
                                                    "quote; give the option without it");
    }
    const std::string binary = selfPath();
    refuseControlCharacters(binary, SourceLoc{"vplpool's path"});
    std::error_code ec;
    if (fs::exists(fs::symlink_status(folder + "/" + kFarmTasksName, ec)))
        throw InputError(jobWhere, folder + " holds a farm job already (" + kFarmTasksName +
                                       "): give another folder, or remove that one");
    // A job whose every task must fail is refused now, not on the nodes: each config is
    // loaded and checked as render checks it.
    std::vector<FolderUse> outputs;
    std::vector<std::string> sceneFiles;
    const FarmJob job = planFarmJob(options.configs, options.overrides, options.chunk, folder, binary,
                                    [&](const Config& cfg, const std::string&) {
                                        const std::optional<RenderInputs> inputs = loadRenderInputs(cfg);
                                        if (!inputs) throw RuntimeFailure("interrupted while checking the configs");
                                        sceneFiles.insert(sceneFiles.end(), inputs->scene.sourceFiles.begin(),
                                                          inputs->scene.sourceFiles.end());
                                        outputs.push_back(FolderUse{cfg.output.folder, cfg.output.folderWhere,
                                                                    "output folder"});
                                    });
    if (job.tasks.size() > maxTasks)
        throw InputError(SourceLoc{"--chunk"}, "the job has " + std::to_string(job.tasks.size()) + " tasks, and " +
                                                   maxTasksSource + " allows an array of " + std::to_string(maxTasks) +
                                                   " at most: give a larger --chunk, or raise MaxArraySize in "
                                                   "slurm.conf");
    checkFolderToWrite(FolderUse{folder, jobWhere, "job folder"}, sceneFiles, "a scene of the job reads", outputs);
    const std::string taskScript = arrayScript(job, options.sbatchOptions);
    const std::string mergeText = mergeScript(job, options.sbatchOptions);
    const std::string tasksJson = farmJobJson(job);

    const bool folderWasThere = fs::exists(fs::symlink_status(folder, ec));
    const bool logsWereThere = fs::exists(fs::symlink_status(folder + "/logs", ec));
    std::vector<std::string> written;
    try {
        ensureWritableFolder(folder);
        ensureWritableFolder(folder + "/logs");
        for (const auto& [name, text, script] :
             {std::tuple{"task.sh", &taskScript, true}, std::tuple{"merge.sh", &mergeText, true},
              std::tuple{kFarmTasksName, &tasksJson, false}}) {
            const std::string path = folder + "/" + name;
            if (script) writeScript(path, *text);
            else writeFileAtomic(path, *text);
            written.push_back(path);
        }
    } catch (...) {
        for (const std::string& path : written) fs::remove(path, ec);
        if (!logsWereThere) fs::remove(folder + "/logs", ec);  // only when empty
        if (!folderWasThere) fs::remove(folder, ec);
        throw;
    }
    for (std::size_t c = 0; c < job.configs.size(); ++c) {
        int n = 0;
        for (const FarmTask& t : job.tasks) n += t.config == int(c);
        std::fprintf(stderr, "vplpool: %s: frames %s in %d tasks of up to %d frames, into %s\n",
                     job.configs[c].config.empty() ? "the default config" : job.configs[c].config.c_str(),
                     job.configs[c].frames.c_str(), n, job.chunk, job.configs[c].outputFolder.c_str());
    }
    std::fprintf(stderr, "vplpool: wrote the job (%zu tasks) to %s\n", job.tasks.size(), folder.c_str());
    if (job.tasks.size() > 1001)
        std::fprintf(stderr, "vplpool: note: Slurm's MaxArraySize is 1001 by default (indices 0-1000); this job's "
                             "%zu tasks need a cluster that allows more (`farm slurm` checks)\n",
                     job.tasks.size());
    return job;
}

}  // namespace

int runFarmPrepare(const FarmOptions& options) {
    const FarmJob job = prepareFarmJob(options, kMaxFarmTasks, "a job");
    std::fprintf(stderr,
                 "vplpool: run task i with `%s/task.sh` and JOB_COMPLETION_INDEX=i (or SLURM_ARRAY_TASK_ID=i), i = 0..%zu; "
                 "then %s/merge.sh\n",
                 job.jobFolder.c_str(), job.tasks.size() - 1, job.jobFolder.c_str());
    return 0;
}

int runFarmSlurm(const FarmOptions& options) {
    const std::string sbatch = sbatchOrThrow();
    const SignalStop signals;  // Ctrl-C while waiting ends the wait, not the submitted jobs
    std::string maxSource;
    const std::size_t maxArray = slurmMaxArraySize(maxSource);
    const FarmJob job = prepareFarmJob(options, std::min(maxArray, kMaxFarmTasks), maxSource);
    const ProgramResult array = runProgram(sbatch, {"--parsable", job.jobFolder + "/task.sh"}, &SignalStop::stopRequested);
    if (array.stopped) return SignalStop::endBySignal(SignalStop::signal());
    if (array.exitCode != 0)
        throw RuntimeFailure("sbatch refused " + job.jobFolder + "/task.sh (exit " + std::to_string(array.exitCode) + ")");
    const std::string arrayId = parsedJobId(array.output);
    std::fprintf(stderr, "vplpool: submitted job array %s (%zu tasks)\n", arrayId.c_str(), job.tasks.size());
    const ProgramResult merge = runProgram(
        sbatch, {"--parsable", "--dependency=afterany:" + arrayId, job.jobFolder + "/merge.sh"}, &SignalStop::stopRequested);
    if (merge.stopped) return SignalStop::endBySignal(SignalStop::signal());
    if (merge.exitCode != 0)
        throw RuntimeFailure("sbatch refused " + job.jobFolder + "/merge.sh (exit " + std::to_string(merge.exitCode) +
                             "); the tasks run: merge later with `vplpool farm merge " + job.jobFolder + "`");
    const std::string mergeId = parsedJobId(merge.output);
    if (options.wait) {
        // squeue, not sbatch --wait, which polls ever more slowly (10-42 s late on jobs of
        // seconds here): every 0.5 s at first, every 10 s at most, while the merge is queued or runs.
        const std::string squeue = findOnPath("squeue");
        if (squeue.empty()) throw RuntimeFailure("--wait needs Slurm's squeue, which is not on PATH");
        std::fprintf(stderr, "vplpool: waiting for merge job %s, after every task (--wait)\n", mergeId.c_str());
        for (double pause = 0.5;; pause = std::min(pause * 1.2, 10.0)) {
            const ProgramResult q = runProgram(squeue, {"-h", "-j", mergeId, "-t", "PD,CF,R,CG,S,RQ,RS", "-o", "%i"},
                                               &SignalStop::stopRequested);
            if (q.exitCode == 0 && q.output.find_first_not_of(" \n") == std::string::npos) break;
            if (SignalStop::stopRequested()) return SignalStop::endBySignal(SignalStop::signal());
            ::usleep(useconds_t(pause * 1e6));
        }
        // What the merge left is the answer, whatever Slurm still remembers of the job.
        bool merged = true;
        for (int c = 0; c < int(job.configs.size()); ++c) merged = merged && mergedByJob(job, c);
        std::fprintf(stderr, "vplpool: merge job %s ended: %s; its log: %s/logs/merge.log\n", mergeId.c_str(),
                     merged ? "every config merged" : "not every config merged", job.jobFolder.c_str());
        return merged ? 0 : 1;
    }
    std::fprintf(stderr, "vplpool: submitted merge job %s, after the array; logs in %s/logs\n", mergeId.c_str(),
                 job.jobFolder.c_str());
    return 0;
}

std::optional<FarmTaskRender> farmTaskRender(const std::string& jobFolder, std::optional<int> index) {
    const FarmJob job = readFarmJob(jobFolder);
    if (!index) {
        for (const char* var : {"SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"}) {
            const char* v = std::getenv(var);
            if (!v || !*v) continue;
            char* end = nullptr;
            const long n = std::strtol(v, &end, 10);
            if (*end != '\0' || n < 0 || n > 1000000000)
                throw InputError(SourceLoc{var}, std::string("expected a task index, got '") + v + "'");
            index = int(n);
            break;
        }
        if (!index)
            throw InputError(SourceLoc{"farm task"}, "needs a task index: an argument, SLURM_ARRAY_TASK_ID (Slurm) or "
                                                     "JOB_COMPLETION_INDEX (a Kubernetes Indexed Job)");
    }
    if (*index < 0 || *index >= int(job.tasks.size()))
        throw InputError(SourceLoc{"farm task"}, "task " + std::to_string(*index) + " is not in " + jobFolder + " (tasks 0-" +
                                                     std::to_string(job.tasks.size() - 1) + ")");
    const FarmTask& t = job.tasks[std::size_t(*index)];
    const FarmConfig& c = job.configs[std::size_t(t.config)];
    jobConfig(job, t.config);  // the task's folder is its config's own, as its frames give it
    if (mergedByJob(job, t.config)) {
        std::fprintf(stderr, "vplpool: task %d: its config is merged into %s already; nothing to render\n", *index,
                     c.outputFolder.c_str());
        return std::nullopt;
    }
    if (mergeUnfinished(job, t.config))
        throw InputError(SourceLoc{c.outputFolder}, "a merge of this config into it was committed and did not end: "
                                                    "finish it with `vplpool farm merge " + job.jobFolder + "`");
    std::fprintf(stderr, "vplpool: task %d of %zu: frames %s of %s\n", *index, job.tasks.size(), t.frames.c_str(),
                 c.config.empty() ? "the default config" : c.config.c_str());
    return FarmTaskRender{c.config, taskOverrides(job, t)};
}

int runFarmMerge(const std::string& jobFolder) {
    const FarmJob job = readFarmJob(jobFolder);
    MergeWaiting waiting;
    int failed = 0;
    bool anyRuntimeFailure = false;
    for (int c = 0; c < int(job.configs.size()); ++c) {
        // One config's trouble does not keep the others from merging.
        try {
            const MergeWaiting w = mergeConfig(job, c);
            waiting.resubmit.insert(waiting.resubmit.end(), w.resubmit.begin(), w.resubmit.end());
            waiting.running.insert(waiting.running.end(), w.running.begin(), w.running.end());
        } catch (const InputError& e) {
            std::fprintf(stderr, "vplpool: error: %s\n", e.what());
            ++failed;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vplpool: failed: %s\n", e.what());
            ++failed;
            anyRuntimeFailure = true;
        }
    }
    if (!waiting.running.empty())
        std::fprintf(stderr, "vplpool: %zu tasks are still running (%s): merge again when they have ended\n",
                     waiting.running.size(), indexList(waiting.running).c_str());
    if (!waiting.resubmit.empty())
        std::fprintf(stderr,
                     "vplpool: %zu tasks are not complete: resubmit them with `sbatch --array=%s %s/task.sh` (or run "
                     "`vplpool farm task %s INDEX`), then merge again\n",
                     waiting.resubmit.size(), indexList(waiting.resubmit).c_str(), job.jobFolder.c_str(),
                     job.jobFolder.c_str());
    if (failed && !anyRuntimeFailure && waiting.empty()) return 2;  // bad input alone
    return waiting.empty() && failed == 0 ? 0 : 1;
}

}  // namespace vpl
