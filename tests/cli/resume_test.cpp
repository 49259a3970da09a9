// `vplpool render --resume`: a sequence continued in its output folder gives
// the same images (byte for byte, PNG and EXR) and statistics (timings aside)
// as one uninterrupted run. Pooled mode is the one that matters: its VPL pool
// carries state from frame to frame, so resuming must rebuild it. 64x64 with
// 64 VPLs keeps a pooled frame near 60 ms on llvmpipe.
#include "process_util.h"

using namespace vpltest;

namespace {

// The embedded default config: its spot light sweeps, so the pool retires and
// adds VPLs every frame and frames after a resume depend on the pool's history.
std::vector<std::string> pooled(const std::string& frames, const fs::path& out) {
    return words("render --frames " + frames +
                 " --resolution 64x64 --vpls 64 --mode pooled --exr --out " + out.string());
}

// Every frame file and the statistics of `a` equal `b`'s.
void expectSameSequence(const fs::path& a, const fs::path& b, int frames) {
    for (int f = 0; f < frames; ++f)
        for (const char* ext : {".png", ".exr"}) {
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04d%s", f, ext);
            ASSERT_TRUE(fs::exists(a / name)) << name;
            EXPECT_EQ(slurp(a / name), slurp(b / name)) << name << " differs";
        }
    EXPECT_EQ(int(framePngs(a).size()), frames);
    EXPECT_EQ(statsWithoutTimes(a / "stats.csv"), statsWithoutTimes(b / "stats.csv"));
    EXPECT_EQ(lines(slurp(a / "stats.jsonl")).size(), size_t(frames));
    EXPECT_TRUE(filesContaining(a, ".tmp").empty());
}

}  // namespace

// A run of frames 0-3, then --resume with 0-7: the first four frames are kept
// (their files and stats rows untouched), replayed to rebuild the pool, and
// frames 4-7 match an uninterrupted 0-7 run.
TEST(Resume, PooledContinuationMatchesAnUninterruptedRun) {
    const auto dir = freshTempDir("resume");
    ASSERT_EQ(runVplpool(pooled("0-7", dir / "whole"), dir / "whole.log").exitCode, 0) << slurp(dir / "whole.log");
    ASSERT_EQ(runVplpool(pooled("0-3", dir / "parts"), dir / "first.log").exitCode, 0) << slurp(dir / "first.log");
    const std::string firstRows = slurp(dir / "parts" / "stats.jsonl");
    const std::string firstPng = slurp(dir / "parts" / "frame_0002.png");
    const auto firstTime = fs::last_write_time(dir / "parts" / "frame_0002.png");

    const Ended e = runVplpool(pooled("0-7", dir / "parts") + std::vector<std::string>{"--resume"}, dir / "resume.log");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("resuming at frame 4: frames 0-3 complete (stepping the VPL pool through them again"),
              std::string::npos)
        << e.output;
    expectSameSequence(dir / "parts", dir / "whole", 8);
    // The kept rows are the first run's, timings included; the kept frames were not rewritten.
    EXPECT_EQ(slurp(dir / "parts" / "stats.jsonl").rfind(firstRows, 0), 0u);
    EXPECT_EQ(fs::last_write_time(dir / "parts" / "frame_0002.png"), firstTime);
    EXPECT_EQ(slurp(dir / "parts" / "frame_0002.png"), firstPng);
    EXPECT_EQ(runJsonValue(dir / "parts" / "run.json", "status"), "\"complete\"");
    EXPECT_EQ(runJsonValue(dir / "parts" / "run.json", "resumed_frames"), "4");
    EXPECT_EQ(runJsonValue(dir / "parts" / "run.json", "replayed_frames"), "4");
    EXPECT_EQ(runJsonValue(dir / "parts" / "run.json", "frames_written"), "8");
}

// The real case: Ctrl-C somewhere in the sequence, then the same command with --resume.
TEST(Resume, AfterSigintMatchesAnUninterruptedRun) {
    const auto dir = freshTempDir("resume");
    const int frames = 16;
    const std::string range = "0-" + std::to_string(frames - 1);
    ASSERT_EQ(runVplpool(pooled(range, dir / "whole"), dir / "whole.log").exitCode, 0) << slurp(dir / "whole.log");
    {
        Child child(pooled(range, dir / "parts"), dir / "first.log");
        ASSERT_TRUE(child.waitForFile(dir / "parts" / "frame_0001.png")) << child.wait().output;
        child.signal(SIGINT);
        const Ended e = child.wait();
        ASSERT_EQ(e.signal, SIGINT) << e.output;
    }
    const int written = std::stoi(runJsonValue(dir / "parts" / "run.json", "frames_written"));
    ASSERT_LT(written, frames) << "the run ended before the signal came: nothing left to resume";
    const Ended e = runVplpool(pooled(range, dir / "parts") + std::vector<std::string>{"--resume"}, dir / "resume.log");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("resuming at frame " + std::to_string(written)), std::string::npos) << e.output;
    expectSameSequence(dir / "parts", dir / "whole", frames);
}

// A process killed while appending a frame's rows (SIGKILL, power loss) leaves
// them cut short, without their newline. --resume drops the partial row (the
// frame is not complete), renders that frame again, and the sequence matches
// an uninterrupted run. Before rows were appended, such a line was an error.
TEST(Resume, RowsCutShortByAKillAreDroppedAndRenderedAgain) {
    const auto dir = freshTempDir("resume");
    ASSERT_EQ(runVplpool(pooled("0-5", dir / "whole"), dir / "whole.log").exitCode, 0) << slurp(dir / "whole.log");
    ASSERT_EQ(runVplpool(pooled("0-3", dir / "parts"), dir / "first.log").exitCode, 0) << slurp(dir / "first.log");
    // Frame 3's rows as a kill in the middle of appending them leaves them, and run.json as a killed run's.
    const auto cutLastRow = [&](const char* file) {
        std::string text = slurp(dir / "parts" / file);
        const auto start = text.rfind('\n', text.size() - 2) + 1;
        text.resize(start + (text.size() - start) / 2);
        writeText(dir / "parts" / file, text);
    };
    cutLastRow("stats.jsonl");
    cutLastRow("stats.csv");
    std::string run = slurp(dir / "parts" / "run.json");
    const std::string complete = "\"status\": \"complete\"";
    ASSERT_NE(run.find(complete), std::string::npos) << run;
    run.replace(run.find(complete), complete.size(), "\"status\": \"running\"");
    writeText(dir / "parts" / "run.json", run);
    const Ended e = runVplpool(pooled("0-5", dir / "parts") + std::vector<std::string>{"--resume"}, dir / "resume.log");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("resuming at frame 3: frames 0-2 complete"), std::string::npos) << e.output;
    expectSameSequence(dir / "parts", dir / "whole", 6);
}

// "Complete" is per frame, in order: every file and the stats row. A frame whose
// file is gone is rendered again, and so is every frame after it.
TEST(Resume, MissingFrameFileIsRenderedAgainFromThere) {
    const auto dir = freshTempDir("resume");
    ASSERT_EQ(runVplpool(pooled("0-3", dir / "whole"), dir / "whole.log").exitCode, 0) << slurp(dir / "whole.log");
    ASSERT_EQ(runVplpool(pooled("0-3", dir / "parts"), dir / "first.log").exitCode, 0) << slurp(dir / "first.log");
    fs::remove(dir / "parts" / "frame_0001.exr");
    const Ended e = runVplpool(pooled("0-3", dir / "parts") + std::vector<std::string>{"--resume"}, dir / "resume.log");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("resuming at frame 1: frame 0 complete"), std::string::npos) << e.output;
    expectSameSequence(dir / "parts", dir / "whole", 4);
}

// Direct frames depend on no earlier frame: resuming skips the complete ones
// without rendering them, and still matches.
TEST(Resume, DirectModeSkipsCompleteFramesWithoutReplay) {
    const auto dir = freshTempDir("resume");
    const std::string args = "render --scene generated:relic_room --resolution 64x64 --mode direct --exr --frames ";
    ASSERT_EQ(runVplpool(words(args + "0-5 --out " + (dir / "whole").string()), dir / "whole.log").exitCode, 0);
    ASSERT_EQ(runVplpool(words(args + "0-2 --out " + (dir / "parts").string()), dir / "first.log").exitCode, 0);
    const Ended e = runVplpool(words(args + "0-5 --resume --out " + (dir / "parts").string()), dir / "resume.log");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("resuming at frame 3: frames 0-2 complete\n"), std::string::npos) << e.output;
    EXPECT_EQ(runJsonValue(dir / "parts" / "run.json", "replayed_frames"), "0");
    expectSameSequence(dir / "parts", dir / "whole", 6);
}

// A folder that holds a different render is refused before anything is
// written, naming run.json and each value that differs; so is a range that
// would drop frames already finished. A finished sequence is left as it is.
TEST(Resume, RefusesADifferentRenderAndKeepsAFinishedOne) {
    const auto dir = freshTempDir("resume");
    const auto out = dir / "out";
    ASSERT_EQ(runVplpool(pooled("0-3", out), dir / "first.log").exitCode, 0) << slurp(dir / "first.log");
    const std::string runBefore = slurp(out / "run.json");

    Ended e = runVplpool(words("render --frames 0-3 --resolution 32x32 --vpls 64 --mode direct "
                               "--exr --resume --out " + out.string()),
                         dir / "changed.log");
    EXPECT_EQ(e.exitCode, 2) << e.output;
    EXPECT_NE(e.output.find((out / "run.json").string()), std::string::npos) << e.output;
    EXPECT_NE(e.output.find("resolved_config.render.mode is \"direct\" now, \"pooled\" in run.json"), std::string::npos)
        << e.output;
    EXPECT_NE(e.output.find("resolved_config.resolution is [32,32] now, [64,64] in run.json"), std::string::npos)
        << e.output;
    EXPECT_EQ(slurp(out / "run.json"), runBefore);

    e = runVplpool(pooled("0-1", out) + std::vector<std::string>{"--resume"}, dir / "shorter.log");
    EXPECT_EQ(e.exitCode, 2) << e.output;
    EXPECT_NE(e.output.find("finished frame 3, past the last frame asked for now (1)"), std::string::npos) << e.output;

    e = runVplpool(pooled("0-3", out) + std::vector<std::string>{"--resume"}, dir / "again.log");
    EXPECT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("all 4 frames in " + out.string() + " are already complete"), std::string::npos) << e.output;
    EXPECT_EQ(lines(slurp(out / "stats.jsonl")).size(), 4u);
    EXPECT_EQ(slurp(out / "run.json"), runBefore);
}

// A render without --resume replaces what the folder held: if it is stopped
// before its first frame, the earlier render's frames must not count as its own.
TEST(Resume, AnotherRenderInTheFolderDoesNotInheritItsFrames) {
    const auto dir = freshTempDir("resume");
    const auto out = dir / "out";
    ASSERT_EQ(runVplpool(pooled("0-3", out), dir / "first.log").exitCode, 0) << slurp(dir / "first.log");
    // SIGINT before the first frame: the flag is set while the scene loads, the loop stops at once.
    {
        Child child(words("render --frames 0-3 --resolution 64x64 --vpls 64 --mode direct --exr --out " + out.string()),
                    dir / "second.log");
        ASSERT_TRUE(child.waitForOutput("GL_RENDERER")) << child.wait().output;
        child.signal(SIGINT);
        ASSERT_EQ(child.wait().signal, SIGINT);
    }
    const int written = std::stoi(runJsonValue(out / "run.json", "frames_written"));
    EXPECT_EQ(int(lines(slurp(out / "stats.jsonl")).size()), written);
    const Ended e = runVplpool(words("render --frames 0-3 --resolution 64x64 --vpls 64 --mode direct --exr --resume --out " +
                                     out.string()),
                               dir / "resume.log");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_EQ(e.output.find("resuming at frame 4"), std::string::npos) << e.output;
    for (const auto& row : lines(slurp(out / "stats.jsonl"))) EXPECT_NE(row.find("\"mode\":\"direct\""), std::string::npos);
}

// --resume in a folder with no earlier run simply renders: scripts can always pass it.
TEST(Resume, WithNothingToResumeRendersFromTheStart) {
    const auto dir = freshTempDir("resume");
    const Ended e = runVplpool(words("render --scene generated:relic_room --frames 2 --resolution 16x16 --mode direct "
                                     "--resume --out " + (dir / "out").string()),
                               dir / "log.txt");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("nothing to resume"), std::string::npos) << e.output;
    EXPECT_TRUE(fs::exists(dir / "out" / "frame_0001.png"));
}

// The fingerprint hashes the files the loader read. A '+' in a URI is a space
// to the loader (as to tinygltf), so the buffer "a+b.bin" is the file
// "a b.bin": a second URI parser that kept the '+' hashed nothing and let a
// changed buffer pass for the same render.
TEST(Resume, AChangedBufferOfTheSceneIsADifferentRender) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = freshTempDir("resume");
    std::string gltf = slurp(fs::path(scenes) / "animated_cube" / "03_animated_cube.gltf");
    const std::string bin = "03_animated_cube.bin";
    const auto at = gltf.find(bin);
    ASSERT_NE(at, std::string::npos);
    gltf.replace(at, bin.size(), "a+b.bin");
    fs::create_directories(dir / "scene");
    writeText(dir / "scene" / "cube.gltf", gltf);
    std::string bytes = slurp(fs::path(scenes) / "animated_cube" / bin);
    writeText(dir / "scene" / "a b.bin", bytes);
    const std::string args = "render " + (dir / "scene" / "cube.gltf").string() +
                             " --frames 2 --resolution 16x16 --mode direct --out " + (dir / "out").string();
    ASSERT_EQ(run(args).code, 0);
    // Byte 0 is the first index of the cube's first triangle (unsigned byte, 0..23): another valid index.
    bytes[0] = char((static_cast<unsigned char>(bytes[0]) + 1) % 24);
    writeText(dir / "scene" / "a b.bin", bytes);
    const Result r = run(args + " --resume");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("cannot resume: this folder holds a different render (scene_fingerprint is"),
              std::string::npos)
        << r.output;
}

// --frames 0-7:3 in pooled mode writes frames 0, 3 and 6 exactly as a run of
// every frame has them (the pool steps through the frames between); the
// statistics list the written frames alone; resuming a longer selection keeps
// them, and a selection that changes frames already written is refused.
TEST(Resume, AStepWritesTheFramesOfTheWholeRunAndResumesAsOne) {
    const auto dir = freshTempDir("resume");
    ASSERT_EQ(runVplpool(pooled("0-6", dir / "whole"), dir / "whole.log").exitCode, 0) << slurp(dir / "whole.log");
    const Ended e = runVplpool(pooled("0-5:3", dir / "step"), dir / "step.log");
    ASSERT_EQ(e.exitCode, 0) << e.output;
    EXPECT_NE(e.output.find("it steps the pool through the 2 other frames of 0-3, drawing nothing"), std::string::npos)
        << e.output;
    auto pngs = framePngs(dir / "step");
    std::sort(pngs.begin(), pngs.end());
    EXPECT_EQ(pngs, (std::vector<std::string>{"frame_0000.png", "frame_0003.png"}));
    for (const char* name : {"frame_0000.png", "frame_0003.png", "frame_0003.exr"})
        EXPECT_EQ(slurp(dir / "step" / name), slurp(dir / "whole" / name)) << name;
    EXPECT_EQ(lines(slurp(dir / "step" / "stats.jsonl")).size(), 2u);
    EXPECT_NE(slurp(dir / "step" / "run.json").find("\"selected\": \"0,3\""), std::string::npos);
    EXPECT_EQ(runJsonValue(dir / "step" / "run.json", "stepped_frames"), "2");

    const Ended more = runVplpool(pooled("0-6:3", dir / "step") + std::vector<std::string>{"--resume"}, dir / "more.log");
    ASSERT_EQ(more.exitCode, 0) << more.output;
    EXPECT_NE(more.output.find("resuming at frame 6: 2 frames (0 to 3) complete"), std::string::npos) << more.output;
    EXPECT_EQ(slurp(dir / "step" / "frame_0006.png"), slurp(dir / "whole" / "frame_0006.png"));
    EXPECT_EQ(lines(slurp(dir / "step" / "stats.jsonl")).size(), 3u);

    const Ended changed = runVplpool(pooled("0-6:2", dir / "step") + std::vector<std::string>{"--resume"}, dir / "chg.log");
    EXPECT_EQ(changed.exitCode, 2) << changed.output;
    EXPECT_NE(changed.output.find("the earlier run's frame 3 is not the frame this run's selection (0-6:2) writes after "
                                  "frame 0"),
              std::string::npos)
        << changed.output;
}
