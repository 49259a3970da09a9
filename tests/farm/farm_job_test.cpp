// farm/job.h: how a sequence is split into tasks, and tasks.json read back.
#include "farm/job.h"
#include "pipeline/error.h"
#include "pipeline/sequence.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace vpl;

namespace {

std::vector<std::string> specs(const std::vector<FrameRange>& chunks) {
    std::vector<std::string> out;
    for (const auto& c : chunks) out.push_back(frameSelectionSpec(c));
    return out;
}

}  // namespace

TEST(FarmJob, ChunksAreConsecutiveWrittenFrames) {
    FrameRange all{0, 9, 24.f};
    EXPECT_EQ(specs(splitFrames(all, 3)), (std::vector<std::string>{"0-2", "3-5", "6-8", "9-9"}));
    EXPECT_EQ(specs(splitFrames(all, 10)), (std::vector<std::string>{"0-9"}));
    EXPECT_EQ(specs(splitFrames(all, 100)), (std::vector<std::string>{"0-9"}));
    // A selection's chunks keep its gaps, and the sequence's start.
    const FrameRange picked = selectFrames(FrameRange{0, 99, 24.f}, "10-50:10");
    const auto chunks = splitFrames(picked, 2);
    EXPECT_EQ(specs(chunks), (std::vector<std::string>{"10,20", "30,40", "50-50"}));
    for (const auto& c : chunks) EXPECT_EQ(c.sequenceStart(), 0);
    EXPECT_EQ(chunks[1].count(), 2);
    EXPECT_TRUE(chunks[1].writes(40));
    EXPECT_FALSE(chunks[1].writes(35));
}

TEST(FarmJob, TasksRenderTheirChunkIntoAFolderOfTheirOwnFromTheSequencesStart) {
    const auto dir = vpltest::freshTempDir("farm_job");
    ConfigOverrides o;
    o.frames = "4-9";
    o.resolution = "64x64";
    o.out = (dir / "out").string();
    const FarmJob job = planFarmJob({}, o, 4, (dir / "job").string(), "/usr/bin/vplpool");
    ASSERT_EQ(job.configs.size(), 1u);
    EXPECT_EQ(job.configs[0].frames, "4-9");
    EXPECT_EQ(job.configs[0].sequenceStart, 0);  // the default config's range starts at 0
    ASSERT_EQ(job.tasks.size(), 2u);
    EXPECT_EQ(job.tasks[0].frames, "4-7");
    EXPECT_EQ(job.tasks[1].frames, "8-9");
    EXPECT_EQ(job.tasks[1].folder, (dir / "out" / "chunks" / "frames_8-9").string());
    const ConfigOverrides t = taskOverrides(job, job.tasks[1]);
    EXPECT_EQ(t.frames, "8-9");
    EXPECT_EQ(t.out, job.tasks[1].folder);
    EXPECT_EQ(t.sequenceStart, 0);
    EXPECT_EQ(t.resolution, "64x64");

    EXPECT_THROW(planFarmJob({}, o, 0, (dir / "job").string(), "x"), InputError);
    // Two configs into one folder would overwrite each other's frames.
    std::ofstream(dir / "a.yaml") << "scene: generated:relic_room\noutput: {folder: same}\n";
    std::ofstream(dir / "b.yaml") << "scene: generated:relic_room\noutput: {folder: same}\n";
    try {
        planFarmJob({(dir / "a.yaml").string(), (dir / "b.yaml").string()}, {}, 4, (dir / "job").string(), "x");
        FAIL() << "two configs with one output folder were accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("as " + (dir / "a.yaml").string() + " does"), std::string::npos) << e.what();
    }
}

TEST(FarmJob, OverridesAndTheJobReadBackAsWritten) {
    ConfigOverrides o;
    o.scene = "/s/a.glb";
    o.turntable = 36;
    o.frames = "0-35:5";
    o.resolution = "640x480";
    o.mode = "pooled";
    o.backend = "egl";
    o.out = "/o";
    o.seed = "7";
    o.vpls = 128;
    o.interleave = 2;
    o.nearFieldRays = 4;
    o.exr = true;
    o.exposure = "auto";
    o.toneMap = "aces";
    o.ocioConfig = "/c.ocio";
    o.ocioDisplay = "sRGB";
    o.ocioView = "Film";
    o.noReuse = true;
    o.allowFolders = {"/t1", "/t2"};
    o.sequenceStart = 3;
    const nlohmann::json j = overridesJson(o);
    EXPECT_EQ(overridesJson(overridesFromJson(j, "x")), j);
    EXPECT_FALSE(overridesJson(ConfigOverrides{}).contains("seed"));

    const auto dir = vpltest::freshTempDir("farm_job_json");
    FarmJob job;
    job.jobFolder = dir.string();
    job.binary = "/usr/bin/vplpool";
    job.chunk = 5;
    job.configs.push_back({"/c.yaml", o, "/o", "0-35:5", 0});
    job.tasks.push_back({0, "0-20:5", "/o/chunks/frames_0-20", 0, 20});
    std::ofstream(dir / kFarmTasksName) << farmJobJson(job);
    const FarmJob back = readFarmJob(dir.string());
    EXPECT_EQ(farmJobJson(back), farmJobJson(job));

    std::ofstream(dir / kFarmTasksName) << "{\"vplpool_farm_job\": 1, \"configs\": [], \"tasks\": [{\"config\": 2}]}";
    try {
        readFarmJob(dir.string());
        FAIL() << "a task of a config the job does not list was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(kFarmTasksName), std::string::npos) << e.what();
    }
    std::ofstream(dir / kFarmTasksName) << "{\"vplpool_farm_job\": 1, \"job_folder\": \"/j\", \"binary\": \"/b\", "
                                           "\"chunk\": 2, \"configs\": [{\"config\": \"\", \"overrides\": "
                                           "{\"vpls\": \"many\"}}], \"tasks\": []}";
    try {
        readFarmJob(dir.string());
        FAIL() << "a bad override was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/configs/0/overrides/vpls"), std::string::npos) << e.what();
    }
}
