// Frame selection, output naming and the statistics file formats.
#include "pipeline/sequence.h"
#include "pipeline/stats.h"

#include <gtest/gtest.h>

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

TEST(FrameFileStem, AppliesThePattern) {
    OutputSettings o;
    EXPECT_EQ(frameFileStem(o, 7), "frame_0007");
    o.pattern = "shot_%d";
    EXPECT_EQ(frameFileStem(o, 123), "shot_123");
}

TEST(Stats, CsvHeaderHasTheRequiredColumnsThenOnePerPass) {
    EXPECT_EQ(statsCsvHeader({"gbuffer", "direct"}),
              "frame,time_s,mode,pool_size,vpl_added,vpl_removed_occluded,vpl_removed_aged,"
              "shadow_maps_rendered,unpooled_vpls,frame_ms,vpl_age_mean,vpl_age_max,vpl_flux_total,"
              "ms_gbuffer,ms_direct");
}

TEST(Stats, RowsAndJsonCarryTheSameValues) {
    FrameStats s;
    s.frame = 3;
    s.timeSec = 0.125;
    s.mode = "direct";
    s.poolSize = 5;
    s.frameMs = 12.5;
    s.passMs = {{"gbuffer", 1.25}};
    EXPECT_EQ(statsCsvRow(s), "3,0.1250,direct,5,0,0,0,0,0,12.5000,0.0000,0.0000,0.0000,1.2500");
    EXPECT_EQ(statsJsonLine(s),
              "{\"frame\":3,\"time_s\":0.1250,\"mode\":\"direct\",\"pool_size\":5,\"vpl_added\":0,"
              "\"vpl_removed_occluded\":0,\"vpl_removed_aged\":0,\"shadow_maps_rendered\":0,"
              "\"unpooled_vpls\":0,\"frame_ms\":12.5000,\"vpl_age_mean\":0.0000,\"vpl_age_max\":0.0000,"
              "\"vpl_flux_total\":0.0000,\"ms_gbuffer\":1.2500}");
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
