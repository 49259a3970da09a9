// `vplpool chart`: the report docs/accuracy.md#colour is made from, written
// whole to --out (one row per patch in each tone map's table), and its bad
// options refused with exit 2 naming them.
#include "process_util.h"

#include <gtest/gtest.h>

using namespace vpltest;

TEST(ChartCli, WritesEveryToneMapsPerPatchTable) {
    const fs::path dir = freshTempDir("chart");
    const Result r = run("chart --resolution 48x32 --spp 4 --vpls 16 --out " + (dir / "chart.md").string());
    ASSERT_EQ(r.code, 0) << r.output;
    const std::string md = slurp(dir / "chart.md");
    for (const char* op : {"pbr_neutral", "aces", "reinhard", "clamp"})
        EXPECT_NE(md.find(std::string("dE00 per patch, tone map `") + op + "`"), std::string::npos) << op;
    EXPECT_EQ(occurrences(md, "| 24 black 2 |"), 4);
    EXPECT_EQ(occurrences(md, "| 18 cyan |"), 4);
    for (const char* run : {"reference, direct", "reference, 1 bounce", "gpu direct", "gpu rsm", "gpu pooled", "gpu allsm"})
        EXPECT_NE(md.find(std::string("| clamp | ") + run + " |"), std::string::npos) << run;
}

TEST(ChartCli, BadOptionsExitTwoNamingThem) {
    for (const auto& [args, mentions] : std::vector<std::pair<std::string, std::string>>{
             {"chart --resolution 8x8", "--resolution"},
             {"chart --resolution big", "--resolution"},
             {"chart --spp 0", "--spp"},
             {"chart --vpls 0", "--vpls"},
             {"chart --backend vulkan", "--backend"}}) {
        const Result r = run(args);
        EXPECT_EQ(r.code, 2) << args << ": " << r.output;
        EXPECT_NE(r.output.find(mentions), std::string::npos) << args << ": " << r.output;
    }
}
