// report.html's content without a browser: self-contained (no scripts, no
// references out of the file), the contact sheet as a data URI that decodes to
// the same bytes, one plot per subject with a line per statistic, and the
// sweep's Pareto front through its points in order of time.
#include "io/record/run_report.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <regex>

using namespace vpl;

namespace {

std::vector<FrameStats> someFrames() {
    std::vector<FrameStats> rows;
    for (int f = 0; f < 5; ++f) {
        FrameStats s;
        s.frame = 10 + 2 * f;
        s.mode = "pooled";
        s.pool.size = 8 * (f + 1);
        s.pool.unpooled = 32;
        s.pool.added = 8;
        s.pool.removedOccluded = f;
        s.pool.removedAged = 1;
        s.pool.shadowMaps = 8;
        s.pool.meanAge = f * 0.5;
        s.pool.maxAge = f;
        s.frameMs = 40 + f;
        s.passMs = {{"gbuffer", 1.5}, {"gather", 10.0 + f}};
        rows.push_back(s);
    }
    return rows;
}

// The page must open from a file alone, offline: nothing it could fetch or run.
void expectSelfContained(const std::string& html) {
    for (const char* never : {"http:", "https:", "<script", "<link", "url(", "href=", "@import", "<iframe"})
        EXPECT_EQ(html.find(never), std::string::npos) << never;
    const std::regex src("src=\"([^\"]*)\"");
    for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it)
        EXPECT_EQ((*it)[1].str().rfind("data:", 0), 0u) << (*it)[1].str().substr(0, 40);
}

}  // namespace

TEST(RunReport, Base64MatchesRfc4648) {
    EXPECT_EQ(base64(""), "");
    EXPECT_EQ(base64("f"), "Zg==");
    EXPECT_EQ(base64("fo"), "Zm8=");
    EXPECT_EQ(base64("foo"), "Zm9v");
    EXPECT_EQ(base64("foob"), "Zm9vYg==");
    EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
    EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
    EXPECT_EQ(base64(std::string("\xff\xfe\x00", 3)), "//4A");
}

TEST(RunReport, HoldsTheSettingsTheSheetAndAPlotPerSubject) {
    RunReportInfo info;
    info.title = "a.yaml: <scene>.glb";
    info.facts = {{"mode", "pooled"}};
    info.settingsJson = "{\"render\": {\"mode\": \"pooled\"}}";
    info.contactSheetPng = std::string("\x89PNG\r\n\x1a\n", 8) + "rest";
    const std::string html = runReportHtml(info, someFrames());
    EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
    expectSelfContained(html);
    EXPECT_NE(html.find("a.yaml: &lt;scene&gt;.glb"), std::string::npos);
    EXPECT_NE(html.find("src=\"data:image/png;base64," + base64(info.contactSheetPng) + "\""), std::string::npos);
    EXPECT_NE(html.find("{&quot;render&quot;: {&quot;mode&quot;: &quot;pooled&quot;}}"), std::string::npos);
    for (const char* title : {"VPL pool", "VPLs added and removed per frame", "VPL ages in the pool",
                              "Time per frame and per pass"})
        EXPECT_NE(html.find(std::string(">") + title + "</text>"), std::string::npos) << title;
    EXPECT_EQ(vpltest::occurrences(html, "<svg class=\"plot\""), 4);
    // pool size, unpooled; added, occluded, aged, shadow maps; mean, oldest; frame, gbuffer, gather.
    EXPECT_EQ(vpltest::occurrences(html, "<polyline class=\"series\""), 2 + 4 + 2 + 3);
    for (const char* legend : {">removed: occluded<", ">removed: aged<", ">GPU gather<", ">frame (wall)<"})
        EXPECT_NE(html.find(legend), std::string::npos) << legend;
}

TEST(RunReport, SaysWhyThereIsNoSheetOrNoFrame) {
    RunReportInfo info;
    info.title = "t";
    info.contactSheetNote = "the run writes no PNG frames";
    const std::string html = runReportHtml(info, {});
    expectSelfContained(html);
    EXPECT_NE(html.find("No contact sheet: the run writes no PNG frames."), std::string::npos);
    EXPECT_NE(html.find("No frame was written."), std::string::npos);
    EXPECT_EQ(html.find("<img"), std::string::npos);
}

// What the scene's file describes and the render does not draw is listed (run.json's scene_warnings);
// a scene without warnings says it is drawn as its file describes.
TEST(RunReport, ListsWhatOfTheSceneIsNotDrawnAsItsFileDescribes) {
    RunReportInfo info;
    info.title = "t";
    EXPECT_NE(runReportHtml(info, {}).find("it is drawn as its file describes"), std::string::npos);
    info.sceneWarnings = {"materials[0]: alphaMode BLEND is drawn opaque", "nodes[2] & <3>: skins"};
    const std::string html = runReportHtml(info, {});
    EXPECT_EQ(html.find("it is drawn as its file describes"), std::string::npos);
    EXPECT_NE(html.find("<li>materials[0]: alphaMode BLEND is drawn opaque</li>"), std::string::npos);
    EXPECT_NE(html.find("<li>nodes[2] &amp; &lt;3&gt;: skins</li>"), std::string::npos);
}

TEST(RunReport, SweepPlotJoinsTheParetoFrontInOrderOfTime) {
    std::vector<SweepResult> results(4);
    const double ms[] = {50, 10, 20, 40}, err[] = {0.001, 0.1, 0.01, 0.05};
    const bool front[] = {true, true, true, false};
    for (int i = 0; i < 4; ++i) {
        results[i].label = "run " + std::to_string(i);
        results[i].settings.mode = i == 1 ? RenderMode::Rsm : RenderMode::Pooled;
        results[i].wallMs = ms[i];
        results[i].indirectRelMse = err[i];
        results[i].pareto = front[i];
    }
    const std::string svg = sweepPlotSvg(results);
    EXPECT_EQ(vpltest::occurrences(svg, "<circle class=\"marker\""), 4);
    const std::regex line("<polyline class=\"series\" points=\"([^\"]*)\"");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(svg, m, line));
    std::stringstream in(m[1].str());
    std::vector<double> xs;
    for (std::string p; in >> p;) xs.push_back(std::stod(p.substr(0, p.find(','))));
    ASSERT_EQ(xs.size(), 3u);  // 10, 20, 50 ms: the front, not run 3
    EXPECT_LT(xs[0], xs[1]);
    EXPECT_LT(xs[1], xs[2]);
    EXPECT_NE(svg.find(">Pareto front<"), std::string::npos);
    SweepReportInfo info;
    info.title = "sweep";
    const std::string html = sweepReportHtml(info, results);
    expectSelfContained(html);
    EXPECT_EQ(vpltest::occurrences(html, "<tr><td>run "), 4);
}
