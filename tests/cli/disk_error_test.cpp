// Output that cannot be written is reported when it happens, naming the file
// and the system's reason, with exit code 1; the frames written before stay
// whole and listed, and no temporary file remains.
#include "process_util.h"

#include <sys/mount.h>

#include <cerrno>
#include <cstring>

using namespace vpltest;

namespace {

// The embedded default config (the relic room under its moving spot), small and direct.
const std::string kDirect = "render --resolution 16x16 --mode direct --frames ";

void expectNoTemporaryFiles(const fs::path& out) {
    const auto left = filesContaining(out, ".tmp");
    EXPECT_TRUE(left.empty()) << "left behind: " << left[0];
}

}  // namespace

// A full disk, made real without root: RLIMIT_FSIZE in the child (SIGXFSZ
// ignored) makes write() fail with EFBIG once a file would pass the limit, as
// ENOSPC does on a full disk. stats.jsonl grows by a row per frame, so with the
// limit set between its size after k and k+1 frames, frame k is the first to
// fail, at its statistics, after its image was written.
TEST(DiskError, FullDiskMidRunNamesTheFileAndKeepsEarlierFrames) {
    const auto dir = freshTempDir("diskerr");
    // A free run of the same render gives the sizes to aim the limit at.
    const Ended free = runVplpool(words(kDirect + "0-19 --out " + (dir / "free").string()), dir / "free.log");
    ASSERT_EQ(free.exitCode, 0) << free.output;
    const auto rows = lines(slurp(dir / "free" / "stats.jsonl"));
    // The limit must let run.json (rewritten with an error at the end) and the images through.
    std::uintmax_t floor = fs::file_size(dir / "free" / "run.json") + 1024;
    for (const auto& png : framePngs(dir / "free")) floor = std::max(floor, fs::file_size(dir / "free" / png));
    std::uintmax_t size = 0;
    int k = 0;
    while (k < int(rows.size()) && size + rows[size_t(k)].size() + 1 <= floor) size += rows[size_t(k++)].size() + 1;
    ASSERT_LT(k + 1, int(rows.size())) << "rows too short for the test's limit";
    // k rows fit and row k does not: half a row to spare, since timing columns vary in length run to run.
    size += rows[size_t(k)].size() + 1 + rows[size_t(k)].size() / 2;
    ++k;
    const auto out = dir / "full";
    const Ended e = runVplpool(words(kDirect + "0-19 --out " + out.string()), dir / "full.log",
                               ChildOptions{rlim_t(size)});
    EXPECT_EQ(e.exitCode, 1) << e.output;
    EXPECT_NE(e.output.find("cannot write '" + (out / "stats.jsonl").string() + "': File too large"), std::string::npos)
        << e.output;
    expectNoTemporaryFiles(out);
    // Frames 0..k-1 are complete and listed; the failed frame k is not listed.
    EXPECT_EQ(lines(slurp(out / "stats.jsonl")).size(), size_t(k));
    for (int f = 0; f < k; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", f);
        EXPECT_TRUE(isWholePng(out / name)) << name;
        EXPECT_EQ(slurp(out / name), slurp(dir / "free" / name)) << name;
    }
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"failed\"");
    EXPECT_EQ(runJsonValue(out / "run.json", "frames_written"), std::to_string(k));

    // With room again, --resume finishes the sequence.
    const Ended resumed = runVplpool(words(kDirect + "0-19 --resume --out " + out.string()), dir / "resume.log");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.output;
    EXPECT_NE(resumed.output.find("resuming at frame " + std::to_string(k)), std::string::npos) << resumed.output;
    EXPECT_EQ(statsWithoutTimes(out / "stats.csv"), statsWithoutTimes(dir / "free" / "stats.csv"));
}

// `ulimit -f` in a shell sets the same limit but leaves SIGXFSZ at its default
// action, which ends a process silently (exit 153) with a temporary file left.
// vplpool ignores the signal itself, so the write fails with EFBIG and is
// reported as above. The limit lets run.json (about 6 kB with the effect plan and
// the effects decision) and the 16x16 images through and stops stats.jsonl within
// the 20 frames (~470 bytes a row).
TEST(DiskError, FileSizeLimitFromAShellIsReportedNotFatal) {
    const auto dir = freshTempDir("diskerr");
    const auto out = dir / "out";
    ChildOptions limit{rlim_t(7680)};
    limit.ignoreFileSizeSignal = false;
    const Ended e = runVplpool(words(kDirect + "0-19 --out " + out.string()), dir / "log.txt", limit);
    EXPECT_EQ(e.signal, 0) << "ended by signal " << e.signal << "\n" << e.output;
    EXPECT_EQ(e.exitCode, 1) << e.output;
    EXPECT_NE(e.output.find("cannot write '" + (out / "stats.jsonl").string() + "': File too large"), std::string::npos)
        << e.output;
    expectNoTemporaryFiles(out);
    const auto rows = lines(slurp(out / "stats.jsonl"));
    EXPECT_GE(rows.size(), 1u);
    EXPECT_LT(rows.size(), 20u);
    for (const auto& row : rows) EXPECT_EQ(row.back(), '}') << "a whole row: " << row;
    EXPECT_EQ(lines(slurp(out / "stats.csv")).size(), rows.size() + 1) << "the CSV lists the same frames";
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"failed\"");
    EXPECT_EQ(runJsonValue(out / "run.json", "frames_written"), std::to_string(rows.size()));
}

// A real full disk where the test can make one: a 64 KiB tmpfs, which needs
// root (containers that refuse the mount skip too; the RLIMIT_FSIZE test above
// takes the same code path with EFBIG instead of ENOSPC).
TEST(DiskError, FullFileSystemIsReportedAsNoSpace) {
    if (::geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
    const auto dir = freshTempDir("diskerr");
    const auto small = dir / "small";
    fs::create_directories(small);
    if (::mount("tmpfs", small.c_str(), "tmpfs", 0, "size=64k") != 0)
        GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
    struct Unmount {
        fs::path at;
        ~Unmount() { ::umount2(at.c_str(), MNT_DETACH); }
    } unmount{small};
    const auto out = small / "out";
    const Ended e = runVplpool(words(kDirect + "0-199 --out " + out.string()), dir / "log.txt");
    EXPECT_EQ(e.exitCode, 1) << e.output;
    EXPECT_NE(e.output.find("No space left on device"), std::string::npos) << e.output;
    EXPECT_NE(e.output.find(std::string("'").append(out.string()).append("/")), std::string::npos)
        << "names the file: " << e.output;
    expectNoTemporaryFiles(out);
    const auto rows = lines(slurp(out / "stats.jsonl"));
    EXPECT_GE(rows.size(), 1u);
    EXPECT_LT(rows.size(), 200u);
    for (size_t f = 0; f < rows.size(); ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04zu.png", f);
        EXPECT_TRUE(isWholePng(out / name)) << name;
    }
}

// A file that cannot be replaced (a folder stands in its place) stops the run
// at that frame, whoever runs the test (root included).
TEST(DiskError, UnreplaceableFrameFileNamesItAndKeepsEarlierFrames) {
    const auto dir = freshTempDir("diskerr");
    const auto out = dir / "out";
    fs::create_directories(out / "frame_0002.png");
    const Ended e = runVplpool(words(kDirect + "0-4 --out " + out.string()), dir / "log.txt");
    EXPECT_EQ(e.exitCode, 1) << e.output;
    const std::string blocked = (out / "frame_0002.png").string();
    EXPECT_NE(e.output.find(std::string("'").append(blocked).append("': it is a folder")), std::string::npos) << e.output;
    expectNoTemporaryFiles(out);
    EXPECT_EQ(lines(slurp(out / "stats.jsonl")).size(), 2u);
    EXPECT_TRUE(isWholePng(out / "frame_0000.png"));
    EXPECT_TRUE(isWholePng(out / "frame_0001.png"));
    EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"failed\"");
}

// A folder without write permission is refused before rendering. Root writes
// anywhere regardless of permissions, so there the test cannot make one; the
// cases above and Cli.UnwritableOutputIsAFailureWithOne (a path under a
// regular file) cover what root can meet.
TEST(DiskError, ReadOnlyFolderIsRefusedNamingIt) {
    if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions do not stop root's writes";
    const auto dir = freshTempDir("diskerr");
    const auto out = dir / "out";
    fs::create_directories(out);
    fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec);
    const Ended e = runVplpool(words(kDirect + "0-1 --out " + out.string()), dir / "log.txt");
    fs::permissions(out, fs::perms::owner_all);
    EXPECT_EQ(e.exitCode, 1) << e.output;
    EXPECT_NE(e.output.find(out.string()), std::string::npos) << e.output;
    EXPECT_NE(e.output.find("Permission denied"), std::string::npos) << e.output;
    EXPECT_TRUE(filesContaining(out, "").empty());
}
