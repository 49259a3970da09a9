// The SVG plots of report.html: axes that cover the data with round ticks, and
// data mapped to the pixels the axes say, checked by reading the SVG back.
#include "io/record/svg_plot.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <sstream>

using namespace vpl;

namespace {

// The points of every polyline, in order, as (x, y) pairs.
std::vector<std::vector<std::pair<double, double>>> polylines(const std::string& svg) {
    std::vector<std::vector<std::pair<double, double>>> out;
    const std::regex line("<polyline class=\"series\" points=\"([^\"]*)\"");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it) {
        std::vector<std::pair<double, double>> pts;
        std::stringstream in((*it)[1].str());
        for (std::string pair; in >> pair;) {
            const auto comma = pair.find(',');
            pts.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
        }
        out.push_back(pts);
    }
    return out;
}

}  // namespace

TEST(SvgPlot, LinearTicksAreRoundAndCoverTheData) {
    const PlotAxis a = linearAxis(0.0, 47.0);
    EXPECT_EQ(a.lo, 0.0);
    EXPECT_EQ(a.hi, 50.0);
    EXPECT_EQ(a.ticks, (std::vector<double>{0, 10, 20, 30, 40, 50}));
    const PlotAxis b = linearAxis(0.013, 0.0871, 6);
    EXPECT_LE(b.lo, 0.013);
    EXPECT_GE(b.hi, 0.0871);
    ASSERT_GE(b.ticks.size(), 3u);
    const double step = b.ticks[1] - b.ticks[0];
    EXPECT_NEAR(step, 0.02, 1e-12);  // 1, 2 or 5 x 10^k
    for (std::size_t i = 1; i < b.ticks.size(); ++i) EXPECT_NEAR(b.ticks[i] - b.ticks[i - 1], step, 1e-12);
    // One value, or none: still an axis of some width.
    const PlotAxis c = linearAxis(5.0, 5.0);
    EXPECT_LT(c.lo, 5.0);
    EXPECT_GT(c.hi, 5.0);
    const PlotAxis d = linearAxis(NAN, 3.0);
    EXPECT_EQ(d.lo, 0.0);
    EXPECT_EQ(d.hi, 1.0);
}

TEST(SvgPlot, LogAxisRunsFromDecadeToDecade) {
    const PlotAxis a = logAxis(0.003, 0.2);
    EXPECT_DOUBLE_EQ(a.lo, 1e-3);
    EXPECT_DOUBLE_EQ(a.hi, 1.0);
    ASSERT_EQ(a.ticks.size(), 4u);
    EXPECT_DOUBLE_EQ(a.ticks[1], 1e-2);
    const PlotAxis one = logAxis(10.0, 10.0);  // a decade at least
    EXPECT_DOUBLE_EQ(one.lo, 10.0);
    EXPECT_DOUBLE_EQ(one.hi, 100.0);
}

// Frames 0..10 against 0..100: the axis corners are the plot frame's corners,
// and each point lies where the linear map puts it.
TEST(SvgPlot, PointsLandWhereTheAxesSay) {
    PlotSpec spec;
    spec.title = "pool";
    spec.width = 600;
    spec.height = 300;
    PlotSeries s{"size", "#1f77b4", {}, {}};
    for (int i = 0; i <= 10; ++i) s.x.push_back(i), s.y.push_back(10.0 * i);
    spec.series.push_back(s);
    const std::string svg = svgPlot(spec);
    const PlotFrame f = plotFrame(spec);
    const PlotAxis xa = xAxisOf(spec), ya = yAxisOf(spec);
    EXPECT_EQ(xa.lo, 0.0);
    EXPECT_EQ(xa.hi, 10.0);
    EXPECT_EQ(ya.hi, 100.0);
    EXPECT_DOUBLE_EQ(plotX(xa, f, 0.0), f.left);
    EXPECT_DOUBLE_EQ(plotX(xa, f, 10.0), f.right);
    EXPECT_DOUBLE_EQ(plotY(ya, f, 0.0), f.bottom);  // y grows downwards
    EXPECT_DOUBLE_EQ(plotY(ya, f, 100.0), f.top);
    const auto lines = polylines(svg);
    ASSERT_EQ(lines.size(), 1u);
    ASSERT_EQ(lines[0].size(), 11u);
    for (int i = 0; i <= 10; ++i) {
        EXPECT_NEAR(lines[0][i].first, f.left + (f.right - f.left) * i / 10.0, 0.051) << i;
        EXPECT_NEAR(lines[0][i].second, f.bottom - (f.bottom - f.top) * i / 10.0, 0.051) << i;
    }
    EXPECT_EQ(svg.rfind("<svg ", 0), 0u);
    EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
    EXPECT_EQ(vpltest::occurrences(svg, "class=\"xtick\""), int(xa.ticks.size()));
    EXPECT_EQ(vpltest::occurrences(svg, "class=\"ytick\""), int(ya.ticks.size()));
    EXPECT_EQ(vpltest::occurrences(svg, "class=\"legend\""), 1);
    EXPECT_NE(svg.find("stroke=\"#1f77b4\""), std::string::npos);
    EXPECT_EQ(svg.find("http"), std::string::npos);  // nothing to fetch, no namespace URL
}

TEST(SvgPlot, LogAxesMapDecadesEvenly) {
    PlotSpec spec;
    spec.logX = spec.logY = true;
    spec.series.push_back({"runs", "#d62728", {1, 10, 100}, {1e-3, 1e-2, 1e-1}, true});
    const std::string svg = svgPlot(spec);
    const PlotFrame f = plotFrame(spec);
    const PlotAxis xa = xAxisOf(spec);
    EXPECT_NEAR(plotX(xa, f, 10.0) - plotX(xa, f, 1.0), plotX(xa, f, 100.0) - plotX(xa, f, 10.0), 1e-9);
    EXPECT_EQ(vpltest::occurrences(svg, "<circle class=\"marker\""), 3);
    EXPECT_EQ(vpltest::occurrences(svg, "<polyline"), 0);
    spec.series[0].markers = false;
    spec.series[0].dashed = true;
    EXPECT_EQ(vpltest::occurrences(svgPlot(spec), "stroke-dasharray"), 1);
}

// Gaps and values a log axis cannot show break the line; names are escaped.
TEST(SvgPlot, NonFiniteValuesBreakTheLineAndTextIsEscaped) {
    PlotSpec spec;
    spec.title = "a <b> & \"c\"";
    spec.series.push_back({"x<y", "#2ca02c", {0, 1, 2, 3, 4, 5}, {1, 2, NAN, 3, 4, INFINITY}});
    const std::string svg = svgPlot(spec);
    const auto lines = polylines(svg);
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0].size(), 2u);
    EXPECT_EQ(lines[1].size(), 2u);
    EXPECT_NE(svg.find("a &lt;b&gt; &amp; &quot;c&quot;"), std::string::npos);
    EXPECT_NE(svg.find(">x&lt;y<"), std::string::npos);
    EXPECT_EQ(svg.find("<b>"), std::string::npos);

    PlotSpec lone;
    lone.series.push_back({"isolated", "#2ca02c", {0, 1, 2}, {1, NAN, 3}});
    const std::string dots = svgPlot(lone);
    EXPECT_EQ(vpltest::occurrences(dots, "<circle class=\"point\""), 2);  // a point with no neighbour still shows
    EXPECT_EQ(vpltest::occurrences(dots, "<polyline"), 0);

    PlotSpec empty;
    empty.series.push_back({"nothing", "#000000", {}, {}});
    const std::string none = svgPlot(empty);
    EXPECT_NE(none.find("no data"), std::string::npos);
    EXPECT_EQ(vpltest::occurrences(none, "class=\"legend\""), 1);
}
