#include "cli/colour_chart_run.h"

#include "gpu/renderer.h"
#include "io/formats/scene_source.h"
#include "pipeline/display.h"
#include "pipeline/error.h"
#include "pipeline/frame.h"
#include "pipeline/render_limits.h"
#include "reference/reference_renderer.h"

#include <chrono>
#include <cstdio>

namespace vpl::cli {

namespace {

std::array<glm::vec3, 24> readPatches(const std::vector<float>& linearRgb, const FrameCamera& camera, int w, int h) {
    std::array<glm::vec3, 24> out{};
    for (int i = 0; i < 24; ++i) {
        const PixelRect r = patchPixels(camera, w, h, i);
        if (r.x0 >= r.x1) throw RuntimeFailure("colour chart: patch " + std::to_string(i + 1) + " is not in view");
        out[std::size_t(i)] = meanRadiance(linearRgb, w, r);
    }
    return out;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

double luminance(const glm::vec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

const ToneMap kToneMaps[] = {ToneMap::PbrNeutral, ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp};

}  // namespace

ChartMeasurement measureColourChart(const ChartOptions& o) {
    if (o.width < 16 || o.height < 16 || o.width > 4096 || o.height > 4096)
        throw InputError(SourceLoc{"--resolution"}, "the chart needs 16..4096 pixels a side");
    if (o.referenceSpp < 1) throw InputError(SourceLoc{"--spp"}, "expected at least 1 sample per pixel");
    ChartMeasurement m;
    m.options = o;
    Config cfg;
    cfg.scenePath = "generated:colour_chart";
    cfg.width = o.width;
    cfg.height = o.height;
    cfg.render.vplCount = o.vpls;
    cfg.render.unpooledVpls = std::max(1, o.vpls / 8);
    checkVplCounts(cfg.render);
    const Scene scene = loadScene(cfg.scenePath);
    validateConfigAgainstScene(scene, cfg);
    const FrameSetup frame = resolveFrame(scene, cfg, 0);

    for (const int bounces : {0, 1}) {
        ref::ReferenceSettings s;
        s.bounces = bounces;
        s.samplesPerPixel = bounces == 0 ? 1 : o.referenceSpp;
        const auto t0 = std::chrono::steady_clock::now();
        const ref::ReferenceRenderer reference(scene, cfg.render, s, o.width, o.height);
        const auto image = reference.render(frame);
        m.runs.push_back({bounces == 0 ? "reference, direct" : "reference, 1 bounce", bounces > 0,
                          readPatches(image.linearRgb, frame.camera, o.width, o.height), secondsSince(t0)});
    }
    for (const RenderMode mode : {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm}) {
        RenderSettings rs = cfg.render;
        rs.mode = mode;
        const auto t0 = std::chrono::steady_clock::now();
        gpu::Renderer gpu(scene, rs, o.width, o.height);
        const auto image = gpu.render(frame);
        m.runs.push_back({std::string("gpu ") + toString(mode), mode != RenderMode::Direct,
                          readPatches(image.linearRgb, frame.camera, o.width, o.height), secondsSince(t0)});
    }
    return m;
}

std::string chartReportMarkdown(const ChartMeasurement& m) {
    const auto& patches = colourCheckerPatches();
    const auto floor = gamutFloorDe00();
    std::string md;
    md += "Measured by `vplpool chart --resolution " + std::to_string(m.options.width) + "x" +
          std::to_string(m.options.height) + " --spp " + std::to_string(m.options.referenceSpp) + " --vpls " +
          std::to_string(m.options.vpls) +
          "`: the generated `colour_chart` scene (X-Rite's post-2014 ColorChecker values, pi lx on the chart), "
          "each patch's mean radiance over the middle half of its image, shown at the exposure that gives the "
          "white patch its published lightness, against the published CIELAB (D50). `floor` is the dE00 of the "
          "clipped sRGB albedo shown exactly: what no sRGB display can beat (cyan lies outside sRGB).\n\n";

    md += "| tone map | run | EV | mean dE00 | worst dE00 (patch) |\n|---|---|---|---|---|\n";
    for (ToneMap op : kToneMaps)
        for (const ChartRun& run : m.runs) {
            const ChartScore s = scoreChart(run.radiance, op);
            md += std::string("| ") + toString(op) + " | " + run.name + " | " + fmt("%+.3f", s.exposureEv) + " | " +
                  fmt("%.2f", s.mean) + " | " + fmt("%.2f", s.worst) + " (" + patches[std::size_t(s.worstPatch)].name +
                  ") |\n";
        }

    // What the bounce adds: each run's patch luminance over the direct reference's.
    const ChartRun& direct = m.runs.front();
    md += "\nLight on the patches relative to the reference's direct light (luminance; mean over the 24 patches, "
          "and the white and black patches):\n\n| run | mean | white 9.5 | black 2 | seconds |\n|---|---|---|---|---|\n";
    for (const ChartRun& run : m.runs) {
        double mean = 0;
        for (int i = 0; i < 24; ++i)
            mean += luminance(run.radiance[std::size_t(i)]) / luminance(direct.radiance[std::size_t(i)]) / 24.0;
        md += "| " + run.name + " | " + fmt("%.4f", mean) + " | " +
              fmt("%.4f", luminance(run.radiance[kChartWhitePatch]) / luminance(direct.radiance[kChartWhitePatch])) +
              " | " + fmt("%.4f", luminance(run.radiance[23]) / luminance(direct.radiance[23])) + " | " +
              fmt("%.2f", run.seconds) + " |\n";
    }

    for (ToneMap op : kToneMaps) {
        md += std::string("\ndE00 per patch, tone map `") + toString(op) + "`:\n\n| patch | floor |";
        std::string rule = "|---|---|";
        std::vector<ChartScore> scores;
        for (const ChartRun& run : m.runs) {
            md += " " + run.name + " |";
            rule += "---|";
            scores.push_back(scoreChart(run.radiance, op));
        }
        md += "\n" + rule + "\n";
        for (int i = 0; i < 24; ++i) {
            md += "| " + std::to_string(i + 1) + " " + patches[std::size_t(i)].name + " | " +
                  fmt("%.2f", floor[std::size_t(i)]) + " |";
            for (const ChartScore& s : scores) md += " " + fmt("%.2f", s.de00[std::size_t(i)]) + " |";
            md += "\n";
        }
        double floorMean = 0;
        for (double f : floor) floorMean += f / 24.0;
        md += "| **mean** | " + fmt("%.2f", floorMean) + " |";
        for (const ChartScore& s : scores) md += " **" + fmt("%.2f", s.mean) + "** |";
        md += "\n";
    }
    return md;
}

}  // namespace vpl::cli
