// `vplpool farm task`: the farm (farm/farm.h) says what a task renders; the
// render is the `render` command's, resumed.
#include "cli/commands.h"
#include "farm/farm.h"

namespace vpl::cli {

int runFarmTask(const std::string& jobFolder, std::optional<int> index) {
    const std::optional<FarmTaskRender> task = farmTaskRender(jobFolder, index);
    if (!task) return 0;  // merged already: nothing to render
    RenderOptions render;
    if (!task->config.empty()) render.configs = {task->config};
    render.overrides = task->overrides;
    render.resume = true;  // a task run again continues where it stopped
    return runRender(render);
}

}  // namespace vpl::cli
