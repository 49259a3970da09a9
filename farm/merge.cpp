#include "farm/merge.h"

#include "io/formats/config_json.h"
#include "io/record/run_folder.h"
#include "io/record/run_summary.h"
#include "io/sys/atomic_file.h"
#include "io/sys/regular_file.h"
#include "pipeline/sequence.h"
#include "run/output_folders.h"
#include "run/run_record.h"

#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

namespace vpl {

namespace {

namespace fs = std::filesystem;

// The staging folder inside the output folder (one file system: renames, never copies
// across), and the file in it that marks a merge as committed.
constexpr const char* kStagingName = ".vplpool-merge";
constexpr const char* kCommitName = "COMMIT";

std::string stagingOf(const FarmConfig& fc) { return fc.outputFolder + "/" + kStagingName; }

// A JSON file of a run folder: the object, or why there is none (a missing file is "").
struct JsonRead {
    nlohmann::json value;
    bool missing = false;
    std::string why;
};

JsonRead readJsonObject(const std::string& path) {
    JsonRead out;
    const RegularFileRead file = readRegularFile(path, kMaxRunJsonBytes);
    if (file.problem == RegularFileRead::Problem::Missing) {
        out.missing = true;
        return out;
    }
    if (!file.ok()) {
        out.why = path + " " + file.why;
        return out;
    }
    out.value = nlohmann::json::parse(file.bytes, nullptr, false);
    if (out.value.is_discarded() || !out.value.is_object()) out.why = path + " is not JSON";
    return out;
}

// A string member, or "" when it is absent or not a string.
std::string stringOf(const nlohmann::json& j, const char* key) {
    return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

// Why a chunk's run.json cannot be one this program wrote for a complete chunk, or "".
std::string runJsonProblem(const nlohmann::json& run) {
    for (const char* key : {"status", "vplpool_version", "backend", "gl_renderer"})
        if (run.contains(key) && !run[key].is_string()) return std::string(key) + " is not a string";
    for (const char* key : {"wall_seconds", "replay_seconds", "step_seconds"})
        if (run.contains(key) && !run[key].is_number()) return std::string(key) + " is not a number";
    for (const char* key : {"stepped_frames", "replayed_frames"})
        if (run.contains(key) && !run[key].is_number_integer()) return std::string(key) + " is not a whole number";
    if (!run.contains("resolved_config") || !run["resolved_config"].is_object()) return "resolved_config is not an object";
    return "";
}

// Why a chunk's frame file is not whole, or "": files are renamed into place whole, so only a
// damaged disk or a hand cuts one short; a PNG must end with its IEND chunk.
std::string cutShort(const std::string& path) {
    if (path.size() < 4 || path.compare(path.size() - 4, 4, ".png") != 0) return "";
    RegularFileRead problem;
    const int fd = openRegularFile(path, std::numeric_limits<std::uint64_t>::max(), problem);
    if (fd < 0) return "it " + problem.why;
    static const char kEnd[] = "IEND\xae\x42\x60\x82";
    char tail[8] = {};
    const bool whole = problem.sizeBytes >= 8 && ::pread(fd, tail, 8, off_t(problem.sizeBytes - 8)) == 8 &&
                       std::memcmp(tail, kEnd, 8) == 0;
    ::close(fd);
    return whole ? "" : "it is cut short (it does not end as a PNG does)";
}

// The name of a file in a staging folder that the merge puts in the output folder.
bool isStagedName(const OutputSettings& output, const std::string& name) {
    return isOwnOutputName(output, name) && name != "run.json";
}

// Removes what an earlier merge, stopped before its commit, staged: only the files this program
// writes there. Throws when something else is in the staging folder.
void discardStaging(const std::string& staging, const OutputSettings& output) {
    const std::vector<std::string> left = removeOwnFiles(staging, output, {kCommitName});
    if (!left.empty())
        throw RuntimeFailure("the merge's staging folder " + staging + " holds " + left.front() +
                             (left.size() > 1 ? " and " + std::to_string(left.size() - 1) + " more" : std::string()) +
                             ", which this program did not write there: move it away, then merge again");
}

// Step 3: every staged file into the output folder, the chunks' own files removed, run.json last.
void finishCommit(const FarmJob& job, int c, const Config& cfg) {
    const FarmConfig& fc = job.configs[std::size_t(c)];
    const std::string staging = stagingOf(fc);
    std::vector<std::string> names;
    std::error_code ec;
    for (fs::directory_iterator it(staging, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        std::error_code typeEc;
        if (isStagedName(cfg.output, name) && fs::is_regular_file(it->symlink_status(typeEc))) names.push_back(name);
    }
    if (ec) throw RuntimeFailure("cannot list the merge's staging folder " + staging + ": " + ec.message());
    std::sort(names.begin(), names.end());
    const auto moveIn = [&](const std::string& name) {
        const std::string from = staging + "/" + name, to = fc.outputFolder + "/" + name;
        if (::rename(from.c_str(), to.c_str()) != 0)
            throw RuntimeFailure("cannot put " + from + " in " + fc.outputFolder + ": " + std::strerror(errno) +
                                 "; the merge is committed: `vplpool farm merge " + job.jobFolder +
                                 "` finishes it once that is put right");
        // rename() between two names of one file (a rename a kill cut short, then run again)
        // succeeds and leaves both: the staged name goes.
        struct stat st {};
        if (::lstat(from.c_str(), &st) == 0) ::unlink(from.c_str());
    };
    for (const std::string& name : names) moveIn(name);
    for (const FarmTask& t : job.tasks) {
        if (t.config != c) continue;
        const std::vector<std::string> left = removeOwnFiles(t.folder, cfg.output);
        if (!left.empty())
            std::fprintf(stderr, "vplpool: warning: kept %s in %s: this program did not write %s\n",
                         (left.front() + (left.size() > 1 ? " and " + std::to_string(left.size() - 1) + " more" : "")).c_str(),
                         t.folder.c_str(), left.size() > 1 ? "them" : "it");
    }
    fs::remove(fc.outputFolder + "/chunks", ec);  // only when empty
    struct stat st {};
    if (::lstat((staging + "/run.json").c_str(), &st) == 0) moveIn("run.json");
    discardStaging(staging, cfg.output);
}

}  // namespace

bool mergeUnfinished(const FarmJob& job, int c) {
    std::error_code ec;
    return fs::exists(fs::symlink_status(stagingOf(job.configs[std::size_t(c)]) + "/" + kCommitName, ec));
}

bool mergedByJob(const FarmJob& job, int c) {
    const FarmConfig& fc = job.configs[std::size_t(c)];
    const JsonRead run = readJsonObject(fc.outputFolder + "/run.json");
    if (!run.why.empty() || run.missing || mergeUnfinished(job, c)) return false;
    return stringOf(run.value, "status") == "complete" && run.value.contains("farm") &&
           stringOf(run.value["farm"], "job_folder") == job.jobFolder;
}

MergeWaiting mergeConfig(const FarmJob& job, int c) {
    const FarmConfig& fc = job.configs[std::size_t(c)];
    const std::string name = fc.config.empty() ? "the default config" : fc.config;
    const Config cfg = jobConfig(job, c);
    // Locked before anything is read: no render, reference or other merge writes here meanwhile.
    OutputFolders folders;
    folders.open(cfg, fc.config, {});
    const std::string staging = stagingOf(fc);
    if (mergeUnfinished(job, c)) {
        const JsonRead commit = readJsonObject(staging + "/" + kCommitName);
        const std::string owner = stringOf(commit.value, "job_folder");
        if (owner != job.jobFolder)
            throw InputError(SourceLoc{staging + "/" + kCommitName},
                             "an unfinished merge of " + (owner.empty() ? std::string("another job") : "the job in " + owner) +
                                 " is in " + fc.outputFolder + ": finish it with `vplpool farm merge` of that job first");
        finishCommit(job, c, cfg);
        std::fprintf(stderr, "vplpool: %s: finished the merge into %s that an earlier merge committed and did not end\n",
                     name.c_str(), fc.outputFolder.c_str());
        return {};
    }
    // What a merge stopped before its commit staged (or one stopped after its commit's last
    // rename left of the staging folder) goes, whatever this merge then does.
    discardStaging(staging, cfg.output);
    if (mergedByJob(job, c)) {
        std::fprintf(stderr, "vplpool: %s: already merged into %s\n", name.c_str(), fc.outputFolder.c_str());
        return {};
    }

    // Step 1: every chunk checked, files included, before anything is staged.
    MergeWaiting waiting;
    std::vector<const FarmTask*> tasks;
    std::vector<nlohmann::json> runs;
    std::vector<FrameStats> rows;
    for (std::size_t i = 0; i < job.tasks.size(); ++i) {
        const FarmTask& t = job.tasks[i];
        if (t.config != c) continue;
        std::string why;
        bool running = false;
        std::error_code ec;
        const fs::file_status st = fs::symlink_status(t.folder, ec);
        nlohmann::json run;
        if (fs::exists(st) && !fs::is_directory(st)) {
            why = t.folder + " is not a folder (something else is in its place): remove it, then resubmit the task";
        } else if (const auto pid = folderLockHolder(t.folder)) {
            why = "still running (vplpool pid " + *pid + " holds " + t.folder + "/" + kOutputLockName +
                  "): merge again when it has ended";
            running = true;
        } else {
            const JsonRead r = readJsonObject(t.folder + "/run.json");
            run = r.value;
            if (r.missing) why = "not run yet (no " + t.folder + "/run.json)";
            else if (!r.why.empty()) why = r.why;
            else if (const std::string bad = runJsonProblem(run); !bad.empty())
                why = t.folder + "/run.json is not a run report this vplpool wrote (" + bad +
                      "): remove the chunk folder, then resubmit the task";
            else if (stringOf(run, "status") != "complete")
                why = "status " + (run.contains("status") ? stringOf(run, "status") : std::string("?")) +
                      (stringOf(run, "error").empty() ? std::string() : ": " + stringOf(run, "error"));
        }
        std::vector<FrameStats> chunkRows;
        if (why.empty()) {
            try {
                chunkRows = readStatsJsonl(t.folder + "/stats.jsonl", std::uint64_t(t.lastFrame - t.firstFrame + 1));
            } catch (const InputError& e) {
                why = std::string(e.what()) + ": remove the chunk folder, then resubmit the task";
            }
            for (const FrameStats& r : chunkRows)
                for (const std::string& file : frameFileNames(cfg.output, r.frame)) {
                    if (!why.empty()) break;
                    if (!fs::is_regular_file(fs::symlink_status(t.folder + "/" + file, ec)))
                        why = "its run.json says complete, but " + file + " is missing (the task renders it again)";
                    else if (const std::string bad = cutShort(t.folder + "/" + file); !bad.empty())
                        why = "its " + file + " is not whole: " + bad +
                              "; remove it, then resubmit the task (which renders it again)";
                }
        }
        if (!why.empty()) {
            std::fprintf(stderr, "vplpool: %s: task %zu (frames %s) is not complete: %s\n", name.c_str(), i,
                         t.frames.c_str(), why.c_str());
            (running ? waiting.running : waiting.resubmit).push_back(int(i));
            continue;
        }
        tasks.push_back(&t);
        runs.push_back(run);
        rows.insert(rows.end(), chunkRows.begin(), chunkRows.end());
    }
    if (!waiting.empty()) return waiting;
    // Frames from another renderer, build, config or look would not be one sequence (io/record/run_folder.h).
    const std::string identity = runIdentity(runs.front().dump());
    for (std::size_t k = 1; k < runs.size(); ++k) {
        const std::vector<std::string> diff =
            renderDifferences(runIdentity(runs[k].dump()), identity, kChunkIgnores, "there", "in the first");
        if (!diff.empty())
            throw RuntimeFailure(name + ": the chunk in " + tasks[k]->folder + " was not rendered as the one in " +
                                 tasks.front()->folder + " was (" + diff.front() +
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

    // Step 2: stage everything, then check that every place in the output folder takes a file.
    try {
        ensureWritableFolder(staging);
        std::size_t row = 0;
        for (const FarmTask* t : tasks)
            for (; row < rows.size() && rows[row].frame <= t->lastFrame; ++row)
                for (const std::string& file : frameFileNames(cfg.output, rows[row].frame)) {
                    const std::string from = t->folder + "/" + file, to = staging + "/" + file;
                    std::error_code ec;
                    fs::create_hard_link(from, to, ec);
                    if (ec) fs::copy_file(from, to, ec);  // a file system without hard links
                    if (ec) throw RuntimeFailure("cannot stage " + from + " in " + staging + ": " + ec.message());
                }
        std::vector<std::string> passNames;
        for (const auto& [pass, ms] : rows.front().passMs) passNames.push_back(pass);
        writeStatsFiles(staging, passNames, rows);

        RunRecord record(staging, runs.front());
        nlohmann::json& run = record.members();
        run["resolved_config"]["frames"] = configJson(cfg)["frames"];
        run["resolved_config"]["output"]["folder"] = fc.outputFolder;
        for (const char* key : {"effect_plan", "resumed_frames", "replayed_frames", "replay_seconds", "stepped_frames",
                                "step_seconds", "signal", "error", "video", "video_error"})
            run.erase(key);
        double wall = 0;
        nlohmann::json chunks = nlohmann::json::array();
        for (std::size_t k = 0; k < tasks.size(); ++k) {
            const nlohmann::json& r = runs[k];
            const double seconds = r.contains("wall_seconds") ? r["wall_seconds"].get<double>() : 0.0;
            wall += seconds;
            nlohmann::json chunk = {{"frames", tasks[k]->frames}, {"wall_seconds", seconds}};
            for (const char* key : {"stepped_frames", "step_seconds", "replayed_frames", "replay_seconds"})
                if (r.contains(key)) chunk[key] = r[key];
            chunks.push_back(chunk);
        }
        // wall_seconds summed over the tasks: the node time, not the time it took
        record.ended(rows.size(), wall, /*stopped=*/false);
        run["farm"] = {{"job_folder", job.jobFolder}, {"chunk", job.chunk}, {"tasks", chunks}};
        const std::string sheet = cfg.output.png ? writeContactSheet(cfg, staging) : std::string();
        writeReport(cfg, fc.config, run, rows, sheet, staging);
        record.write();
        std::error_code ec;
        for (fs::directory_iterator it(staging, ec), end; !ec && it != end; it.increment(ec)) {
            const std::string place = fc.outputFolder + "/" + it->path().filename().string();
            struct stat st {};
            if (::lstat(place.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
                throw RuntimeFailure("cannot merge into " + fc.outputFolder + ": " + place +
                                     " is not a regular file, and the merge replaces only regular files: remove "
                                     "it, then merge again");
        }
        if (ec) throw RuntimeFailure("cannot list the merge's staging folder " + staging + ": " + ec.message());
        // The commit: from here on the next merge finishes this one instead of staging again.
        writeFileAtomic(staging + "/" + kCommitName, nlohmann::json{{"job_folder", job.jobFolder}}.dump() + "\n");
    } catch (...) {
        try {
            discardStaging(staging, cfg.output);
        } catch (const std::exception&) {
            // The staging folder stays; the next merge discards it or says what is in the way.
        }
        throw;
    }
    // Step 3.
    finishCommit(job, c, cfg);
    std::fprintf(stderr, "vplpool: %s: merged %zu frames from %zu tasks into %s\n", name.c_str(), rows.size(),
                 tasks.size(), fc.outputFolder.c_str());
    return {};
}

}  // namespace vpl
