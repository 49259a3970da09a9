#pragma once
// What machine a measurement ran on, for the bench's and the sweep's reports,
// and which programs it has (ffmpeg for --video, chromium for the report's test).
#include <string>

namespace vpl {

// "CPU model (N threads), OS release", from /proc/cpuinfo and uname; parts
// that cannot be read are left out.
std::string hostDescription();

// The path of an executable `name` on $PATH (a regular file we may execute), or
// "" when there is none; a name with a '/' in it is never looked up.
std::string findOnPath(const std::string& name);

}  // namespace vpl
