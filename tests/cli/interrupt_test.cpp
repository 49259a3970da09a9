// SIGINT and SIGTERM during `vplpool render`: the frame in progress completes,
// statistics and run.json describe exactly the frames on disk, no temporary
// file stays behind, and the process ends by the signal (a shell's $? is
// 130 / 143). Renders are 64x64 direct frames (a few ms each, far more frames
// than a test waits for), so the signal always lands mid-sequence.
#include "process_util.h"

using namespace vpltest;

namespace {

const std::vector<std::string> kLongDirect = words(
    "render --scene generated:relic_room --frames 0-999 --resolution 64x64 --mode direct --exr --out");

// Checks what an interrupted render left: `frames` whole frames (0..frames-1),
// one stats row per frame, and no temporary file.
void expectWholeFrames(const fs::path& out, int frames) {
    EXPECT_TRUE(filesContaining(out, ".tmp").empty()) << "left behind: " << filesContaining(out, ".tmp")[0];
    EXPECT_EQ(int(framePngs(out).size()), frames);
    EXPECT_EQ(int(filesContaining(out, ".exr").size()), frames);
    const auto rows = lines(slurp(out / "stats.jsonl"));
    ASSERT_EQ(int(rows.size()), frames);
    EXPECT_EQ(int(lines(slurp(out / "stats.csv")).size()), frames + 1);
    for (int f = 0; f < frames; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d", f);
        EXPECT_TRUE(isWholePng(out / (std::string(name) + ".png"))) << name;
        // 64x64 RGB float scanlines plus the header writeExr writes.
        EXPECT_GT(fs::file_size(out / (std::string(name) + ".exr")), 64u * 64u * 12u) << name;
        EXPECT_EQ(rows[size_t(f)].rfind("{\"frame\":" + std::to_string(f) + ",", 0), 0u) << rows[size_t(f)];
    }
}

void interruptOnce(int sig, const char* name) {
    const auto dir = freshTempDir("interrupt");
    const auto out = dir / "out";
    Child child(kLongDirect + std::vector<std::string>{out.string()}, dir / "log.txt");
    ASSERT_TRUE(child.waitForFile(out / "frame_0000.png")) << child.wait().output;
    child.signal(sig);
    const Ended e = child.wait();
    EXPECT_EQ(e.signal, sig) << "exit code " << e.exitCode << "\n" << e.output;
    EXPECT_NE(e.output.find(std::string("interrupted by ") + name), std::string::npos) << e.output;
    EXPECT_NE(e.output.find("--resume"), std::string::npos) << e.output;
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"interrupted\"");
    EXPECT_EQ(runJsonValue(out / "run.json", "signal"), std::string("\"") + name + "\"");
    const int written = std::stoi(runJsonValue(out / "run.json", "frames_written"));
    EXPECT_GE(written, 1);
    EXPECT_LT(written, 1000);
    expectWholeFrames(out, written);
}

}  // namespace

TEST(Interrupt, SigintFinishesTheFrameAndRecordsTheRun) { interruptOnce(SIGINT, "SIGINT"); }

TEST(Interrupt, SigtermFinishesTheFrameAndRecordsTheRun) { interruptOnce(SIGTERM, "SIGTERM"); }

// A second Ctrl-C does not wait for the frame: the process ends at once, and
// still only whole files remain. Both signals come while frame 1 renders (an
// allsm frame: 2048 VPL shadow maps, about 0.4 s on llvmpipe), the second once
// the first was handled (signals that arrive together count as one). On a
// loaded machine the frame can still end between the two signals; then the
// clean stop finished first (run.json says so) and the case was not reached,
// so it is tried again, up to three times.
TEST(Interrupt, SecondSigintStopsAtOnceLeavingOnlyWholeFiles) {
    for (int attempt = 1;; ++attempt) {
        const auto dir = freshTempDir("interrupt");
        const auto out = dir / "out";
        Child child(words("render --scene generated:relic_room --frames 0-99 --resolution 128x128 --mode allsm "
                          "--vpls 2048 --exr --out " + out.string()),
                    dir / "log.txt");
        // Progress is reported once frame 0 is complete, just before frame 1 starts.
        ASSERT_TRUE(child.waitForOutput("frame 0 (1/100)")) << child.wait().output;
        child.signal(SIGINT);
        ASSERT_TRUE(child.waitForOutput("stopping after this frame")) << child.wait().output;
        child.signal(SIGINT);
        const Ended e = child.wait();
        EXPECT_EQ(e.signal, SIGINT) << e.output;
        const std::string status = runJsonValue(out / "run.json", "status");
        if (status == "\"interrupted\"" && attempt < 3) continue;  // frame 1 ended before the second signal
        // It ended before the clean stop could write its report.
        EXPECT_EQ(e.output.find("interrupted by SIGINT"), std::string::npos) << e.output;
        EXPECT_EQ(status, "\"running\"") << "frame 1 ended before the second signal in all three attempts";
        EXPECT_TRUE(filesContaining(out, ".tmp").empty()) << "left behind: " << filesContaining(out, ".tmp")[0];
        // The frames the statistics list are whole; a frame whose row never came is not listed.
        const int rows = int(lines(slurp(out / "stats.jsonl")).size());
        EXPECT_GE(rows, 1);
        EXPECT_LE(rows, int(framePngs(out).size()));
        for (const auto& png : framePngs(out)) EXPECT_TRUE(isWholePng(out / png)) << png;
        return;
    }
}

// The longest ranges take seconds to check before the first render; the first
// Ctrl-C stops that check too (it was ignored for the 25 s that 100 million
// frames took), ending by the signal with nothing written.
TEST(Interrupt, SigintWhileCheckingALongRangeStopsBeforeAnythingIsWritten) {
    const auto dir = freshTempDir("interrupt");
    const auto out = dir / "out";
    Child child(words("render --scene generated:relic_room --frames 10000000 --resolution 8x8 --mode direct --out " +
                      out.string()),
                dir / "log.txt");
    ASSERT_TRUE(child.waitForOutput("checking the 10000000 frames", 30)) << slurp(dir / "log.txt");  // the child is killed
    child.signal(SIGINT);
    const Ended e = child.wait();
    EXPECT_EQ(e.signal, SIGINT) << "exit code " << e.exitCode << "\n" << e.output;
    EXPECT_NE(e.output.find("interrupted by SIGINT while checking the 10000000 frames, before writing anything"),
              std::string::npos)
        << e.output;
    EXPECT_FALSE(fs::exists(out));
}

// An interrupt stops a batch: the config being rendered stops after its frame,
// later configs do not start, and the summary says so.
TEST(Interrupt, StopsABatchAndPrintsTheSummary) {
    const auto dir = freshTempDir("interrupt");
    for (const char* name : {"first", "second"})
        writeText(dir / (std::string(name) + ".yaml"),
                  std::string("scene: generated:relic_room\nresolution: [64, 64]\nframes: {start: 0, end: 999}\n"
                              "render:\n  mode: direct\noutput:\n  folder: ") + name + "\n");
    Child child({"render", (dir / "first.yaml").string(), (dir / "second.yaml").string()}, dir / "log.txt");
    ASSERT_TRUE(child.waitForFile(dir / "first" / "frame_0000.png")) << child.wait().output;
    child.signal(SIGINT);
    const Ended e = child.wait();
    EXPECT_EQ(e.signal, SIGINT) << e.output;
    EXPECT_NE(e.output.find("batch interrupted by SIGINT: 1 of 2 configs not started"), std::string::npos) << e.output;
    EXPECT_NE(e.output.find("not started: " + (dir / "second.yaml").string()), std::string::npos) << e.output;
    EXPECT_EQ(runJsonValue(dir / "first" / "run.json", "status"), "\"interrupted\"");
    EXPECT_FALSE(fs::exists(dir / "second"));
}

// A run killed outright (SIGKILL: no handler runs) can leave a temporary file;
// the next render into the folder removes it.
TEST(Interrupt, NextRunRemovesTemporaryFilesOfAKilledRun) {
    const auto dir = freshTempDir("interrupt");
    const auto out = dir / "out";
    fs::create_directories(out);
    // A pid that no process has: above the kernel's pid_max limit of 2^22.
    writeText(out / "frame_0000.png.tmp-4999999", "partial");
    const Ended e = runVplpool(words("render --scene generated:relic_room --frames 1 --resolution 16x16 --mode direct --out " +
                                     out.string()),
                               dir / "log.txt");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_FALSE(fs::exists(out / "frame_0000.png.tmp-4999999"));
    EXPECT_NE(e.output.find("removed 1 temporary file"), std::string::npos) << e.output;
}
