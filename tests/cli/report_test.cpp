// report.html in a real browser: a tiny pooled render's report loads in
// headless Chromium (Debian's `chromium`) with nothing on its console, its
// contact sheet decodes, and a screenshot shows the plots' lines: the pixels
// of their colours are counted, far more than the legend swatches hold. Each
// check is shown to fail on a copy of the report made to fail it (a script
// error, an undecodable sheet, the lines taken out), so a check that cannot
// fail does not pass for one that holds. Skips with a message without chromium.
#include "process_util.h"

#include "io/formats/image_io.h"
#include "io/sys/host_info.h"

#include <cstdlib>
#include <regex>
#include <sstream>

using namespace vpltest;

namespace {

// Runs headless Chromium on a local page: returns its console messages (lines
// Chromium logs as CONSOLE), with the DOM after load in `dom` or a screenshot
// written to `screenshot`.
std::vector<std::string> openInChromium(const fs::path& page, const fs::path& work, std::string* dom,
                                        const fs::path& screenshot = {}) {
    const std::string chromium = vpl::findOnPath("chromium");
    const fs::path log = work / (page.stem().string() + ".chromium.log");
    const fs::path out = work / (page.stem().string() + ".dom.html");
    std::string cmd = "timeout 120 '" + chromium + "' --headless --no-sandbox --disable-gpu --no-first-run "
                      "--enable-logging=stderr --v=0 --user-data-dir='" + (work / "chromium-profile").string() + "' ";
    cmd += "--window-size=1000,2600 --hide-scrollbars ";
    cmd += screenshot.empty() ? "--dump-dom " : "--screenshot='" + screenshot.string() + "' ";
    cmd += "'file://" + fs::absolute(page).string() + "' > '" + out.string() + "' 2> '" + log.string() + "'";
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(status, 0) << cmd << "\n" << slurp(log);
    if (dom) *dom = slurp(out);
    std::vector<std::string> console;
    for (const auto& line : lines(slurp(log)))
        if (line.find(":CONSOLE") != std::string::npos) console.push_back(line);
    return console;
}

// A copy of the report with `script` run at load time (a probe, or a fault to catch).
fs::path withScript(const fs::path& report, const fs::path& copy, const std::string& script) {
    std::string html = slurp(report);
    const auto at = html.find("</body>");
    html.insert(at, "<script>" + script + "</script>\n");
    writeText(copy, html);
    return copy;
}

// Pixels within `tolerance` per channel of a "#rrggbb" colour, inside a rectangle of the image.
struct Rect {
    int x = 0, y = 0, w = 0, h = 0;
};
int pixelsOfColour(const vpl::ImageRgba8& img, const Rect& r, const std::string& hex, int tolerance = 16) {
    const int cr = std::stoi(hex.substr(1, 2), nullptr, 16), cg = std::stoi(hex.substr(3, 2), nullptr, 16),
              cb = std::stoi(hex.substr(5, 2), nullptr, 16);
    int n = 0;
    for (int y = std::max(0, r.y); y < std::min(img.height, r.y + r.h); ++y)
        for (int x = std::max(0, r.x); x < std::min(img.width, r.x + r.w); ++x) {
            const std::uint8_t* p = &img.rgba[(std::size_t(y) * img.width + x) * 4];
            if (std::abs(p[0] - cr) <= tolerance && std::abs(p[1] - cg) <= tolerance && std::abs(p[2] - cb) <= tolerance)
                ++n;
        }
    return n;
}

// The report's plots, in page order, with the series colours whose lines must
// show in each (io/record/run_report.cpp's palette): pool size and unpooled VPLs;
// VPLs added, removed as occluded, removed as aged, shadow maps; mean age (the
// oldest is grey, the colour of anti-aliased text); wall time per frame (the
// passes lie on one another near zero).
const std::vector<std::vector<std::string>> kPlotLines = {
    {"#1f77b4", "#ff7f0e"}, {"#2ca02c", "#d62728", "#9467bd", "#8c564b"}, {"#e377c2"}, {"#1f77b4"}};
// A legend swatch is 14x4 pixels; a line across a plot is hundreds.
constexpr int kLinePixels = 120;

// Where the page lays out its plots, from a probe in a copy of it (the same window size as the screenshot).
const char* kRectProbe =
    "document.body.setAttribute('data-plots', Array.from(document.querySelectorAll('svg.plot')).map(e => {"
    " const r = e.getBoundingClientRect(); return [r.left, r.top, r.width, r.height].map(Math.round).join(' ');"
    " }).join(';'));";

std::vector<Rect> plotRects(const std::string& dom) {
    std::vector<Rect> rects;
    std::smatch m;
    if (!std::regex_search(dom, m, std::regex("data-plots=\"([^\"]*)\""))) return rects;
    std::stringstream in(m[1].str());
    for (std::string item; std::getline(in, item, ';');) {
        Rect r;
        std::stringstream(item) >> r.x >> r.y >> r.w >> r.h;
        rects.push_back(r);
    }
    return rects;
}

}  // namespace

TEST(Report, OpensInChromiumWithItsPlotsDrawn) {
    const auto dir = freshTempDir("report");
    const fs::path out = dir / "out";
    const Ended r = runVplpool(words("render --frames 0-11 --resolution 64x64 --vpls 64 --mode pooled --out " +
                                     out.string()),
                               dir / "render.log");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const fs::path report = out / "report.html";
    ASSERT_TRUE(fs::exists(report));
    const std::string html = slurp(report);
    for (const char* never : {"http:", "https:", "<script", "<link", "url("})
        EXPECT_EQ(html.find(never), std::string::npos) << never;

    if (vpl::findOnPath("chromium").empty())
        GTEST_SKIP() << "chromium is not installed (Debian: apt-get install chromium, in ./vplpool's full tier): "
                        "report.html was written and checked as text, not opened in a browser";

    // 1. The page as it is: a screenshot, and no console message at all (the page has no
    // script, so anything there is an error).
    const fs::path shot = dir / "report.png";
    const auto console = openInChromium(report, dir, nullptr, shot);
    EXPECT_TRUE(console.empty()) << console.front();
    // ... and the console check sees an error where there is one.
    std::string dom;
    const auto faulty = openInChromium(withScript(report, dir / "faulty.html", "noSuchFunction();"), dir, &dom);
    ASSERT_EQ(faulty.size(), 1u) << "the console check missed a script error";
    EXPECT_NE(faulty[0].find("noSuchFunction is not defined"), std::string::npos) << faulty[0];

    // 2. A probe in a copy of the page reports its images and where its plots are laid out
    // (the same window size as the screenshot): the contact sheet decodes at its size.
    const vpl::ImageRgba8 sheet = vpl::readPng((out / "contact_sheet.png").string());
    const std::string probe =
        std::string(kRectProbe) +
        "document.body.setAttribute('data-images', Array.from(document.images).map("
        "i => i.complete + ':' + i.naturalWidth + 'x' + i.naturalHeight).join(','));";
    EXPECT_TRUE(openInChromium(withScript(report, dir / "probe.html", probe), dir, &dom).empty());
    EXPECT_NE(dom.find("VPL pool"), std::string::npos);
    const std::vector<Rect> rects = plotRects(dom);
    const std::string expected = "data-images=\"true:" + std::to_string(sheet.width) + "x" + std::to_string(sheet.height) + "\"";
    EXPECT_NE(dom.find(expected), std::string::npos) << "expected " << expected;
    {
        std::string broken = slurp(report);
        broken = std::regex_replace(broken, std::regex("base64,[A-Za-z0-9+/=]{40}"), "base64,AAAA", std::regex_constants::format_first_only);
        writeText(dir / "broken.html", broken);
        std::string brokenDom;
        openInChromium(withScript(dir / "broken.html", dir / "broken_probe.html", probe), dir, &brokenDom);
        EXPECT_EQ(brokenDom.find(expected), std::string::npos) << "the sheet check passed an undecodable image";
    }

    // 3. The screenshot shows each plot's lines: in the plot's rectangle, far more pixels of
    // each series' colour than its legend swatch holds.
    ASSERT_EQ(rects.size(), kPlotLines.size()) << "plots laid out: " << rects.size();
    const vpl::ImageRgba8 img = vpl::readPng(shot.string());
    ASSERT_EQ(img.width, 1000);
    // The same page without its lines: only the swatches stay, and every check below must fail on it.
    writeText(dir / "nolines.html", std::regex_replace(html, std::regex("<polyline [^>]*/>"), ""));
    const fs::path bare = dir / "nolines.png";
    openInChromium(dir / "nolines.html", dir, nullptr, bare);
    const vpl::ImageRgba8 none = vpl::readPng(bare.string());
    for (std::size_t p = 0; p < rects.size(); ++p) {
        ASSERT_LE(rects[p].y + rects[p].h, img.height) << "plot " << p << " is below the screenshot";
        for (const auto& colour : kPlotLines[p]) {
            const int with = pixelsOfColour(img, rects[p], colour), without = pixelsOfColour(none, rects[p], colour);
            std::printf("plot %zu %s: %d pixels, %d without the lines\n", p, colour.c_str(), with, without);
            EXPECT_GT(with, kLinePixels) << "plot " << p << ": no " << colour << " line";
            EXPECT_LE(without, kLinePixels) << "plot " << p << ": " << colour << " counted without its line";
        }
    }
}
