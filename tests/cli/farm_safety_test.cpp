// What `vplpool farm` never does, as the second hostile probe (issue 24) tried
// it: delete or overwrite what is not its own (a job file edited to point a
// task at a folder of notes), leave a merge half done (a folder where a frame
// goes, a kill at any point, "complete" written before the end), crash or
// allocate without bound on a job of no tasks or ten million, write a control
// character into a script, or accept a job whose every task must fail. The
// renders are 32x32 direct-mode frames: the merge, not the renderer, is tested.
#include "process_util.h"

#include <nlohmann/json.hpp>
#include <sys/file.h>


using namespace vpltest;

namespace {

const std::string kScene = "scene: generated:relic_room\nresolution: [32, 32]\nrender: {mode: direct}\n";

// A job of `frames` frames in chunks of 2, every task run; returns the job folder.
fs::path preparedJob(const fs::path& dir, int frames, const fs::path& out, bool runTasks = true) {
    writeText(dir / "c.yaml", kScene + "frames: {start: 0, end: " + std::to_string(frames - 1) + "}\n");
    const fs::path job = dir / "job";
    const Result prep = run("farm prepare c.yaml --exr --chunk 2 --out " + out.string() + " --job-dir job", dir);
    EXPECT_EQ(prep.code, 0) << prep.output;
    if (runTasks)
        for (int t = 0; t < (frames + 1) / 2; ++t) {
            const Result r = run("farm task job " + std::to_string(t), dir);
            EXPECT_EQ(r.code, 0) << r.output;
        }
    return job;
}

// Every file under `dir`, as paths relative to it, sorted.
std::vector<std::string> filesUnder(const fs::path& dir) {
    std::vector<std::string> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        out.push_back(fs::relative(e.path(), dir).string());
    std::sort(out.begin(), out.end());
    return out;
}

void editJob(const fs::path& job, const std::string& from, const std::string& to) {
    std::string text = slurp(job / "tasks.json");
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    writeText(job / "tasks.json", text);
}

}  // namespace

// A tasks.json edited to point a task at a folder holding a complete render and
// unrelated files was merged, then the folder deleted with all of it (exit 0).
TEST(FarmSafety, AnEditedJobFileCannotPointTheMergeAtAnotherFolder) {
    const auto dir = freshTempDir("farm_edit");
    const fs::path out = dir / "out";
    const fs::path job = preparedJob(dir, 4, out);
    // The victim: a complete render of the same config, and a user's files.
    ASSERT_EQ(run("render c.yaml --exr --frames 0-1 --out victim", dir).code, 0);
    writeText(dir / "victim" / "notes.txt", "notes");
    fs::create_directories(dir / "victim" / "sub");
    writeText(dir / "victim" / "sub" / "thesis.tex", "thesis");
    const std::vector<std::string> before = filesUnder(dir / "victim");
    editJob(job, (out / "chunks" / "frames_0-1").string(), (dir / "victim").string());
    const Result merge = run("farm merge job", dir);
    EXPECT_EQ(merge.code, 2) << merge.output;
    EXPECT_NE(merge.output.find("job/tasks.json: /tasks/0 (folder " + (dir / "victim").string() + ") is not a task of"),
              std::string::npos)
        << merge.output;
    EXPECT_EQ(filesUnder(dir / "victim"), before);
    EXPECT_EQ(slurp(dir / "victim" / "sub" / "thesis.tex"), "thesis");
    EXPECT_FALSE(fs::exists(out / "run.json"));
    // A task of the edited job is refused too, before it renders into the folder.
    const Result task = run("farm task job 0", dir);
    EXPECT_EQ(task.code, 2) << task.output;
    EXPECT_EQ(filesUnder(dir / "victim"), before);
    // And the output folder named in the job must be the config's own.
    editJob(job, (dir / "victim").string(), (out / "chunks" / "frames_0-1").string());
    editJob(job, "\"output_folder\": \"" + out.string(), "\"output_folder\": \"" + (dir / "victim").string());
    const Result moved = run("farm merge job", dir);
    EXPECT_EQ(moved.code, 2) << moved.output;
    EXPECT_NE(moved.output.find("/configs/0: the job's output folder is " + (dir / "victim").string()), std::string::npos)
        << moved.output;
    EXPECT_EQ(filesUnder(dir / "victim"), before);
}

// The merge takes the chunk folders' own files away and nothing else; what it
// keeps it names.
TEST(FarmSafety, ChunkFoldersLoseOnlyTheFilesThisProgramWrote) {
    const auto dir = freshTempDir("farm_own");
    const fs::path out = dir / "out";
    const fs::path job = preparedJob(dir, 4, out);
    writeText(out / "chunks" / "frames_2-3" / "notes.txt", "mine");
    const Result merge = run("farm merge job", dir);
    ASSERT_EQ(merge.code, 0) << merge.output;
    EXPECT_NE(merge.output.find("kept notes.txt in " + (out / "chunks" / "frames_2-3").string()), std::string::npos)
        << merge.output;
    EXPECT_EQ(filesUnder(out / "chunks"), (std::vector<std::string>{"frames_2-3", "frames_2-3/notes.txt"}));
    EXPECT_EQ(framePngs(out).size(), 4u);
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"complete\"");
}

// A failure part way (a folder where frame_0001.png goes) left frames already
// replaced; a truncated chunk frame failed the contact sheet after run.json
// said "complete", and every later merge said "already merged". Now nothing in
// the output folder changes until everything is staged.
TEST(FarmSafety, AMergeThatCannotFinishChangesNothingAndCompleteComesLast) {
    const auto dir = freshTempDir("farm_atomic");
    const fs::path out = dir / "out";
    const fs::path job = preparedJob(dir, 4, out);
    // An earlier render's frames in the output folder, which a failed merge must leave as they are.
    fs::create_directories(out);
    writeText(out / "frame_0000.png", "an earlier frame");
    fs::create_directories(out / "frame_0001.png");
    Result merge = run("farm merge job", dir);
    EXPECT_EQ(merge.code, 1) << merge.output;
    EXPECT_NE(merge.output.find(out.string() + "/frame_0001.png is not a regular file"), std::string::npos) << merge.output;
    EXPECT_EQ(slurp(out / "frame_0000.png"), "an earlier frame");
    EXPECT_FALSE(fs::exists(out / "run.json"));
    EXPECT_FALSE(fs::exists(out / ".vplpool-merge")) << "the staging folder stays behind";
    EXPECT_EQ(filesContaining(out, ".tmp-").size(), 0u);
    fs::remove(out / "frame_0001.png");

    // A chunk frame cut short: the contact sheet cannot read it, and no run.json says complete.
    const std::string frame2 = (out / "chunks" / "frames_2-3" / "frame_0002.png").string();
    const std::string whole = slurp(frame2);
    writeText(frame2, whole.substr(0, whole.size() / 2));
    merge = run("farm merge job", dir);
    EXPECT_EQ(merge.code, 1) << merge.output;
    EXPECT_NE(merge.output.find("task 1 (frames 2-3) is not complete: its frame_0002.png is not whole: it is cut short"),
              std::string::npos)
        << merge.output;
    EXPECT_FALSE(fs::exists(out / "run.json"));
    EXPECT_EQ(slurp(out / "frame_0000.png"), "an earlier frame");
    EXPECT_TRUE(fs::exists(out / "chunks" / "frames_0-1" / "frame_0000.png"));
    writeText(frame2, whole);
    merge = run("farm merge job", dir);
    ASSERT_EQ(merge.code, 0) << merge.output;
    EXPECT_TRUE(isWholePng(out / "frame_0000.png"));
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"complete\"");
    EXPECT_TRUE(fs::exists(out / "report.html"));
    EXPECT_FALSE(fs::exists(out / "chunks"));
}

// SIGKILL before every step of a merge that changes the file system (a
// preloaded library kills it before its N-th rename, link, unlink, rmdir or
// mkdir: tests/cli/kill_at_call.cpp), then a merge run to its end: every time
// the whole sequence, byte for byte the sequential render's, no temporary file
// anywhere, no chunk or staging folder left; and at each kill, before the
// commit, nothing of the merge in the output folder. (Killed part way, the
// merge used to leave a frame_NNNN.*.tmp-PID per frame placed on the next run,
// and a run.json saying "complete" without its report.) A run of like steps in
// one folder (a chunk folder emptied, the staged frames renamed in) is killed
// before its first two only: the later ones leave the same state, a file on.
TEST(FarmSafety, AKillBeforeAnyStepOfAMergeEndsWholeOnceMergedAgain) {
    // Two chunks: every kind of step (staging, the commit's renames, both chunk folders'
    // removal) in as few steps as there are; each one costs two runs of the binary.
    constexpr int kKillFrames = 3;
    const auto dir = freshTempDir("farm_kill");
    const fs::path out = dir / "out";
    preparedJob(dir, kKillFrames, out);
    ASSERT_EQ(run("render c.yaml --exr --out seq", dir).code, 0);
    const fs::path pristine = dir / "pristine";
    fs::copy(out, pristine, fs::copy_options::recursive);
    const std::string preload = std::getenv("LD_PRELOAD") ? std::getenv("LD_PRELOAD") : "";
    const std::vector<std::string> merge = {"farm", "merge", (dir / "job").string()};
    // Runs the merge with the library preloaded, killed before step `killAt` (0: never).
    const auto mergeWith = [&](int killAt, const std::string& log) {
        if (killAt > 0) ::setenv("VPLPOOL_KILL_AT_CALL", std::to_string(killAt).c_str(), 1);
        if (!log.empty()) ::setenv("VPLPOOL_CALL_LOG", log.c_str(), 1);
        ::setenv("LD_PRELOAD", (std::string(VPLPOOL_TEST_KILL_LIB) + (preload.empty() ? "" : " " + preload)).c_str(), 1);
        Child child(merge, dir / "killed.log");
        ::unsetenv("VPLPOOL_KILL_AT_CALL");
        ::unsetenv("VPLPOOL_CALL_LOG");
        if (preload.empty()) ::unsetenv("LD_PRELOAD");
        else ::setenv("LD_PRELOAD", preload.c_str(), 1);
        return child.wait();
    };
    const auto restore = [&] {
        fs::remove_all(out);
        fs::copy(pristine, out, fs::copy_options::recursive);
    };
    // The steps of a whole merge, from the library's log.
    struct Call {
        std::string kind, folder, name;
        bool like(const Call& o) const { return kind == o.kind && folder == o.folder; }
    };
    std::vector<Call> calls;
    {
        const Ended whole = mergeWith(0, (dir / "calls.log").string());
        ASSERT_EQ(whole.exitCode, 0) << whole.output;
        for (const std::string& line : lines(slurp(dir / "calls.log"))) {
            const auto space = line.find(' ');
            const fs::path path = line.substr(space + 1);
            calls.push_back({line.substr(0, space), path.parent_path().string(), path.filename().string()});
        }
    }
    // The commit's marker and run.json are steps of their own, whatever comes before them.
    std::vector<int> steps;
    for (std::size_t i = 0; i < calls.size(); ++i) {
        const bool marker = calls[i].name == "COMMIT" || calls[i].name == "run.json";
        const bool repeat = i >= 2 && calls[i - 1].like(calls[i]) && calls[i - 2].like(calls[i]);
        if (marker || !repeat) steps.push_back(int(i) + 1);
    }
    int kills = 0;
    for (const int step : steps) {
        restore();
        const Ended e = mergeWith(step, "");
        ASSERT_EQ(e.signal, SIGKILL) << "step " << step << " of " << calls.size() << ": " << e.output;
        ++kills;
        const bool committed = fs::exists(out / ".vplpool-merge" / "COMMIT") || fs::exists(out / "run.json");
        if (!committed) EXPECT_TRUE(framePngs(out).empty()) << "step " << step << ": frames in the output before the commit";
        if (fs::exists(out / "run.json")) EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"complete\"");
        const Ended again = runVplpool(merge, dir / "again.log");
        ASSERT_EQ(again.exitCode, 0) << "step " << step << ": " << again.output;
        for (int f = 0; f < kKillFrames; ++f)
            for (const char* ext : {".png", ".exr"}) {
                char name[32];
                std::snprintf(name, sizeof name, "frame_%04d%s", f, ext);
                ASSERT_EQ(slurp(out / name), slurp(dir / "seq" / name)) << "step " << step << ": " << name;
            }
        EXPECT_EQ(statsWithoutTimes(out / "stats.csv"), statsWithoutTimes(dir / "seq" / "stats.csv")) << "step " << step;
        EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"complete\"") << "step " << step;
        EXPECT_TRUE(isWholePng(out / "contact_sheet.png")) << "step " << step;
        EXPECT_TRUE(fs::exists(out / "report.html")) << "step " << step;
        for (const std::string& f : filesUnder(out))
            EXPECT_EQ(f.find(".tmp-"), std::string::npos) << "step " << step << " left " << f;
        EXPECT_FALSE(fs::exists(out / "chunks")) << "step " << step;
        EXPECT_FALSE(fs::exists(out / ".vplpool-merge")) << "step " << step;
        if (::testing::Test::HasFailure()) break;  // one step's failures say it all
    }
    EXPECT_GE(kills, 12) << "a merge stages, commits and empties two chunk folders in at least as many kinds of step";
    std::printf("killed the merge before %d of its %zu file-system steps\n", kills, calls.size());
}

// "tasks": [] crashed the merge (SIGSEGV) and made `farm task J 0` say
// "tasks 0-18446744073709551615"; ten million tasks aborted prepare after 24 s
// at 6.9 GB, leaving task.sh and merge.sh but no tasks.json.
TEST(FarmSafety, JobsOfNoTasksOrTooManyAreRefused) {
    const auto dir = freshTempDir("farm_counts");
    const fs::path out = dir / "out";
    const fs::path job = preparedJob(dir, 2, out, false);
    nlohmann::json tasks = nlohmann::json::parse(slurp(job / "tasks.json"));
    tasks["tasks"] = nlohmann::json::array();
    writeText(job / "tasks.json", tasks.dump(2));
    for (const char* cmd : {"farm merge job", "farm task job 0"}) {
        const Result r = run(cmd, dir);
        EXPECT_EQ(r.code, 2) << cmd << ": " << r.output;
        EXPECT_NE(r.output.find("job/tasks.json: /tasks is empty: a job has at least one"), std::string::npos)
            << cmd << ": " << r.output;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Result many = run("farm prepare c.yaml --frames 0-9999999 --chunk 1 --job-dir many", dir);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
    EXPECT_EQ(many.code, 2) << many.output;
    EXPECT_NE(many.output.find("--chunk: the job would have 10000000 tasks, more than the 100000 one job may hold"),
              std::string::npos)
        << many.output;
    EXPECT_NE(many.output.find("MaxArraySize"), std::string::npos) << many.output;
    EXPECT_FALSE(fs::exists(dir / "many"));
}

// A newline in --sbatch went raw into task.sh: the next line ran as a command.
TEST(FarmSafety, NoControlCharacterReachesTheScripts) {
    const auto dir = freshTempDir("farm_script");
    writeText(dir / "c.yaml", kScene + "frames: {start: 0, end: 1}\n");
    const Ended r = runVplpool({"farm", "prepare", (dir / "c.yaml").string(), "--job-dir", (dir / "job").string(),
                                "--sbatch=--partition=x\ntouch " + (dir / "pwned").string()},
                               dir / "prep.log");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--sbatch: '--partition=x\\x0atouch"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("holds a control character (\\x0a)"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "job"));
    const Ended tab = runVplpool({"farm", "prepare", (dir / "c.yaml").string(), "--job-dir", (dir / "job\tb").string()},
                                 dir / "tab.log");
    EXPECT_EQ(tab.exitCode, 2) << tab.output;
    EXPECT_NE(tab.output.find("--job-dir:"), std::string::npos) << tab.output;
    const Ended ok = runVplpool({"farm", "prepare", (dir / "c.yaml").string(), "--job-dir", (dir / "job").string(),
                                 "--sbatch=--partition=gpu"},
                                dir / "ok.log");
    ASSERT_EQ(ok.exitCode, 0) << ok.output;
    EXPECT_NE(slurp(dir / "job" / "task.sh").find("\n#SBATCH --partition=gpu\n"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "pwned"));
}

// prepare accepted jobs whose every task must fail on the nodes; it now checks
// each config as render does before it writes anything, and the job folder
// as every folder a command writes.
TEST(FarmSafety, PrepareRefusesJobsWhoseEveryTaskMustFail) {
    const auto dir = freshTempDir("farm_doomed");
    writeText(dir / "c.yaml", kScene + "frames: {start: 0, end: 1}\n");
    writeText(dir / "gone.yaml", "scene: scans/gone.glb\nframes: {start: 0, end: 1}\n");
    const struct {
        std::string args, said;
    } cases[] = {
        {"gone.yaml", "scene file not found"},
        {"c.yaml --ocio missing.ocio --display d --view v", "OpenColorIO config " + (dir / "missing.ocio").string()},
        {"c.yaml --resolution 8192x4097", "8192x4097"},
    };
    for (const auto& c : cases) {
        const Result r = run("farm prepare " + c.args + " --job-dir job", dir);
        EXPECT_EQ(r.code, 2) << c.args << ": " << r.output;
        EXPECT_NE(r.output.find(c.said), std::string::npos) << c.args << ": " << r.output;
        EXPECT_FALSE(fs::exists(dir / "job")) << c.args;
    }
    // A job folder holding the scene's files, or inside an output folder, is refused.
    ASSERT_EQ(run("generate relic_room scans/room.glb", dir).code, 0);
    writeText(dir / "s.yaml", "scene: scans/room.glb\nresolution: [32, 32]\nframes: {start: 0, end: 1}\n");
    Result r = run("farm prepare s.yaml --out renders --job-dir scans", dir);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--job-dir: job folder " + (dir / "scans").string() + " holds room.glb"), std::string::npos)
        << r.output;
    r = run("farm prepare s.yaml --out renders --job-dir renders/job", dir);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("lies inside the output folder " + (dir / "renders").string()), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "scans" / "tasks.json"));
    EXPECT_FALSE(fs::exists(dir / "renders"));
}

// "not run yet, resubmit" was said of a chunk folder replaced by a file (the
// resubmitted task then failed "Not a directory") and of a task still running;
// a chunk run.json of the wrong type gave a raw nlohmann message naming no file.
TEST(FarmSafety, MergeAdviceCanBeFollowed) {
    const auto dir = freshTempDir("farm_advice");
    const fs::path out = dir / "out";
    const fs::path job = preparedJob(dir, 6, out);
    const fs::path chunk0 = out / "chunks" / "frames_0-1", chunk1 = out / "chunks" / "frames_2-3",
                   chunk2 = out / "chunks" / "frames_4-5";
    fs::remove_all(chunk0);
    writeText(chunk0, "a file in the folder's place");
    // A task still running holds its folder's lock: this test holds it, as the task's process would.
    const int lock = ::open((chunk1 / ".vplpool.lock").c_str(), O_RDWR);
    ASSERT_GE(lock, 0);
    ASSERT_EQ(::flock(lock, LOCK_EX | LOCK_NB), 0);
    std::string run2 = slurp(chunk2 / "run.json");
    const auto status = run2.find("\"status\": \"complete\"");
    ASSERT_NE(status, std::string::npos);
    writeText(chunk2 / "run.json", run2.replace(status, 20, "\"status\": 7"));
    const Result merge = run("farm merge job", dir);
    ::close(lock);
    EXPECT_EQ(merge.code, 1) << merge.output;
    EXPECT_NE(merge.output.find("task 0 (frames 0-1) is not complete: " + chunk0.string() +
                                " is not a folder (something else is in its place): remove it, then resubmit the task"),
              std::string::npos)
        << merge.output;
    EXPECT_NE(merge.output.find("task 1 (frames 2-3) is not complete: still running (vplpool pid"), std::string::npos)
        << merge.output;
    EXPECT_NE(merge.output.find("task 2 (frames 4-5) is not complete: " + (chunk2 / "run.json").string() +
                                " is not a run report this vplpool wrote (status is not a string)"),
              std::string::npos)
        << merge.output;
    EXPECT_NE(merge.output.find("1 tasks are still running (1): merge again when they have ended"), std::string::npos)
        << merge.output;
    EXPECT_NE(merge.output.find("resubmit them with `sbatch --array=0,2 "), std::string::npos) << merge.output;
    EXPECT_EQ(merge.output.find("json.exception"), std::string::npos) << merge.output;
    EXPECT_FALSE(fs::exists(out / "run.json"));
}
