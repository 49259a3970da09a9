// run.json's record through a run's life (run/run_record.h): running, then
// complete, interrupted or failed, each with what it says beside it.
#include "run/run_record.h"
#include "pipeline/error.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace {

nlohmann::json onDisk(const vpl::RunRecord& r) {
    std::ifstream in(r.path());
    std::stringstream text;
    text << in.rdbuf();
    return nlohmann::json::parse(text.str());
}

std::vector<vpl::FrameStats> rows(int n) {
    std::vector<vpl::FrameStats> out(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) out[std::size_t(i)].frame = i;
    return out;
}

}  // namespace

TEST(RunRecord, StartsRunningAndEndsCompleteOnlyWhenWritten) {
    const auto dir = vpltest::freshTempDir("run_record");
    vpl::RunRecord record(dir.string(), {{"renderer", "test"}});
    record.start();
    EXPECT_EQ(onDisk(record)["status"], "running");
    EXPECT_EQ(onDisk(record)["renderer"], "test");
    const auto ran = record.runFrames([] { return rows(3); }, 3, [] { return std::size_t(0); });
    EXPECT_FALSE(ran.stopped);
    EXPECT_EQ(ran.stats.size(), 3u);
    // Left for the caller's own members: still "running" on disk.
    EXPECT_EQ(onDisk(record)["status"], "running");
    record.members()["extra"] = 1;
    record.write();
    const nlohmann::json done = onDisk(record);
    EXPECT_EQ(done["status"], "complete");
    EXPECT_EQ(done["frames_written"], 3);
    EXPECT_EQ(done["extra"], 1);
    EXPECT_TRUE(done.contains("wall_seconds"));
    EXPECT_FALSE(done.contains("signal"));
}

TEST(RunRecord, FewerFramesThanTheRunHasIsAnInterruptionNamingTheSignal) {
    const auto dir = vpltest::freshTempDir("run_record");
    vpl::RunRecord record(dir.string(), {});
    record.start();
    const auto ran = record.runFrames([] { return rows(2); }, 5, [] { return std::size_t(2); });
    EXPECT_TRUE(ran.stopped);
    record.write();
    const nlohmann::json j = onDisk(record);
    EXPECT_EQ(j["status"], "interrupted");
    EXPECT_EQ(j["frames_written"], 2);
    EXPECT_TRUE(j["signal"].is_string());
}

TEST(RunRecord, AFailureIsRecordedWithItsErrorAndTheFramesOnDiskThenRethrown) {
    const auto dir = vpltest::freshTempDir("run_record");
    vpl::RunRecord record(dir.string(), {});
    record.start();
    EXPECT_THROW(record.runFrames([]() -> std::vector<vpl::FrameStats> { throw vpl::RuntimeFailure("disk full"); }, 4,
                                  [] { return std::size_t(1); }),
                 vpl::RuntimeFailure);
    const nlohmann::json j = onDisk(record);
    EXPECT_EQ(j["status"], "failed");
    EXPECT_EQ(j["error"], "disk full");
    EXPECT_EQ(j["frames_written"], 1);
}
