#include "io/record/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vpl {

namespace {

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}

// A tick label: as short as the value allows ("0.5", "20", "1e-05").
std::string tickLabel(double v) {
    if (std::fabs(v) < 1e-12) return "0";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

bool drawable(const PlotAxis& a, double v) { return std::isfinite(v) && (!a.log || v > 0); }

// The finite data range of one coordinate over every series (positive values only for a log axis).
bool dataRange(const PlotSpec& spec, bool xs, bool logAxisOn, double& lo, double& hi) {
    lo = INFINITY, hi = -INFINITY;
    for (const auto& s : spec.series)
        for (double v : xs ? s.x : s.y)
            if (std::isfinite(v) && (!logAxisOn || v > 0)) lo = std::min(lo, v), hi = std::max(hi, v);
    return lo <= hi;
}

}  // namespace

std::string htmlEscape(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&#39;"; break;
            default: out += c;
        }
    }
    return out;
}

PlotAxis linearAxis(double min, double max, int maxTicks) {
    PlotAxis a;
    if (!std::isfinite(min) || !std::isfinite(max) || min > max) min = 0, max = 1;
    if (min == max) {
        const double pad = min == 0 ? 1 : std::fabs(min) * 0.1;
        min -= pad, max += pad;
    }
    maxTicks = std::max(2, maxTicks);
    const double rough = (max - min) / (maxTicks - 1);
    const double decade = std::pow(10.0, std::floor(std::log10(rough)));
    double step = decade * 10;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (decade * m >= rough) {
            step = decade * m;
            break;
        }
    a.lo = std::floor(min / step + 1e-9) * step;
    a.hi = std::ceil(max / step - 1e-9) * step;
    if (a.hi <= a.lo) a.hi = a.lo + step;
    for (double t = a.lo; t <= a.hi + step * 1e-6; t += step) a.ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
    return a;
}

PlotAxis logAxis(double min, double max) {
    PlotAxis a;
    a.log = true;
    if (!(min > 0) || !(max > 0) || !std::isfinite(min) || !std::isfinite(max) || min > max) min = 1, max = 10;
    const double lo = std::floor(std::log10(min) + 1e-9), hi = std::max(lo + 1, std::ceil(std::log10(max) - 1e-9));
    a.lo = std::pow(10.0, lo);
    a.hi = std::pow(10.0, hi);
    for (double d = lo; d <= hi; ++d) a.ticks.push_back(std::pow(10.0, d));
    return a;
}

PlotFrame plotFrame(const PlotSpec& spec) {
    // Room for the title above, tick labels and the x label below, y tick labels and label left, the legend right.
    return PlotFrame{70.0, 34.0, double(spec.width) - 170.0, double(spec.height) - 46.0};
}

double plotX(const PlotAxis& a, const PlotFrame& f, double v) {
    const double t = a.log ? (std::log10(v) - std::log10(a.lo)) / (std::log10(a.hi) - std::log10(a.lo))
                           : (v - a.lo) / (a.hi - a.lo);
    return f.left + t * (f.right - f.left);
}

double plotY(const PlotAxis& a, const PlotFrame& f, double v) {
    const double t = a.log ? (std::log10(v) - std::log10(a.lo)) / (std::log10(a.hi) - std::log10(a.lo))
                           : (v - a.lo) / (a.hi - a.lo);
    return f.bottom - t * (f.bottom - f.top);
}

PlotAxis xAxisOf(const PlotSpec& spec) {
    double lo, hi;
    const bool any = dataRange(spec, true, spec.logX, lo, hi);
    if (spec.logX) return any ? logAxis(lo, hi) : logAxis(1, 10);
    // More ticks across than up: the axis then ends closer to the data (frames 0-11: 0..12, not 0..15).
    return any ? linearAxis(lo, hi, 10) : linearAxis(0, 1, 10);
}

PlotAxis yAxisOf(const PlotSpec& spec) {
    double lo, hi;
    const bool any = dataRange(spec, false, spec.logY, lo, hi);
    if (spec.logY) return any ? logAxis(lo, hi) : logAxis(1, 10);
    if (!any) return linearAxis(0, 1);
    if (spec.yFromZero && lo >= 0) lo = 0;
    return linearAxis(lo, hi);
}

std::string svgPlot(const PlotSpec& spec) {
    const PlotFrame f = plotFrame(spec);
    const PlotAxis xa = xAxisOf(spec), ya = yAxisOf(spec);
    std::string s = "<svg class=\"plot\" width=\"" + std::to_string(spec.width) + "\" height=\"" +
                    std::to_string(spec.height) + "\" viewBox=\"0 0 " + std::to_string(spec.width) + " " +
                    std::to_string(spec.height) + "\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\">\n";
    s += "<title>" + htmlEscape(spec.title) + "</title>\n";
    s += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
    s += "<text x=\"" + num(f.left) + "\" y=\"20\" font-size=\"14\" font-weight=\"bold\">" + htmlEscape(spec.title) +
         "</text>\n";
    // Grid lines and tick labels.
    for (double t : xa.ticks) {
        const double px = plotX(xa, f, t);
        s += "<line class=\"grid\" x1=\"" + num(px) + "\" y1=\"" + num(f.top) + "\" x2=\"" + num(px) + "\" y2=\"" +
             num(f.bottom) + "\" stroke=\"#e4e4e4\"/>\n";
        s += "<text class=\"xtick\" x=\"" + num(px) + "\" y=\"" + num(f.bottom + 15) + "\" text-anchor=\"middle\">" +
             tickLabel(t) + "</text>\n";
    }
    for (double t : ya.ticks) {
        const double py = plotY(ya, f, t);
        s += "<line class=\"grid\" x1=\"" + num(f.left) + "\" y1=\"" + num(py) + "\" x2=\"" + num(f.right) + "\" y2=\"" +
             num(py) + "\" stroke=\"#e4e4e4\"/>\n";
        s += "<text class=\"ytick\" x=\"" + num(f.left - 6) + "\" y=\"" + num(py + 4) + "\" text-anchor=\"end\">" +
             tickLabel(t) + "</text>\n";
    }
    s += "<rect class=\"axes\" x=\"" + num(f.left) + "\" y=\"" + num(f.top) + "\" width=\"" + num(f.right - f.left) +
         "\" height=\"" + num(f.bottom - f.top) + "\" fill=\"none\" stroke=\"#444\"/>\n";
    s += "<text x=\"" + num((f.left + f.right) / 2) + "\" y=\"" + num(spec.height - 8.0) + "\" text-anchor=\"middle\">" +
         htmlEscape(spec.xLabel) + "</text>\n";
    s += "<text transform=\"translate(14 " + num((f.top + f.bottom) / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         htmlEscape(spec.yLabel) + "</text>\n";

    bool anyPoint = false;
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
        const PlotSeries& ser = spec.series[k];
        const std::size_t n = std::min(ser.x.size(), ser.y.size());
        if (ser.markers) {
            for (std::size_t i = 0; i < n; ++i) {
                if (!drawable(xa, ser.x[i]) || !drawable(ya, ser.y[i])) continue;
                anyPoint = true;
                s += "<circle class=\"marker\" cx=\"" + num(plotX(xa, f, ser.x[i])) + "\" cy=\"" +
                     num(plotY(ya, f, ser.y[i])) + "\" r=\"4\" fill=\"" + htmlEscape(ser.color) + "\"/>\n";
            }
        } else {
            // One polyline per unbroken run of drawable points; a lone point is drawn as a dot.
            std::vector<std::string> runs(1);
            std::vector<int> runPoints(1, 0);
            for (std::size_t i = 0; i < n; ++i) {
                if (!drawable(xa, ser.x[i]) || !drawable(ya, ser.y[i])) {
                    if (runPoints.back() > 0) runs.emplace_back(), runPoints.push_back(0);
                    continue;
                }
                runs.back() += (runPoints.back() ? " " : "") + num(plotX(xa, f, ser.x[i])) + "," + num(plotY(ya, f, ser.y[i]));
                ++runPoints.back();
            }
            for (std::size_t r = 0; r < runs.size(); ++r) {
                if (runPoints[r] == 0) continue;
                anyPoint = true;
                if (runPoints[r] == 1) {
                    const auto comma = runs[r].find(',');
                    s += "<circle class=\"point\" cx=\"" + runs[r].substr(0, comma) + "\" cy=\"" +
                         runs[r].substr(comma + 1) + "\" r=\"2.5\" fill=\"" + htmlEscape(ser.color) + "\"/>\n";
                } else {
                    s += "<polyline class=\"series\" points=\"" + runs[r] + "\" fill=\"none\" stroke=\"" +
                         htmlEscape(ser.color) + "\" stroke-width=\"2\" stroke-linejoin=\"round\"" +
                         (ser.dashed ? " stroke-dasharray=\"4 6\"" : "") + "/>\n";
                }
            }
        }
        // Legend entry, right of the plot area.
        const double ly = f.top + 8 + 18.0 * double(k);
        s += "<g class=\"legend\"><rect x=\"" + num(f.right + 12) + "\" y=\"" + num(ly - 6) +
             "\" width=\"14\" height=\"4\" fill=\"" + htmlEscape(ser.color) + "\"/><text x=\"" + num(f.right + 32) +
             "\" y=\"" + num(ly) + "\">" + htmlEscape(ser.name) + "</text></g>\n";
    }
    if (!anyPoint)
        s += "<text x=\"" + num((f.left + f.right) / 2) + "\" y=\"" + num((f.top + f.bottom) / 2) +
             "\" text-anchor=\"middle\" fill=\"#888\">no data</text>\n";
    s += "</svg>\n";
    return s;
}

}  // namespace vpl
