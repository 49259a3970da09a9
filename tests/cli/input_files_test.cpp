// Every file vplpool reads is a regular file, checked on the opened descriptor
// (io/sys/regular_file.h). The second hostile probe (issue 24) hung it for ever,
// deaf to SIGTERM, with a FIFO as the --ocio config, as run.json or
// stats.jsonl under --resume and as tasks.json under farm merge. Each case here
// must end, exit 2 and name the file within a few seconds; a hang is killed
// after 60 s and fails.
#include "process_util.h"

#include <sys/stat.h>

using namespace vpltest;

namespace {

const std::string kRender = "render --scene generated:relic_room --mode direct --frames 2 --resolution 16x16";

// Runs `vplpool args` and expects it to refuse within the timeout, naming `said`.
void expectRefusedPromptly(const std::vector<std::string>& args, const fs::path& log, const std::string& said) {
    Child child(args, log);
    const std::optional<Ended> e = child.waitFor(60);
    ASSERT_TRUE(e) << "still running after 60 s (a FIFO blocked it): " << slurp(log);
    EXPECT_EQ(e->exitCode, 2) << e->output;
    EXPECT_NE(e->output.find(said), std::string::npos) << e->output;
}

}  // namespace

TEST(InputFiles, AFifoAsTheOcioConfigIsRefusedAtOnce) {
    const auto dir = freshTempDir("fifo_ocio");
    const fs::path fifo = dir / "fifo.yaml";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    Child probe(words(kRender + " --out " + (dir / "o").string() + " --ocio " + fifo.string() + " --display d --view v"),
                dir / "ocio.log");
    const std::optional<Ended> e = probe.waitFor(60);
    ASSERT_TRUE(e) << "still running after 60 s: " << slurp(dir / "ocio.log");
    if (e->output.find("built without OpenColorIO") != std::string::npos) GTEST_SKIP() << e->output;
    EXPECT_EQ(e->exitCode, 2) << e->output;
    EXPECT_NE(e->output.find("OpenColorIO config " + fifo.string() + " is a FIFO, not a regular file"), std::string::npos)
        << e->output;
}

TEST(InputFiles, FifosInARunFolderAreRefusedUnderResume) {
    const auto dir = freshTempDir("fifo_resume");
    const fs::path empty = dir / "empty";
    fs::create_directories(empty);
    ASSERT_EQ(::mkfifo((empty / "run.json").c_str(), 0600), 0);
    expectRefusedPromptly(words(kRender + " --resume --out " + empty.string()), dir / "run.log",
                          (empty / "run.json").string() + ": run.json is a FIFO, not a regular file");

    const fs::path done = dir / "done";
    ASSERT_EQ(run(kRender + " --out " + done.string()).code, 0);
    fs::remove(done / "stats.jsonl");
    ASSERT_EQ(::mkfifo((done / "stats.jsonl").c_str(), 0600), 0);
    expectRefusedPromptly(words(kRender + " --resume --out " + done.string()), dir / "stats.log",
                          (done / "stats.jsonl").string() + ": the statistics of a run of 2 frames is a FIFO");
}

TEST(InputFiles, AFifoAsTheFarmJobIsRefused) {
    const auto dir = freshTempDir("fifo_farm");
    fs::create_directories(dir / "job");
    ASSERT_EQ(::mkfifo((dir / "job" / "tasks.json").c_str(), 0600), 0);
    const std::string said = "job/tasks.json: is a FIFO, not a regular file: not a job file `vplpool farm` wrote";
    expectRefusedPromptly({"farm", "merge", (dir / "job").string()}, dir / "merge.log", said);
    expectRefusedPromptly({"farm", "task", (dir / "job").string(), "0"}, dir / "task.log", said);
}

// compare reads its images through OpenImageIO, which would wait on a FIFO too.
TEST(InputFiles, AFifoAsAnImageToCompareIsRefused) {
    const auto dir = freshTempDir("fifo_compare");
    ASSERT_EQ(run(kRender + " --exr --out " + (dir / "a").string()).code, 0);
    ASSERT_EQ(::mkfifo((dir / "b.exr").c_str(), 0600), 0);
    const Result probe = run("compare " + (dir / "a" / "frame_0000.exr").string() + " " + (dir / "a" / "frame_0000.exr").string());
    if (probe.output.find("built without") != std::string::npos) GTEST_SKIP() << probe.output;
    expectRefusedPromptly({"compare", (dir / "a" / "frame_0000.exr").string(), (dir / "b.exr").string()},
                          dir / "compare.log", "b.exr: cannot read the image: it is a FIFO, not a regular file");
}
