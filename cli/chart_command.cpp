// `vplpool chart`: the colour-chart measurement (cli/colour_chart_run.h) as a
// Markdown report, the source of docs/accuracy.md's colour tables.
#include "cli/colour_chart_run.h"
#include "cli/commands.h"
#include "gpu/context.h"
#include "io/sys/atomic_file.h"
#include "pipeline/error.h"
#include "pipeline/render_limits.h"
#include "run/config_overrides.h"

#include <cstdio>

namespace vpl::cli {

int runChart(const ChartCommandOptions& o) {
    ChartOptions options;
    parseResolutionSpec(o.resolution, options.width, options.height);
    options.referenceSpp = o.spp;
    options.vpls = o.vpls;
    Backend backend = Backend::Auto;
    if (!o.backend.empty() && !parseBackend(o.backend, backend))
        throw InputError(SourceLoc{"--backend"}, "unknown back end '" + o.backend + "' (auto, egl, osmesa)");
    if (o.vpls < kMinVpls || o.vpls > kMaxVpls)
        throw InputError(SourceLoc{"--vpls"}, "must be in " + std::to_string(kMinVpls) + ".." + std::to_string(kMaxVpls));
    const auto ctx = gpu::GlContext::create(backend);
    const std::string md = chartReportMarkdown(measureColourChart(options));
    if (o.out.empty()) {
        std::fputs(md.c_str(), stdout);
    } else {
        writeFileAtomic(o.out, md);
        std::fprintf(stderr, "vplpool: wrote %s\n", o.out.c_str());
    }
    return 0;
}

}  // namespace vpl::cli
