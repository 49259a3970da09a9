// Standard output and standard error that cannot be written. A message lost on
// stderr (a closed pipe: `vplpool render ... 2>&1 | head -1`) is only lost: the
// render goes on to its end. A result lost on stdout (`inspect`, `compare`,
// `--version` into a full disk or a closed pipe) is a failure: exit code 1 and
// a message on stderr, never a silent 0.
#include "process_util.h"

using namespace vpltest;

namespace {

const std::string kNoRoom = "cannot write standard output: No space left on device";

// `vplpool ARGS > /dev/full`, stderr to the log.
Ended toFullDisk(const std::string& args, const fs::path& log) {
    ChildOptions o;
    o.stdoutPath = "/dev/full";
    return runVplpool(words(args), log, o);
}

}  // namespace

// Before SIGPIPE was ignored, the first progress line after frame 0 ended the
// process by the signal, leaving a temporary file and run.json "running".
TEST(OutputStreams, RenderGoesOnWhenStderrIsAClosedPipe) {
    const auto dir = freshTempDir("streams");
    const auto out = dir / "out";
    ChildOptions o;
    o.outputToClosedPipe = true;
    const Ended e = runVplpool(
        words("render --scene generated:relic_room --frames 0-4 --resolution 16x16 --mode direct --out " + out.string()),
        dir / "log.txt", o);
    EXPECT_EQ(e.signal, 0) << "ended by signal " << e.signal;
    EXPECT_EQ(e.exitCode, 0);
    EXPECT_EQ(framePngs(out).size(), 5u);
    EXPECT_TRUE(filesContaining(out, ".tmp").empty());
    EXPECT_EQ(lines(slurp(out / "stats.jsonl")).size(), 5u);
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"complete\"");
}

TEST(OutputStreams, VersionIntoAFullDiskFails) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
    const auto dir = freshTempDir("streams");
    const Ended e = toFullDisk("--version", dir / "log.txt");
    EXPECT_EQ(e.exitCode, 1) << e.output;
    EXPECT_NE(e.output.find(kNoRoom), std::string::npos) << e.output;
}

TEST(OutputStreams, InspectIntoAFullDiskFails) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
    const auto dir = freshTempDir("streams");
    const Ended e = toFullDisk("inspect generated:relic_room", dir / "log.txt");
    EXPECT_EQ(e.exitCode, 1) << e.output;
    EXPECT_NE(e.output.find(kNoRoom), std::string::npos) << e.output;
}

TEST(OutputStreams, CompareIntoAFullDiskFailsEvenPastAThreshold) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
    const auto dir = freshTempDir("streams");
    const Result r = run("render --scene generated:relic_room --frames 2 --resolution 16x16 --mode direct --out " +
                         (dir / "a").string());
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string a = (dir / "a" / "frame_0000.png").string(), b = (dir / "a" / "frame_0001.png").string();
    // The table's lines are the result: written nowhere, the command failed.
    const Ended same = toFullDisk("compare " + a + " " + a, dir / "same.log");
    EXPECT_EQ(same.exitCode, 1) << same.output;
    EXPECT_NE(same.output.find(kNoRoom), std::string::npos) << same.output;
    // Past a threshold (exit 3 with a readable table) the verdict is not readable either: 1.
    const Ended past = toFullDisk("compare " + a + " " + b + " --max-de00 0", dir / "past.log");
    EXPECT_EQ(past.exitCode, 1) << past.output;
    EXPECT_NE(past.output.find(kNoRoom), std::string::npos) << past.output;
}

// A result that a closed pipe refuses is a failure too (EPIPE, SIGPIPE ignored).
TEST(OutputStreams, InspectIntoAClosedPipeFailsWithoutASignal) {
    const auto dir = freshTempDir("streams");
    ChildOptions o;
    o.outputToClosedPipe = true;
    const Ended e = runVplpool(words("inspect generated:relic_room"), dir / "log.txt", o);
    EXPECT_EQ(e.signal, 0) << "ended by signal " << e.signal;
    EXPECT_EQ(e.exitCode, 1);
}
