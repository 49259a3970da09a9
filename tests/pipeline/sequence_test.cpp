// Frame selection, output naming, the frame loop's stop and resume, and the
// statistics file formats.
#include "pipeline/sequence.h"
#include "pipeline/stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>

using namespace vpl;

TEST(SelectFrames, CountTakesTheFirstFramesOfTheConfiguredRange) {
    FrameRange cfg{10, 40, 24.f};
    FrameRange r = selectFrames(cfg, "3");
    EXPECT_EQ(r.start, 10);
    EXPECT_EQ(r.end, 12);
    EXPECT_EQ(r.fps, 24.f);
}

TEST(SelectFrames, RangeIsInclusive) {
    FrameRange r = selectFrames(FrameRange{}, "5-7");
    EXPECT_EQ(r.start, 5);
    EXPECT_EQ(r.end, 7);
    EXPECT_EQ(r.count(), 3);
}

TEST(SelectFrames, BadSpecsNameTheOption) {
    for (const char* bad : {"", "0", "-3", "a", "3-", "7-5", "1-2-3", "99999999999"}) {
        try {
            selectFrames(FrameRange{}, bad);
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().file, "--frames") << bad;
        }
    }
}

// A range is resolved frame by frame before rendering: 100 million frames took
// 25 s of that, so a run is bounded (kMaxFramesPerRun).
TEST(SelectFrames, RangesPastTheLimitAreRefused) {
    EXPECT_EQ(selectFrames(FrameRange{}, "0-9999999").count(), kMaxFramesPerRun);
    EXPECT_EQ(selectFrames(FrameRange{}, "10000000").count(), kMaxFramesPerRun);
    for (const char* bad : {"0-10000000", "10000001", "0-100000000", "5-999999999"}) {
        try {
            selectFrames(FrameRange{}, bad);
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().file, "--frames") << bad;
            EXPECT_NE(e.message().find("a run renders at most 10000000"), std::string::npos) << e.message();
        }
    }
}

// Steps and lists as Blender's and Nuke's users write them; one count alone keeps its old meaning.
TEST(SelectFrames, StepsAndListsPickFramesWithinTheirSpan) {
    const FrameRange stepped = selectFrames(FrameRange{}, "0-99:5");
    EXPECT_EQ(stepped.start, 0);
    EXPECT_EQ(stepped.end, 95);  // the last frame the step reaches, not 99
    EXPECT_EQ(stepped.count(), 20);
    EXPECT_EQ(stepped.spanCount(), 96);
    EXPECT_EQ(stepped.at(3), 15);
    EXPECT_TRUE(stepped.writes(95));
    EXPECT_FALSE(stepped.writes(96));
    EXPECT_FALSE(stepped.writes(7));

    const FrameRange list = selectFrames(FrameRange{0, 0, 30.f}, "10-20,1,5,12,30-40:5");
    EXPECT_EQ(list.fps, 30.f);
    EXPECT_EQ(list.picked, (std::vector<int>{1, 5, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 30, 35, 40}));
    EXPECT_EQ(list.start, 1);
    EXPECT_EQ(list.end, 40);

    // Items that leave no gap are a plain range: the same render as 3-9.
    for (const char* plain : {"3-9", "3-5,6-9", "3-9:1", "9,3-8", "3-9,4"}) {
        const FrameRange r = selectFrames(FrameRange{}, plain);
        EXPECT_TRUE(r.picked.empty()) << plain;
        EXPECT_EQ(r.start, 3) << plain;
        EXPECT_EQ(r.end, 9) << plain;
    }
    EXPECT_EQ(selectFrames(FrameRange{}, "7-7").count(), 1);
}

TEST(SelectFrames, BadItemsAreNamed) {
    struct Case {
        const char* spec;
        const char* says;
    };
    for (const Case& c : std::vector<Case>{
             {"1,x,5", "'x' (in '1,x,5'): expected a frame F"},
             {"0-99:0", "'0-99:0': the step after ':' must be a whole number >= 1"},
             {"0-99:", "'0-99:': the step"},
             {"0-99:-2", "'0-99:-2': the step"},
             {"5:2", "'5:2': a step needs a range before it"},
             {"1,20-10", "'20-10' (in '1,20-10'): the range ends before it starts"},
             {"1,,2", "'1,,2' has an empty item"},
             {"7,", "'7,' has an empty item"},
             {"1,-3", "'-3' (in '1,-3'): expected a range A-B"},
             {"0-10:2:3", "'0-10:2:3': the step"},
             {"1,0-10000000:2", "makes 10000001 frames; a run renders at most 10000000"},
         }) {
        try {
            selectFrames(FrameRange{}, c.spec);
            ADD_FAILURE() << "accepted '" << c.spec << "'";
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().file, "--frames") << c.spec;
            EXPECT_NE(e.message().find(c.says), std::string::npos) << c.spec << ": " << e.message();
        }
    }
}

TEST(SelectFrames, TheRecordedSpecReadsBackAsTheSameSelection) {
    for (const char* spec : {"0-99:5", "1,5,10-20", "3-9", "0,5", "0,2,3,9,11,13,15,40", "1-3,7-9,20-100:40"}) {
        const FrameRange r = selectFrames(FrameRange{}, spec);
        const std::string recorded = frameSelectionSpec(r);
        const FrameRange back = selectFrames(FrameRange{}, recorded);
        EXPECT_EQ(back.picked, r.picked) << spec << " -> " << recorded;
        EXPECT_EQ(back.start, r.start) << spec;
        EXPECT_EQ(back.end, r.end) << spec;
    }
    EXPECT_EQ(frameSelectionSpec(selectFrames(FrameRange{}, "0-99:5")), "0-95:5");
    EXPECT_EQ(frameSelectionSpec(selectFrames(FrameRange{}, "10-20,1,5")), "1,5,10-20");
}

// Any text: either an error at --frames, or a selection that keeps its invariants
// (picked increasing, from start to end, never a lone frame) and reads back the same.
TEST(SelectFrames, AnySpecIsAnErrorAtTheOptionOrAConsistentSelection) {
    const std::string alphabet = "0123456789,-:x ";
    std::uint32_t state = 12345;
    const auto next = [&] { return state = state * 1664525u + 1013904223u; };
    int accepted = 0, refused = 0;
    for (int n = 0; n < 20000; ++n) {
        std::string spec;
        const int length = 1 + int(next() >> 28);
        for (int i = 0; i < length; ++i) spec += alphabet[(next() >> 24) % alphabet.size()];
        try {
            const FrameRange r = selectFrames(FrameRange{0, 0, 24.f}, spec);
            ++accepted;
            ASSERT_LE(r.start, r.end) << spec;
            ASSERT_LE(r.spanCount(), kMaxFramesPerRun) << spec;
            if (!r.picked.empty()) {
                ASSERT_GE(r.picked.size(), 2u) << spec;
                ASSERT_EQ(r.picked.front(), r.start) << spec;
                ASSERT_EQ(r.picked.back(), r.end) << spec;
                ASSERT_TRUE(std::is_sorted(r.picked.begin(), r.picked.end())) << spec;
                ASSERT_EQ(std::adjacent_find(r.picked.begin(), r.picked.end()), r.picked.end()) << spec;
                ASSERT_LT(int(r.picked.size()), r.spanCount()) << spec;  // a gap somewhere, or it would be a range
            }
            const FrameRange back = selectFrames(FrameRange{0, 0, 24.f}, frameSelectionSpec(r));
            ASSERT_EQ(back.picked, r.picked) << spec;
            ASSERT_EQ(back.start, r.start) << spec;
            ASSERT_EQ(back.end, r.end) << spec;
        } catch (const InputError& e) {
            ++refused;
            ASSERT_EQ(e.where().file, "--frames") << spec;
        }
    }
    EXPECT_GT(accepted, 500);  // both outcomes are exercised
    EXPECT_GT(refused, 500);
}

TEST(FrameFileStem, AppliesThePattern) {
    OutputSettings o;
    EXPECT_EQ(frameFileStem(o, 7), "frame_0007");
    o.pattern = "shot_%d";
    EXPECT_EQ(frameFileStem(o, 123), "shot_123");
}

TEST(FrameOfFileName, ReadsBackWhatThePatternWrites) {
    OutputSettings o;  // frame_%04d
    EXPECT_EQ(frameOfFileName(o, "frame_0012.png"), 12);
    EXPECT_EQ(frameOfFileName(o, "frame_0012.exr"), 12);
    EXPECT_EQ(frameOfFileName(o, frameFileStem(o, 123456) + ".png"), 123456);
    for (const char* other : {"frame_12.png", "frame_0012.jpg", "frame_0012", "frame_.png", "frame_00a2.png",
                              "xframe_0012.png", "frame_0012x.png", "run.json", "stats.csv", ".png"})
        EXPECT_EQ(frameOfFileName(o, other), -1) << other;
    o.pattern = "shot%%_%d_v2";
    EXPECT_EQ(frameOfFileName(o, "shot%_7_v2.png"), 7);
    EXPECT_EQ(frameOfFileName(o, "shot%_07_v2.png"), -1);  // %d does not pad
    EXPECT_EQ(frameOfFileName(o, "shot%_7_v3.png"), -1);
    o.pattern = "%03i";
    EXPECT_EQ(frameOfFileName(o, "004.exr"), 4);
    EXPECT_EQ(frameOfFileName(o, "1234.exr"), 1234);
}

TEST(Stats, CsvHeaderHasTheRequiredColumnsThenOnePerPass) {
    EXPECT_EQ(statsCsvHeader({"gbuffer", "direct"}),
              "frame,time_s,mode,pool_size,vpl_added,vpl_removed_occluded,vpl_removed_aged,"
              "shadow_maps_rendered,unpooled_vpls,frame_ms,vpl_age_mean,vpl_age_max,vpl_flux_total,"
              "ms_gbuffer,ms_direct,passes_run,passes_reused");
}

TEST(Stats, RowsAndJsonCarryTheSameValues) {
    FrameStats s;
    s.frame = 3;
    s.timeSec = 0.125;
    s.mode = "direct";
    s.pool.size = 5;
    s.frameMs = 12.5;
    s.passMs = {{"gbuffer", 1.25}};
    s.passesRun = "gbuffer";
    EXPECT_EQ(statsCsvRow(s), "3,0.1250,direct,5,0,0,0,0,0,12.5000,0.0000,0.0000,0.0000,1.2500,gbuffer,");
    EXPECT_EQ(statsJsonLine(s),
              "{\"frame\":3,\"time_s\":0.1250,\"mode\":\"direct\",\"pool_size\":5,\"vpl_added\":0,"
              "\"vpl_removed_occluded\":0,\"vpl_removed_aged\":0,\"shadow_maps_rendered\":0,"
              "\"unpooled_vpls\":0,\"frame_ms\":12.5000,\"vpl_age_mean\":0.0000,\"vpl_age_max\":0.0000,"
              "\"vpl_flux_total\":0.0000,\"ms_gbuffer\":1.2500,\"passes_run\":\"gbuffer\",\"passes_reused\":\"\"}");
}

TEST(Stats, NonFiniteTimesNeverReachTheFiles) {
    FrameStats s;
    s.mode = "direct";
    s.frameMs = std::numeric_limits<double>::quiet_NaN();
    s.passMs = {{"x", std::numeric_limits<double>::infinity()}};
    const std::string row = statsCsvRow(s);
    EXPECT_EQ(row.find("nan"), std::string::npos);
    EXPECT_EQ(row.find("inf"), std::string::npos);
}

namespace {

// A 2 m box: enough scene for resolveFrame (automatic camera and light).
Scene boxScene() {
    Scene scene;
    scene.sourcePath = "test.glb";
    scene.bounds.extend(glm::vec3(-1.f));
    scene.bounds.extend(glm::vec3(1.f));
    return scene;
}

Config fiveFrames() {
    Config c;
    c.frames = FrameRange{10, 14, 24.f};
    c.render.mode = RenderMode::Pooled;
    return c;
}

// Stand-in renderer whose statistics depend on how many frames it has seen,
// as the VPL pool's do: a resumed run that skipped the replay would show it.
struct CountingRenderer {
    int framesSeen = 0;
    std::vector<int> written, replayed;
    FrameStats frame(const FrameSetup&) {
        FrameStats s;
        s.pool.size = ++framesSeen;
        s.frameMs = 1000.0 + framesSeen;  // a timing: may differ between runs
        s.passMs = {{"gbuffer", 0.5 * framesSeen}};
        return s;
    }
    SequenceHooks hooks() {
        SequenceHooks h;
        h.renderFrame = [this](const FrameSetup& f) { written.push_back(f.frame); return frame(f); };
        h.replayFrame = [this](const FrameSetup& f) { replayed.push_back(f.frame); return frame(f); };
        return h;
    }
};

}  // namespace

TEST(RunSequence, StopRequestedEndsBetweenFrames) {
    CountingRenderer r;
    SequenceHooks h = r.hooks();
    int statsWrites = 0;
    h.statsChanged = [&](const std::vector<FrameStats>&) { ++statsWrites; };
    h.stopRequested = [&] { return r.written.size() == 2; };
    const auto stats = runSequence(boxScene(), fiveFrames(), h);
    ASSERT_EQ(stats.size(), 2u);
    EXPECT_EQ(stats[1].frame, 11);
    EXPECT_EQ(r.written, (std::vector<int>{10, 11}));
    EXPECT_EQ(statsWrites, 2);
}

TEST(RunSequence, ResumeReplaysCompletedFramesAndKeepsTheirStatistics) {
    CountingRenderer whole;
    const auto uninterrupted = runSequence(boxScene(), fiveFrames(), whole.hooks());
    ASSERT_EQ(uninterrupted.size(), 5u);

    std::vector<FrameStats> completed(uninterrupted.begin(), uninterrupted.begin() + 3);
    completed[0].frameMs = 7.0;  // stored timings are kept, not re-measured
    CountingRenderer resumed;
    std::vector<std::vector<FrameStats>> statsWrites;
    SequenceHooks h = resumed.hooks();
    h.statsChanged = [&](const std::vector<FrameStats>& all) { statsWrites.push_back(all); };
    const auto stats = runSequence(boxScene(), fiveFrames(), h, completed);
    EXPECT_EQ(resumed.replayed, (std::vector<int>{10, 11, 12}));
    EXPECT_EQ(resumed.written, (std::vector<int>{13, 14}));
    ASSERT_EQ(stats.size(), 5u);
    EXPECT_EQ(stats[0].frameMs, 7.0);
    for (size_t i = 0; i < 5; ++i) EXPECT_EQ(statsDifference(stats[i], uninterrupted[i]), "") << i;
    ASSERT_EQ(statsWrites.size(), 2u);  // only for the frames written
    EXPECT_EQ(statsWrites[0].size(), 4u);
}

TEST(RunSequence, ResumeWithoutReplaySkipsCompletedFrames) {
    CountingRenderer r;
    SequenceHooks h = r.hooks();
    h.replayFrame = nullptr;
    Config c = fiveFrames();
    c.render.mode = RenderMode::Direct;
    std::vector<FrameStats> completed(2);
    completed[0].frame = 10;
    completed[1].frame = 11;
    const auto stats = runSequence(boxScene(), c, h, completed);
    EXPECT_EQ(r.written, (std::vector<int>{12, 13, 14}));
    EXPECT_EQ(stats.size(), 5u);
}

// A replay that does not reproduce the stored statistics means the renderer
// would not continue where the earlier run stopped: refuse rather than write.
TEST(RunSequence, ReplayThatDivergesIsAFailure) {
    CountingRenderer whole;
    auto completed = runSequence(boxScene(), fiveFrames(), whole.hooks());
    completed.resize(3);
    completed[1].pool.size = 99;
    CountingRenderer resumed;
    try {
        runSequence(boxScene(), fiveFrames(), resumed.hooks(), completed);
        ADD_FAILURE() << "accepted a diverging replay";
    } catch (const RuntimeFailure& e) {
        EXPECT_NE(std::string(e.what()).find("frame 11"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("pool_size 2 vs 99"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(resumed.written.empty());
}

TEST(RunSequence, StopDuringReplayReturnsTheCompletedFrames) {
    CountingRenderer whole;
    auto completed = runSequence(boxScene(), fiveFrames(), whole.hooks());
    completed.resize(3);
    CountingRenderer resumed;
    SequenceHooks h = resumed.hooks();
    h.stopRequested = [&] { return resumed.replayed.size() == 1; };
    const auto stats = runSequence(boxScene(), fiveFrames(), h, completed);
    EXPECT_EQ(stats.size(), 3u);
    EXPECT_TRUE(resumed.written.empty());
}

TEST(RunSequence, CompletedFramesMustStartTheRange) {
    CountingRenderer r;
    std::vector<FrameStats> completed(1);
    completed[0].frame = 11;
    EXPECT_THROW(runSequence(boxScene(), fiveFrames(), r.hooks(), completed), std::invalid_argument);
}

// Pooled frames depend on every frame before them: a selection's frames are
// rendered as a run of every frame would have them, the skipped ones unwritten.
TEST(RunSequence, ASelectionStepsACarryingRendererThroughTheFramesBetween) {
    Config every = fiveFrames();
    CountingRenderer whole;
    const auto all = runSequence(boxScene(), every, whole.hooks());

    Config picked = fiveFrames();
    picked.frames = selectFrames(every.frames, "10,12-14:2");
    CountingRenderer r;
    std::vector<int> rows;
    SequenceHooks h = r.hooks();
    h.statsChanged = [&](const std::vector<FrameStats>& s) { rows.push_back(s.back().frame); };
    const auto stats = runSequence(boxScene(), picked, h);
    EXPECT_EQ(r.written, (std::vector<int>{10, 12, 14}));
    EXPECT_EQ(r.replayed, (std::vector<int>{11, 13}));
    EXPECT_EQ(rows, (std::vector<int>{10, 12, 14}));
    ASSERT_EQ(stats.size(), 3u);
    EXPECT_EQ(statsDifference(stats[1], all[2]), "");  // frame 12 as in the run of every frame
    EXPECT_EQ(statsDifference(stats[2], all[4]), "");

    // A renderer that carries nothing renders the selected frames alone.
    CountingRenderer direct;
    SequenceHooks d = direct.hooks();
    d.replayFrame = nullptr;
    runSequence(boxScene(), picked, d);
    EXPECT_EQ(direct.written, (std::vector<int>{10, 12, 14}));
    EXPECT_EQ(direct.framesSeen, 3);
}

TEST(RunSequence, ResumingASelectionReplaysItsFramesAndStepsThoseBetween) {
    Config picked = fiveFrames();
    picked.frames = selectFrames(picked.frames, "10-14:2");
    CountingRenderer whole;
    const auto uninterrupted = runSequence(boxScene(), picked, whole.hooks());
    const std::vector<FrameStats> completed(uninterrupted.begin(), uninterrupted.begin() + 2);  // 10, 12
    CountingRenderer resumed;
    const auto stats = runSequence(boxScene(), picked, resumed.hooks(), completed);
    EXPECT_EQ(resumed.replayed, (std::vector<int>{10, 11, 12, 13}));
    EXPECT_EQ(resumed.written, (std::vector<int>{14}));
    ASSERT_EQ(stats.size(), 3u);
    EXPECT_EQ(statsDifference(stats[2], uninterrupted[2]), "");

    // Everything complete: nothing is replayed for nothing.
    CountingRenderer done;
    EXPECT_EQ(runSequence(boxScene(), picked, done.hooks(), uninterrupted).size(), 3u);
    EXPECT_EQ(done.framesSeen, 0);
}

// A chunk of a sequence (--frames 12-14 of 10-14) is the sequence's frames: a
// carrying renderer steps from the sequence's first frame, whatever the selection.
TEST(RunSequence, AChunkStepsACarryingRendererFromTheSequencesFirstFrame) {
    Config every = fiveFrames();
    CountingRenderer whole;
    const auto all = runSequence(boxScene(), every, whole.hooks());

    Config chunk = fiveFrames();
    chunk.frames = selectFrames(every.frames, "12-14");
    EXPECT_EQ(chunk.frames.start, 12);
    EXPECT_EQ(chunk.frames.sequenceStart(), 10);
    EXPECT_EQ(chunk.frames.carriedSpanCount(), 5);
    CountingRenderer r;
    const auto stats = runSequence(boxScene(), chunk, r.hooks());
    EXPECT_EQ(r.replayed, (std::vector<int>{10, 11}));
    EXPECT_EQ(r.written, (std::vector<int>{12, 13, 14}));
    ASSERT_EQ(stats.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(statsDifference(stats[std::size_t(i)], all[std::size_t(i) + 2]), "") << i;

    // Frames picked before the configured start begin the sequence there.
    const FrameRange before = selectFrames(every.frames, "8-11");
    EXPECT_EQ(before.sequenceStart(), 8);
    // The count form keeps the configured range's start and sequence.
    EXPECT_EQ(selectFrames(chunk.frames, "2").sequenceStart(), 10);
    // A renderer that carries nothing renders the chunk's frames alone.
    CountingRenderer direct;
    SequenceHooks d = direct.hooks();
    d.replayFrame = nullptr;
    runSequence(boxScene(), chunk, d);
    EXPECT_EQ(direct.framesSeen, 3);
}

// Timings and how a frame was computed (passes run or kept: a resumed run that
// skips frames keeps less on its first) do not make two frames differ.
TEST(StatsDifference, IgnoresTimingsAndPassesRunOrReusedOnly) {
    FrameStats a;
    a.mode = "pooled";
    a.pool.size = 3;
    a.frameMs = 1;
    a.passMs = {{"gbuffer", 1.0}};
    FrameStats b = a;
    b.frameMs = 2;
    b.passMs[0].second = 5.0;
    b.passesRun = "gbuffer";
    b.passesReused = "shadow";
    EXPECT_EQ(statsDifference(a, b), "");
    b.pool.totalFlux = 0.5;
    EXPECT_EQ(statsDifference(a, b), "vpl_flux_total 0.0000 vs 0.5000");
    b = a;
    b.passMs[0].first = "direct";
    EXPECT_NE(statsDifference(a, b), "");
}

TEST(FrameFileNames, FollowTheOutputSettings) {
    OutputSettings o;
    EXPECT_EQ(frameFileNames(o, 3), (std::vector<std::string>{"frame_0003.png"}));
    o.exr = true;
    EXPECT_EQ(frameFileNames(o, 3), (std::vector<std::string>{"frame_0003.png", "frame_0003.exr"}));
    o.png = false;
    EXPECT_EQ(frameFileNames(o, 3), (std::vector<std::string>{"frame_0003.exr"}));
    EXPECT_TRUE(framesCarryState(RenderMode::Pooled));
    EXPECT_FALSE(framesCarryState(RenderMode::Direct));
}
