#pragma once
// The effect plan (pipeline/effect_plan.h) as `vplpool plan` prints it and as
// run.json records it under "effect_plan".
#include "pipeline/config.h"
#include "pipeline/effect_plan.h"

#include <nlohmann/json.hpp>

#include <string>

namespace vpl::cli {

nlohmann::json planJson(const EffectPlan& plan);
// Every effect on one line (on/off, name, the rule), then where it is computed
// and kept, the G-buffer, whole frames and the expected work. `what` names
// the config ("configs/default.yaml", "--scene").
std::string planText(const EffectPlan& plan, const Config& cfg, const std::string& what);

}  // namespace vpl::cli
