#pragma once
// Sub-commands of the vplpool binary. Each returns the process exit code:
// 0 success, 2 bad input or usage, 1 any other failure. Errors are thrown as
// vpl::InputError / vpl::RuntimeFailure and turned into messages in main.cpp.
#include "pipeline/config.h"

#include <optional>
#include <string>
#include <vector>

namespace vpl::cli {

struct RenderOptions {
    std::vector<std::string> configs;  // empty: --scene alone, or the embedded default config
    std::string scene;
    std::string frames;
    std::string resolution;
    std::string mode;
    std::string backend;
    std::string out;
    std::optional<std::uint64_t> seed;
    std::optional<int> vpls;
    bool exr = false;
};

int runRender(const RenderOptions& options);
int runInspect(const std::string& scenePath);
int runGenerate(const std::string& name, const std::string& outPath);
int printVersion();

// The default config a bare `vplpool render` uses, embedded at build time.
Config embeddedDefaultConfig();

}  // namespace vpl::cli
