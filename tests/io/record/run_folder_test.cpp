// What --resume reads back from an output folder: statistics rows, the run
// report's identity, which frames are complete; and the scene fingerprint.
#include "io/record/run_folder.h"
#include "io/sys/atomic_file.h"
#include "pipeline/error.h"
#include "test_util.h"

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

using namespace vpl;
namespace fs = std::filesystem;

namespace {

FrameStats row(int frame, double frameMs = 12.25) {
    FrameStats s;
    s.frame = frame;
    s.timeSec = frame / 24.0;
    s.mode = "pooled";
    s.pool.size = 10 + frame;
    s.pool.added = 3;
    s.frameMs = frameMs;
    s.pool.meanAge = 1.5;
    s.pool.totalFlux = 0.125;
    s.passMs = {{"gbuffer", 0.5}, {"direct", 1.75}};
    return s;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

const std::string kIdentity = R"({"version":"1","resolved_config":{"mode":"pooled","folder":"/a","frames":{"start":0,"end":3}}})";

// A folder as a finished run of frames 0-3 leaves it.
fs::path finishedRun(const std::string& tag) {
    const auto dir = vpltest::freshTempDir(tag);
    write(dir / "run.json", R"({"status":"interrupted","version":"1","gl":"x",)"
                            R"("resolved_config":{"mode":"pooled","folder":"/a","frames":{"start":0,"end":3}}})");
    std::vector<FrameStats> rows;
    for (int f = 0; f < 4; ++f) {
        rows.push_back(row(f));
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", f);
        write(dir / name, "png");
    }
    writeStatsFiles(dir.string(), {"gbuffer", "direct"}, rows);
    return dir;
}

FrameRange range(int start, int end) { return FrameRange{start, end, 24.f}; }

}  // namespace

TEST(StatsJsonl, RoundTripsRowsByteForByte) {
    const auto dir = vpltest::freshTempDir("runfolder");
    writeStatsFiles(dir.string(), {"gbuffer", "direct"}, {row(0), row(1, 3.0)});
    const auto rows = readStatsJsonl((dir / "stats.jsonl").string(), 100);
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(statsJsonLine(rows[1]), statsJsonLine(row(1, 3.0)));
    ASSERT_EQ(rows[0].passMs.size(), 2u);
    EXPECT_EQ(rows[0].passMs[1].first, "direct");  // the file's column order, not sorted
}

TEST(StatsJsonl, BadLineIsAnInputErrorAtItsLine) {
    const auto dir = vpltest::freshTempDir("runfolder");
    for (const std::string& bad : std::vector<std::string>{"{\"frame\":1", "{\"frame\":1}", statsJsonLine(row(1)) + " "}) {
        write(dir / "stats.jsonl", statsJsonLine(row(0)) + "\n" + bad + "\n");
        try {
            readStatsJsonl((dir / "stats.jsonl").string(), 100);
            ADD_FAILURE() << "accepted " << bad;
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().line, 2) << bad;
            EXPECT_NE(e.where().file.find("stats.jsonl"), std::string::npos);
        }
    }
}

// A row is appended with its newline in one write; a process killed part way
// leaves a prefix of it, with no newline, at the end: not a row, and no error.
TEST(StatsJsonl, LastLineCutShortIsDropped) {
    const auto dir = vpltest::freshTempDir("runfolder");
    const std::string whole = statsJsonLine(row(0)) + "\n" + statsJsonLine(row(1)) + "\n";
    const std::string next = statsJsonLine(row(2));
    for (const size_t cut : {size_t(1), size_t(20), next.size() - 1, next.size()}) {
        write(dir / "stats.jsonl", whole + next.substr(0, cut));
        const auto rows = readStatsJsonl((dir / "stats.jsonl").string(), 100);
        ASSERT_EQ(rows.size(), 2u) << "cut at " << cut;
        EXPECT_EQ(rows[1].frame, 1);
    }
    // A bad line that ends with its newline is still an error.
    write(dir / "stats.jsonl", whole + next.substr(0, 20) + "\n");
    EXPECT_THROW(readStatsJsonl((dir / "stats.jsonl").string(), 100), InputError);
}

// The statistics files grow in place, a row per frame: earlier rows are not
// written again (rewriting every row after every frame made long runs
// quadratic), and the files are the same bytes writeStatsFiles writes.
TEST(StatsFiles, AppendsARowPerFrameInPlace) {
    const auto dir = vpltest::freshTempDir("runfolder");
    StatsFiles files(dir.string(), {"gbuffer", "direct"}, {row(0)});
    struct stat before {}, after {};
    ASSERT_EQ(::stat((dir / "stats.jsonl").c_str(), &before), 0);
    files.append(row(1));
    files.append(row(2, 3.0));
    ASSERT_EQ(::stat((dir / "stats.jsonl").c_str(), &after), 0);
    EXPECT_EQ(before.st_ino, after.st_ino) << "stats.jsonl was replaced, not appended to";
    const std::string csv = read(dir / "stats.csv"), jsonl = read(dir / "stats.jsonl");
    const auto fresh = vpltest::freshTempDir("runfolder_whole");
    writeStatsFiles(fresh.string(), {"gbuffer", "direct"}, {row(0), row(1), row(2, 3.0)});
    EXPECT_EQ(csv, read(fresh / "stats.csv"));
    EXPECT_EQ(jsonl, read(fresh / "stats.jsonl"));
}

TEST(ResumePoint, NoRunReportMeansNothingToResume) {
    const auto dir = vpltest::freshTempDir("runfolder");
    const ResumePoint p = findResumePoint(dir.string(), kIdentity, {}, OutputSettings{}, range(0, 3));
    EXPECT_FALSE(p.previousRun);
    EXPECT_TRUE(p.completed.empty());
}

TEST(ResumePoint, CompleteFramesAreTheLeadingOnesWithFilesAndRows) {
    const auto dir = finishedRun("runfolder");
    ResumePoint p = findResumePoint(dir.string(), kIdentity, {}, OutputSettings{}, range(0, 3));
    EXPECT_TRUE(p.previousRun);
    EXPECT_EQ(p.previousStatus, "interrupted");
    EXPECT_EQ(p.completed.size(), 4u);
    fs::remove(dir / "frame_0002.png");
    p = findResumePoint(dir.string(), kIdentity, {}, OutputSettings{}, range(0, 3));
    ASSERT_EQ(p.completed.size(), 2u);
    EXPECT_EQ(p.completed[1].frame, 1);
    // An EXR the settings ask for is part of a complete frame too.
    OutputSettings withExr;
    withExr.exr = true;
    EXPECT_TRUE(findResumePoint(dir.string(), kIdentity, {}, withExr, range(0, 3)).completed.empty());
}

TEST(ResumePoint, DifferentRunIsRefusedNamingEachValue) {
    const auto dir = finishedRun("runfolder");
    const std::string other = R"({"version":"2","resolved_config":{"mode":"direct","folder":"/b","frames":{"start":0,"end":3}}})";
    try {
        findResumePoint(dir.string(), other, {}, OutputSettings{}, range(0, 3));
        ADD_FAILURE() << "accepted a different run";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(e.where().file.find("run.json"), std::string::npos);
        EXPECT_NE(msg.find("version is \"2\" now, \"1\" in run.json"), std::string::npos) << msg;
        EXPECT_NE(msg.find("resolved_config.mode is \"direct\" now, \"pooled\" in run.json"), std::string::npos) << msg;
        EXPECT_NE(msg.find("resolved_config.folder"), std::string::npos) << msg;
    }
    // Values at ignored pointers may differ; members only run.json has ("gl", "status") are not compared.
    const std::string moved = R"({"version":"1","resolved_config":{"mode":"pooled","folder":"/b","frames":{"start":0,"end":9}}})";
    const auto p = findResumePoint(dir.string(), moved, {"/resolved_config/folder", "/resolved_config/frames/end"},
                                   OutputSettings{}, range(0, 9));
    EXPECT_EQ(p.completed.size(), 4u);
}

TEST(ResumePoint, RangeEndingBeforeFinishedFramesIsRefused) {
    const auto dir = finishedRun("runfolder");
    EXPECT_THROW(findResumePoint(dir.string(), kIdentity, {"/resolved_config/frames/end"}, OutputSettings{}, range(0, 2)),
                 InputError);
}

TEST(SceneFingerprint, FollowsTheFilesTheLoaderRead) {
    const auto dir = vpltest::freshTempDir("runfolder");
    write(dir / "s.gltf", "{}");
    write(dir / "a.bin", "0123");
    const std::vector<std::string> files = {(dir / "s.gltf").string(), (dir / "a.bin").string()};
    const std::string first = sceneFingerprint((dir / "s.gltf").string(), files);
    EXPECT_EQ(sceneFingerprint((dir / "s.gltf").string(), files), first);
    write(dir / "a.bin", "0124");
    EXPECT_NE(sceneFingerprint((dir / "s.gltf").string(), files), first);
    EXPECT_NE(sceneFingerprint("generated:relic_room", {}), sceneFingerprint("generated:two_rooms", {}));
    EXPECT_THROW(sceneFingerprint((dir / "missing.glb").string(), {(dir / "missing.glb").string()}), RuntimeFailure);
}

// A 3 GB stats.jsonl under --resume ended "out of memory": its size is checked
// against the frames it can describe before it is read. A FIFO in its place
// (or run.json's) hung the run for ever.
TEST(StatsJsonl, AFileTooLargeForItsRunOrNotARegularFileIsRefusedBeforeReading) {
    const auto dir = vpltest::freshTempDir("stats");
    const std::string stats = (dir / "stats.jsonl").string();
    write(stats, "");
    ASSERT_EQ(::truncate(stats.c_str(), off_t(3) << 30), 0);  // sparse
    try {
        readStatsJsonl(stats, 100);
        ADD_FAILURE() << "a 3 GiB stats.jsonl was read";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, stats);
        EXPECT_NE(e.message().find("is 3.0 GiB, more than the"), std::string::npos) << e.what();
    }
    fs::remove(stats);
    ASSERT_EQ(::mkfifo(stats.c_str(), 0600), 0);
    EXPECT_THROW(readStatsJsonl(stats, 100), InputError);
    const std::string run = (dir / "run.json").string();
    ASSERT_EQ(::mkfifo(run.c_str(), 0600), 0);
    EXPECT_THROW(readRunJsonText(run), InputError);
}

// farm merge removed a chunk folder whole, whatever it held (notes.txt,
// sub/thesis.tex of a folder a job file named): only this program's files go.
TEST(OwnFiles, RemovingAFoldersOwnFilesKeepsEverythingElse) {
    const auto dir = vpltest::freshTempDir("own");
    OutputSettings output;  // frame_%04d, PNG
    for (const char* name : {"frame_0000.png", "frame_0001.png", "frame_0001_diff.png", "stats.csv", "stats.jsonl",
                             "run.json", "report.html", "contact_sheet.png", ".vplpool.lock"})
        write(dir / name, "x");
    write(dir / "notes.txt", "mine");
    fs::create_directories(dir / "sub");
    write(dir / "sub" / "thesis.tex", "mine too");
    write(dir / "frame_0002.png.tmp-999999999", "a dead writer's");  // no such process
    fs::create_symlink(dir / "notes.txt", dir / "frame_0003.png");   // a link under our name is not ours
    const std::vector<std::string> left = removeOwnFiles(dir.string(), output);
    EXPECT_EQ(left, (std::vector<std::string>{"frame_0003.png", "notes.txt", "sub"}));
    EXPECT_EQ(read(dir / "notes.txt"), "mine");
    EXPECT_EQ(read(dir / "sub" / "thesis.tex"), "mine too");
    EXPECT_FALSE(fs::exists(dir / "frame_0000.png"));
    EXPECT_FALSE(fs::exists(dir / ".vplpool.lock"));
    EXPECT_FALSE(fs::exists(dir / "frame_0002.png.tmp-999999999"));
    // With only its own files, the folder goes too.
    const auto own = vpltest::freshTempDir("own_only");
    write(own / "frame_0000.png", "x");
    EXPECT_TRUE(removeOwnFiles(own.string(), output).empty());
    EXPECT_FALSE(fs::exists(own));
    EXPECT_TRUE(isOwnOutputName(output, "video.mp4"));
    EXPECT_FALSE(isOwnOutputName(output, "notes.txt"));
    EXPECT_FALSE(isOwnOutputName(output, "frame_0000.png.tmp-12"));
}
