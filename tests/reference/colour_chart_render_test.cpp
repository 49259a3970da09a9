// The colour chart rendered for real (cli/colour_chart_run: the reference and
// every GPU mode on the generated colour_chart scene), at 96x64 so a patch's
// middle is about 4x4 pixels. Direct light on a flat chart is a closed form
// (radiance = albedo, pi lx on the chart), so direct-light errors are the
// display transform's; the aim of issue 15 is asserted for the default tone
// map, and the other transforms' measured numbers are stated as what they are.
#include "cli/colour_chart_run.h"
#include "gl_fixture.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace vpl;

namespace {

class ColourChartRender : public vpltest::DefaultBackendTest<::testing::Test> {};

const cli::ChartRun& runNamed(const cli::ChartMeasurement& m, const std::string& name) {
    for (const auto& r : m.runs)
        if (r.name == name) return r;
    throw std::runtime_error("no run " + name);
}

}  // namespace

TEST_F(ColourChartRender, DefaultToneMapMeetsTheAimWithDirectLightAndModesCarryTheBounce) {
    cli::ChartOptions o;
    o.width = 96;
    o.height = 64;
    o.referenceSpp = 32;
    o.vpls = 64;
    const cli::ChartMeasurement m = cli::measureColourChart(o);
    ASSERT_EQ(m.runs.size(), 6u);
    for (ToneMap op : {ToneMap::PbrNeutral, ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp})
        for (const auto& run : m.runs) {
            const ChartScore s = scoreChart(run.radiance, op);
            std::printf("[ measured ] %-11s %-20s EV %+.3f dE00 mean %.2f worst %.2f (%s)\n", toString(op),
                        run.name.c_str(), s.exposureEv, s.mean, s.worst,
                        colourCheckerPatches()[std::size_t(s.worstPatch)].name);
        }
    // Direct light is the closed form: radiance = albedo on every patch, on
    // both renderers (the GPU stores albedo as half floats).
    for (const char* name : {"reference, direct", "gpu direct"})
        for (int i = 0; i < 24; ++i)
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(runNamed(m, name).radiance[std::size_t(i)][c], patchAlbedo(i)[c],
                            2e-3f * patchAlbedo(i)[c] + 1e-5f)
                    << name << " patch " << i + 1 << " channel " << c;

    // The aim (issue 15) for the default display transform, direct light alone.
    const ToneMap chosen = RenderSettings{}.toneMap;
    for (const char* name : {"reference, direct", "gpu direct"}) {
        const ChartScore s = scoreChart(runNamed(m, name).radiance, chosen);
        EXPECT_LT(s.mean, 2.0) << name << " " << toString(chosen);
        EXPECT_LT(s.worst, 4.0) << name << " " << toString(chosen);
    }
    // The transforms that cannot meet it, as measured on this closed form
    // (docs/accuracy.md): PBR Neutral takes 0.04 off every channel (the Fresnel
    // reflection a Lambertian chart does not have) and crushes the dark patches;
    // ACES and Reinhard bend lightness and chroma all the way down.
    const struct {
        ToneMap op;
        double mean, worst;
    } measured[] = {{ToneMap::PbrNeutral, 3.35, 8.18}, {ToneMap::Aces, 14.81, 21.93}, {ToneMap::Reinhard, 22.62, 34.38}};
    for (const auto& t : measured) {
        const ChartScore s = scoreChart(runNamed(m, "gpu direct").radiance, t.op);
        EXPECT_NEAR(s.mean, t.mean, 0.05) << toString(t.op);
        EXPECT_NEAR(s.worst, t.worst, 0.05) << toString(t.op);
    }

    // The floor's bounce adds light to the chart (about 15%), and every GPU
    // mode with indirect light carries the reference's share of it to 3%.
    const auto whiteY = [&](const char* name) {
        const glm::vec3 w = runNamed(m, name).radiance[kChartWhitePatch];
        return 0.2126f * w.x + 0.7152f * w.y + 0.0722f * w.z;
    };
    const float bounce = whiteY("reference, 1 bounce") / whiteY("reference, direct");
    EXPECT_GT(bounce, 1.05f);
    EXPECT_LT(bounce, 1.3f);
    for (const char* name : {"gpu rsm", "gpu pooled", "gpu allsm"})
        EXPECT_NEAR(whiteY(name) / whiteY("reference, 1 bounce"), 1.f, 0.03f) << name;
    std::printf("[ measured ] the bounce adds %.1f%% on the white patch\n", 100.0 * (bounce - 1.f));
}
