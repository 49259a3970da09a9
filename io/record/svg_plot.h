#pragma once
// Line and scatter plots as SVG text, for report.html: axes with "nice" ticks
// (1, 2, 5 x 10^k, or decades on a log axis), a grid, one polyline or a set of
// markers per series, and a legend. No scripts, no external references: the
// result can be inlined in a self-contained HTML page (it carries no xmlns, as
// HTML's inline SVG needs none; add one to use it as a file of its own).
#include <string>
#include <vector>

namespace vpl {

struct PlotSeries {
    std::string name;   // in the legend
    std::string color;  // a CSS colour, e.g. "#1f77b4"
    std::vector<double> x, y;  // equal lengths; a non-finite value (or <= 0 on a log axis) breaks the line there
    bool markers = false;      // circles at the points (class "marker") instead of a line through them
    bool dashed = false;       // a dashed line, for a series that often lies on another one
};

struct PlotSpec {
    std::string title, xLabel, yLabel;
    int width = 720, height = 300;  // pixels, the whole figure
    bool logX = false, logY = false;
    bool yFromZero = true;  // a linear y axis starts at 0 when every value is >= 0
    std::vector<PlotSeries> series;
};

// An axis over [lo, hi] (lo < hi) and where its ticks go, in data units.
struct PlotAxis {
    double lo = 0, hi = 1;
    bool log = false;
    std::vector<double> ticks;
};

// A linear axis around [min, max]: ticks a 1, 2 or 5 x 10^k apart, at most
// about `maxTicks` of them, the axis widened to whole ticks. min == max is
// widened around the value; non-finite input gives [0, 1].
PlotAxis linearAxis(double min, double max, int maxTicks = 6);
// A log axis from the decade at or below min to the one at or above max
// (min, max > 0), a tick at every decade.
PlotAxis logAxis(double min, double max);

// The plot area inside the figure, in SVG pixels (y grows downwards).
struct PlotFrame {
    double left = 0, top = 0, right = 0, bottom = 0;
};
PlotFrame plotFrame(const PlotSpec& spec);

// Where a data value lands: x from frame.left (axis lo) to frame.right (hi),
// y from frame.bottom (lo) to frame.top (hi); log axes map log10 of the value.
double plotX(const PlotAxis& axis, const PlotFrame& frame, double value);
double plotY(const PlotAxis& axis, const PlotFrame& frame, double value);

// The axes a spec's data gets (what svgPlot draws with).
PlotAxis xAxisOf(const PlotSpec& spec);
PlotAxis yAxisOf(const PlotSpec& spec);

// The figure: <svg class="plot" ...> ... </svg>: a <polyline class="series">
// per unbroken run of a line's points (a lone point: <circle class="point">),
// a <circle class="marker"> per point of a marker series. Series with no drawable point still get
// their legend entry; a plot with no data at all says so in the plot area.
std::string svgPlot(const PlotSpec& spec);

// Text made safe for XML/HTML content and attribute values (& < > " ').
std::string htmlEscape(const std::string& text);

}  // namespace vpl
