#pragma once
// What machine a measurement ran on, for the bench's and the sweep's reports.
#include <string>

namespace vpl {

// "CPU model (N threads), OS release", from /proc/cpuinfo and uname; parts
// that cannot be read are left out.
std::string hostDescription();

}  // namespace vpl
