#pragma once
// A resolved config as JSON, for run.json: every value that reaches the
// images or statistics, exactly (radians as stored), so that --resume can
// tell whether two runs are the same render.
#include "pipeline/config.h"

#include <nlohmann/json.hpp>

namespace vpl {

// Everything a GPU render depends on.
nlohmann::json configJson(const Config& config);

// The same for the reference path tracer: the render section keeps only what
// the reference reads (exposure, tone map, background, seed); EXR is always written.
nlohmann::json referenceConfigJson(const Config& config);

}  // namespace vpl
