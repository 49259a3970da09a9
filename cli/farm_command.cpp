// `vplpool farm`: a sequence (or a batch of configs) split into tasks of a few
// frames each that a cluster runs in parallel (cli/farm_job.h, docs/farm.md).
//   farm prepare  writes the job folder: tasks.json, task.sh, merge.sh
//   farm slurm    prepares and submits task.sh as a Slurm job array, merge.sh after it
//   farm task     renders one task (Slurm's or a Kubernetes Indexed Job's index)
//   farm merge    checks the chunks, puts their frames into the output folder, writes the statistics
#include "cli/commands.h"
#include "cli/config_json.h"
#include "cli/farm_job.h"
#include "cli/run_summary.h"

#include "io/atomic_file.h"
#include "io/host_info.h"
#include "io/run_folder.h"
#include "io/subprocess.h"
#include "pipeline/sequence.h"

#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace vpl::cli {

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

nlohmann::json readJsonFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return nlohmann::json();
    std::stringstream text;
    text << in.rdbuf();
    return nlohmann::json::parse(text.str(), nullptr, false);
}

// The output folder's run.json, when this job's merge wrote it.
bool mergedByJob(const FarmConfig& c, const FarmJob& job) {
    const nlohmann::json run = readJsonFile(c.outputFolder + "/run.json");
    return run.is_object() && run.value("status", "") == "complete" && run.contains("farm") &&
           run["farm"].value("job_folder", "") == job.jobFolder;
}

// What must be equal in every chunk's run.json for the chunks to be one sequence.
nlohmann::json chunkIdentity(nlohmann::json run) {
    nlohmann::json id;
    for (const char* key : {"vplpool_version", "build_type", "backend", "gl_renderer", "gl_version", "scene_fingerprint",
                            "resolved_config", "effects"})
        if (run.contains(key)) id[key] = run[key];
    if (id.contains("resolved_config")) {
        id["resolved_config"].erase("frames");
        if (id["resolved_config"].contains("output")) id["resolved_config"]["output"].erase("folder");
    }
    return id;
}

// The first place two identities differ, as "/json/pointer: A vs B".
std::string firstDifference(const nlohmann::json& a, const nlohmann::json& b) {
    for (const auto& op : nlohmann::json::diff(a, b)) {
        const std::string path = op.value("path", "");
        const nlohmann::json::json_pointer ptr(path);
        const std::string was = a.contains(ptr) ? a.at(ptr).dump() : "(none)";
        const std::string now = b.contains(ptr) ? b.at(ptr).dump() : "(none)";
        return path + ": " + was + " vs " + now;
    }
    return "";
}

std::string indexList(const std::vector<int>& tasks) {
    std::string s;
    for (int t : tasks) s += (s.empty() ? "" : ",") + std::to_string(t);
    return s;
}

// Merges config `c` of the job; returns the tasks that keep it from merging (empty: merged).
std::vector<int> mergeConfig(const FarmJob& job, int c) {
    const FarmConfig& fc = job.configs[std::size_t(c)];
    const std::string name = fc.config.empty() ? "the default config" : fc.config;
    if (mergedByJob(fc, job)) {
        std::fprintf(stderr, "vplpool: %s: already merged into %s\n", name.c_str(), fc.outputFolder.c_str());
        return {};
    }
    Config cfg = configFromCommandLine(fc.config, fc.overrides);
    cfg.output.folder = fc.outputFolder;
    cfg.frames.origin = fc.sequenceStart;  // as the tasks had it

    // Every chunk is checked, files included, before anything is moved: a merge either
    // changes nothing in the output folder or leaves the whole sequence there.
    std::vector<int> waiting;
    std::vector<const FarmTask*> tasks;
    std::vector<nlohmann::json> runs;
    std::vector<FrameStats> rows;
    for (std::size_t i = 0; i < job.tasks.size(); ++i) {
        const FarmTask& t = job.tasks[i];
        if (t.config != c) continue;
        const nlohmann::json run = readJsonFile(t.folder + "/run.json");
        std::string why;
        if (run.is_null()) why = "not run yet (no " + t.folder + "/run.json)";
        else if (!run.is_object()) why = t.folder + "/run.json is not JSON";
        else if (run.value("status", "") != "complete")
            why = "status " + run.value("status", std::string("?")) +
                  (run.contains("error") ? ": " + run["error"].get<std::string>() : std::string());
        std::vector<FrameStats> chunkRows;
        if (why.empty()) {
            chunkRows = readStatsJsonl(t.folder + "/stats.jsonl");
            for (const FrameStats& r : chunkRows)
                for (const std::string& file : frameFileNames(cfg.output, r.frame)) {
                    std::error_code ec;
                    if (why.empty() && !fs::is_regular_file(t.folder + "/" + file, ec))
                        why = "its run.json says complete, but " + file + " is missing (the task renders it again)";
                }
        }
        if (!why.empty()) {
            std::fprintf(stderr, "vplpool: %s: task %zu (frames %s) is not complete: %s\n", name.c_str(), i,
                         t.frames.c_str(), why.c_str());
            waiting.push_back(int(i));
            continue;
        }
        tasks.push_back(&t);
        runs.push_back(run);
        rows.insert(rows.end(), chunkRows.begin(), chunkRows.end());
    }
    if (!waiting.empty()) return waiting;
    // Frames from another renderer, build or config would not be one sequence.
    const nlohmann::json identity = chunkIdentity(runs.front());
    for (std::size_t k = 1; k < runs.size(); ++k) {
        const std::string diff = firstDifference(identity, chunkIdentity(runs[k]));
        if (!diff.empty())
            throw RuntimeFailure(name + ": the chunk in " + tasks[k]->folder + " was not rendered as the one in " +
                                 tasks.front()->folder + " was (" + diff +
                                 "): its frames would not continue the sequence; render both on the same kind of "
                                 "node (`sbatch --constraint`), or delete one and resubmit its task");
    }
    if (int(rows.size()) != cfg.frames.count())
        throw RuntimeFailure(name + ": the chunks list " + std::to_string(rows.size()) + " frames, the sequence has " +
                             std::to_string(cfg.frames.count()));
    for (int i = 0; i < cfg.frames.count(); ++i)
        if (rows[std::size_t(i)].frame != cfg.frames.at(i))
            throw RuntimeFailure(name + ": the chunks' statistics list frame " + std::to_string(rows[std::size_t(i)].frame) +
                                 " where the sequence has frame " + std::to_string(cfg.frames.at(i)));

    OutputFolders folders;  // locks the output folder for the merge
    folders.open(cfg, fc.config, {});
    // Each frame file is linked into the output folder under a temporary name and renamed
    // over its place (atomic, no copy); the chunk keeps its own until the merge is done, so
    // a merge stopped part way runs again from whole chunks.
    std::size_t row = 0;
    for (const FarmTask* t : tasks)
        for (; row < rows.size() && rows[row].frame <= t->lastFrame; ++row)
            for (const std::string& file : frameFileNames(cfg.output, rows[row].frame)) {
                const std::string from = t->folder + "/" + file, to = fc.outputFolder + "/" + file;
                const std::string tmp = to + ".tmp-" + std::to_string(::getpid());  // as atomic writes name theirs
                std::error_code ec;
                fs::remove(tmp, ec);
                fs::create_hard_link(from, tmp, ec);
                if (ec) fs::copy_file(from, tmp, ec);  // a file system without hard links
                if (!ec) fs::rename(tmp, to, ec);
                if (ec) {
                    std::error_code ignored;
                    fs::remove(tmp, ignored);
                    throw RuntimeFailure("cannot put " + from + " in " + fc.outputFolder + ": " + ec.message());
                }
            }
    std::vector<std::string> passNames;
    for (const auto& [pass, ms] : rows.front().passMs) passNames.push_back(pass);
    writeStatsFiles(fc.outputFolder, passNames, rows);

    nlohmann::json run = runs.front();
    run["resolved_config"]["frames"] = configJson(cfg)["frames"];
    run["resolved_config"]["output"]["folder"] = fc.outputFolder;
    for (const char* key : {"effect_plan", "resumed_frames", "replayed_frames", "replay_seconds", "stepped_frames",
                            "step_seconds", "signal", "error"})
        run.erase(key);
    double wall = 0;
    nlohmann::json chunks = nlohmann::json::array();
    for (std::size_t k = 0; k < tasks.size(); ++k) {
        const nlohmann::json& r = runs[k];
        wall += r.value("wall_seconds", 0.0);
        nlohmann::json chunk = {{"frames", tasks[k]->frames}, {"wall_seconds", r.value("wall_seconds", 0.0)}};
        for (const char* key : {"stepped_frames", "step_seconds", "replayed_frames", "replay_seconds"})
            if (r.contains(key)) chunk[key] = r[key];
        chunks.push_back(chunk);
    }
    run["status"] = "complete";
    run["frames_written"] = rows.size();
    run["wall_seconds"] = wall;  // summed over the tasks: the node time, not the time it took
    run["farm"] = {{"job_folder", job.jobFolder}, {"chunk", job.chunk}, {"tasks", chunks}};
    writeFileAtomic(fc.outputFolder + "/run.json", run.dump(2) + "\n");
    const std::string sheet = cfg.output.png ? writeContactSheet(cfg) : std::string();
    writeReport(cfg, fc.config, run, rows, sheet);
    for (const FarmTask* t : tasks) fs::remove_all(t->folder);
    std::error_code ec;
    fs::remove(fc.outputFolder + "/chunks", ec);  // only when empty
    std::fprintf(stderr, "vplpool: %s: merged %zu frames from %zu tasks into %s\n", name.c_str(), rows.size(),
                 tasks.size(), fc.outputFolder.c_str());
    return {};
}

FarmJob prepareFarmJob(const FarmOptions& options) {
    const std::string folder = fs::absolute(options.jobFolder).lexically_normal().string();
    // #SBATCH lines take no quoting: a path with white space in them would be cut there.
    if (folder.find_first_of(" \t\n") != std::string::npos)
        throw InputError(SourceLoc{"--job-dir"}, "'" + folder + "' holds white space, which Slurm's #SBATCH lines "
                                                     "cannot quote; give a folder without it");
    std::error_code ec;
    if (fs::exists(folder + "/" + kFarmTasksName, ec))
        throw InputError(SourceLoc{"--job-dir"}, folder + " holds a farm job already (" + kFarmTasksName +
                                                     "): give another folder, or remove that one");
    const FarmJob job = planFarmJob(options.configs, options.overrides, options.chunk, folder, selfPath());
    ensureWritableFolder(folder);
    ensureWritableFolder(folder + "/logs");
    writeScript(folder + "/task.sh", arrayScript(job, options.sbatchOptions));
    writeScript(folder + "/merge.sh", mergeScript(job, options.sbatchOptions));
    writeFileAtomic(folder + "/" + kFarmTasksName, farmJobJson(job));
    for (const FarmConfig& c : job.configs) {
        int n = 0;
        for (const FarmTask& t : job.tasks) n += &job.configs[std::size_t(t.config)] == &c;
        std::fprintf(stderr, "vplpool: %s: frames %s in %d tasks of up to %d frames, into %s\n",
                     c.config.empty() ? "the default config" : c.config.c_str(), c.frames.c_str(), n, job.chunk,
                     c.outputFolder.c_str());
    }
    std::fprintf(stderr, "vplpool: wrote the job (%zu tasks) to %s\n", job.tasks.size(), folder.c_str());
    return job;
}

}  // namespace

int runFarmPrepare(const FarmOptions& options) {
    const FarmJob job = prepareFarmJob(options);
    std::fprintf(stderr,
                 "vplpool: run task i with `%s/task.sh` and JOB_COMPLETION_INDEX=i (or SLURM_ARRAY_TASK_ID=i), i = 0..%zu; "
                 "then %s/merge.sh\n",
                 job.jobFolder.c_str(), job.tasks.size() - 1, job.jobFolder.c_str());
    return 0;
}

int runFarmSlurm(const FarmOptions& options) {
    const std::string sbatch = sbatchOrThrow();
    const SignalStop signals;  // Ctrl-C while waiting ends the wait, not the submitted jobs
    const FarmJob job = prepareFarmJob(options);
    const ProgramResult array = runProgram(sbatch, {"--parsable", job.jobFolder + "/task.sh"});
    if (array.exitCode != 0)
        throw RuntimeFailure("sbatch refused " + job.jobFolder + "/task.sh (exit " + std::to_string(array.exitCode) + ")");
    const std::string arrayId = parsedJobId(array.output);
    std::fprintf(stderr, "vplpool: submitted job array %s (%zu tasks)\n", arrayId.c_str(), job.tasks.size());
    const ProgramResult merge =
        runProgram(sbatch, {"--parsable", "--dependency=afterany:" + arrayId, job.jobFolder + "/merge.sh"});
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
            const ProgramResult q = runProgram(squeue, {"-h", "-j", mergeId, "-t", "PD,CF,R,CG,S,RQ,RS", "-o", "%i"});
            if (q.exitCode == 0 && q.output.find_first_not_of(" \n") == std::string::npos) break;
            if (SignalStop::stopRequested()) return SignalStop::endBySignal(SignalStop::signal());
            ::usleep(useconds_t(pause * 1e6));
        }
        // What the merge left is the answer, whatever Slurm still remembers of the job.
        bool merged = true;
        for (const FarmConfig& c : job.configs) merged = merged && mergedByJob(c, job);
        std::fprintf(stderr, "vplpool: merge job %s ended: %s; its log: %s/logs/merge.log\n", mergeId.c_str(),
                     merged ? "every config merged" : "not every config merged", job.jobFolder.c_str());
        return merged ? 0 : 1;
    }
    std::fprintf(stderr, "vplpool: submitted merge job %s, after the array; logs in %s/logs\n", mergeId.c_str(),
                 job.jobFolder.c_str());
    return 0;
}

int runFarmTask(const std::string& jobFolder, std::optional<int> index) {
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
    if (mergedByJob(c, job)) {
        std::fprintf(stderr, "vplpool: task %d: its config is merged into %s already; nothing to render\n", *index,
                     c.outputFolder.c_str());
        return 0;
    }
    std::fprintf(stderr, "vplpool: task %d of %zu: frames %s of %s\n", *index, job.tasks.size(), t.frames.c_str(),
                 c.config.empty() ? "the default config" : c.config.c_str());
    RenderOptions render;
    if (!c.config.empty()) render.configs = {c.config};
    render.overrides = taskOverrides(job, t);
    render.resume = true;  // a task run again continues where it stopped
    return runRender(render);
}

int runFarmMerge(const std::string& jobFolder) {
    const FarmJob job = readFarmJob(jobFolder);
    std::vector<int> waiting;
    int failed = 0;
    for (int c = 0; c < int(job.configs.size()); ++c) {
        try {
            const std::vector<int> w = mergeConfig(job, c);
            waiting.insert(waiting.end(), w.begin(), w.end());
        } catch (const std::exception& e) {
            // One config's trouble does not keep the others from merging.
            std::fprintf(stderr, "vplpool: error: %s\n", e.what());
            ++failed;
        }
    }
    if (!waiting.empty())
        std::fprintf(stderr,
                     "vplpool: %zu tasks are not complete: resubmit them with `sbatch --array=%s %s/task.sh` (or run "
                     "`vplpool farm task %s INDEX`), then merge again\n",
                     waiting.size(), indexList(waiting).c_str(), job.jobFolder.c_str(), job.jobFolder.c_str());
    return waiting.empty() && failed == 0 ? 0 : 1;
}

}  // namespace vpl::cli
