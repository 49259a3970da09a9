// `vplpool farm` without a cluster: a job prepared, its tasks run one by one
// as a cluster's nodes would run them, then merged, gives the sequential
// render's folder: the same frames byte for byte (PNG and EXR) and the same
// statistics (timings and how frames were computed aside). Pooled mode is the
// case that matters: each chunk steps the pool from frame 0. The Slurm path
// itself runs in tests/farm/slurm_farm_test.sh. 64x64 with 64 VPLs.
#include "process_util.h"

using namespace vpltest;

namespace {

// The embedded default config: its spot sweeps, so the pool changes every frame.
const std::string kSettings = " --resolution 64x64 --vpls 64 --mode pooled --exr";

void expectSameFolder(const fs::path& a, const fs::path& b, int frames) {
    for (int f = 0; f < frames; ++f)
        for (const char* ext : {".png", ".exr"}) {
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04d%s", f, ext);
            ASSERT_TRUE(fs::exists(a / name)) << a / name;
            EXPECT_EQ(slurp(a / name), slurp(b / name)) << name << " differs";
        }
    EXPECT_EQ(framePngs(a).size(), framePngs(b).size());
    EXPECT_EQ(statsWithoutTimes(a / "stats.csv"), statsWithoutTimes(b / "stats.csv"));
    EXPECT_EQ(lines(slurp(a / "stats.jsonl")).size(), size_t(frames));
    EXPECT_TRUE(fs::exists(a / "report.html"));
    EXPECT_TRUE(fs::exists(a / "contact_sheet.png"));
    EXPECT_EQ(slurp(a / "contact_sheet.png"), slurp(b / "contact_sheet.png"));
}

}  // namespace

TEST(Farm, ChunksRunOneByOneAndMergedAreTheSequentialRender) {
    const auto dir = freshTempDir("farm");
    ASSERT_EQ(runVplpool(words("render --frames 0-7" + kSettings + " --out " + (dir / "seq").string()), dir / "seq.log")
                  .exitCode,
              0)
        << slurp(dir / "seq.log");
    const fs::path job = dir / "job", out = dir / "farmed";
    const Ended prep = runVplpool(
        words("farm prepare --frames 0-7 --chunk 3" + kSettings + " --out " + out.string() + " --job-dir " + job.string()),
        dir / "prepare.log");
    ASSERT_EQ(prep.exitCode, 0) << prep.output;
    EXPECT_NE(prep.output.find("frames 0-7 in 3 tasks of up to 3 frames"), std::string::npos) << prep.output;
    for (const char* f : {"tasks.json", "task.sh", "merge.sh"}) EXPECT_TRUE(fs::exists(job / f)) << f;
    EXPECT_NE(slurp(job / "task.sh").find("#SBATCH --array=0-2"), std::string::npos) << slurp(job / "task.sh");

    // Tasks 2 and 0 run; the merge refuses, naming task 1 and how to resubmit it.
    ASSERT_EQ(runVplpool({"farm", "task", job.string(), "2"}, dir / "t2.log").exitCode, 0) << slurp(dir / "t2.log");
    ASSERT_EQ(runVplpool({"farm", "task", job.string(), "0"}, dir / "t0.log").exitCode, 0) << slurp(dir / "t0.log");
    EXPECT_NE(slurp(dir / "t2.log").find("stepping the pool through 6 frames"), std::string::npos) << slurp(dir / "t2.log");
    const Ended early = runVplpool({"farm", "merge", job.string()}, dir / "early.log");
    EXPECT_EQ(early.exitCode, 1) << early.output;
    EXPECT_NE(early.output.find("task 1 (frames 3-5) is not complete: not run yet"), std::string::npos) << early.output;
    EXPECT_NE(early.output.find("sbatch --array=1 " + job.string() + "/task.sh"), std::string::npos) << early.output;
    EXPECT_FALSE(fs::exists(out / "run.json"));

    // Task 1 from the environment, as a Kubernetes Indexed Job gives it; then the merge.
    ASSERT_EQ(run("farm task " + job.string(), dir).code, 2);  // no index anywhere
    ASSERT_EQ(::setenv("JOB_COMPLETION_INDEX", "1", 1), 0);
    const Ended task1 = runVplpool({"farm", "task", job.string()}, dir / "t1.log");
    ::unsetenv("JOB_COMPLETION_INDEX");
    ASSERT_EQ(task1.exitCode, 0) << task1.output;
    const Ended merge = runVplpool({"farm", "merge", job.string()}, dir / "merge.log");
    ASSERT_EQ(merge.exitCode, 0) << merge.output;
    expectSameFolder(out, dir / "seq", 8);
    EXPECT_FALSE(fs::exists(out / "chunks")) << "the chunk folders stay behind";
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"complete\"");
    EXPECT_EQ(runJsonValue(out / "run.json", "frames_written"), "8");

    // Merged once: a second merge and a task run again do nothing; --resume finds it complete.
    EXPECT_EQ(runVplpool({"farm", "merge", job.string()}, dir / "again.log").exitCode, 0);
    const Ended late = runVplpool({"farm", "task", job.string(), "1"}, dir / "late.log");
    EXPECT_EQ(late.exitCode, 0);
    EXPECT_NE(late.output.find("merged into " + out.string() + " already"), std::string::npos) << late.output;
    const Ended resumed = runVplpool(words("render --frames 0-7" + kSettings + " --out " + out.string() + " --resume"),
                                     dir / "resume.log");
    EXPECT_EQ(resumed.exitCode, 0);
    EXPECT_NE(resumed.output.find("all 8 frames"), std::string::npos) << resumed.output;
}

// A batch: two configs in one job, each merged into its own folder.
TEST(Farm, ABatchOfConfigsIsOneJob) {
    const auto dir = freshTempDir("farm_batch");
    const std::string base = "scene: generated:relic_room\nframes: {start: 0, end: 4}\nresolution: [64, 64]\n";
    writeText(dir / "a.yaml", base + "render: {mode: pooled, vpls: 48}\noutput: {folder: a}\n");
    writeText(dir / "b.yaml", base + "render: {mode: pooled, vpls: 48, seed: 7}\noutput: {folder: b}\n");
    for (const char* c : {"a", "b"})
        ASSERT_EQ(run(std::string("render ") + c + ".yaml --out seq_" + c, dir).code, 0) << c;
    const Result prep = run("farm prepare a.yaml b.yaml --chunk 2 --job-dir job", dir);
    ASSERT_EQ(prep.code, 0) << prep.output;
    EXPECT_NE(prep.output.find("wrote the job (6 tasks)"), std::string::npos) << prep.output;
    for (int i = 0; i < 6; ++i) ASSERT_EQ(run("farm task job " + std::to_string(i), dir).code, 0) << i;
    const Result merge = run("farm merge job", dir);
    ASSERT_EQ(merge.code, 0) << merge.output;
    for (const char* c : {"a", "b"}) {
        for (int f = 0; f < 5; ++f) {
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04d.png", f);
            EXPECT_EQ(slurp(dir / c / name), slurp(dir / (std::string("seq_") + c) / name)) << c << " " << name;
        }
        EXPECT_EQ(statsWithoutTimes(dir / c / "stats.csv"), statsWithoutTimes(dir / (std::string("seq_") + c) / "stats.csv"));
    }
    EXPECT_NE(slurp(dir / "a" / "frame_0004.png"), slurp(dir / "b" / "frame_0004.png")) << "the seeds should differ";
}

TEST(Farm, BadJobsAndOptionsAreNamed) {
    const auto dir = freshTempDir("farm_bad");
    Result r = run("farm prepare --chunk 0 --job-dir job", dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("--chunk: expected at least 1 frame per task"), std::string::npos) << r.output;
    r = run("farm merge nowhere", dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("nowhere/tasks.json"), std::string::npos) << r.output;
    fs::create_directories(dir / "broken");
    writeText(dir / "broken" / "tasks.json", "{\"vplpool_farm_job\": 1, \"tasks\": 3}");
    r = run("farm task broken 0", dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("broken/tasks.json"), std::string::npos) << r.output;
    ASSERT_EQ(run("farm prepare --frames 0-3 --resolution 64x64 --job-dir job", dir).code, 0);
    r = run("farm prepare --frames 0-3 --resolution 64x64 --job-dir job", dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("holds a farm job already"), std::string::npos) << r.output;
    r = run("farm prepare --frames 0-3 --job-dir 'job dir'", dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("--job-dir: '" + (dir / "job dir").string() + "' holds white space"), std::string::npos)
        << r.output;
    r = run("farm task job 7", dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.output.find("task 7 is not in"), std::string::npos) << r.output;
    // No Slurm on PATH: said before anything is written.
    const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
    ::setenv("PATH", "/nonexistent", 1);
    const Ended noSlurm = runVplpool(words("farm slurm --frames 0-3 --job-dir " + (dir / "job3").string()), dir / "no.log");
    ::setenv("PATH", path.c_str(), 1);
    EXPECT_EQ(noSlurm.exitCode, 2);
    EXPECT_NE(noSlurm.output.find("needs Slurm's sbatch"), std::string::npos) << noSlurm.output;
    EXPECT_FALSE(fs::exists(dir / "job3"));
}
