// `reference`, `compare`, `sweep` and `chart` in a build configured without Embree, TBB
// or OpenImageIO (a render-only build, see the top CMakeLists.txt): each says
// what the build lacks and how to get it, and renders nothing.
#include "cli/commands.h"
#include "pipeline/error.h"

#include <string>

namespace vpl::cli {

namespace {

[[noreturn]] void notBuilt(const char* command) {
    throw RuntimeFailure(std::string("`") + command +
                         "` is not in this build: it needs Embree, TBB and OpenImageIO, which were not found when "
                         "the build was configured. `./vplpool " + command +
                         "` at the repository root installs them (Debian: libembree-dev libtbb-dev "
                         "libopenimageio-dev) and rebuilds with them");
}

}  // namespace

int runReference(const ReferenceOptions&) { notBuilt("reference"); }
int runCompare(const CompareOptions&) { notBuilt("compare"); }
int runSweep(const SweepOptions&) { notBuilt("sweep"); }
int runChart(const ChartCommandOptions&) { notBuilt("chart"); }

}  // namespace vpl::cli
