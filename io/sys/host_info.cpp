// Machine description for reports (see host_info.h).
#include "io/sys/host_info.h"

#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace vpl {

std::string hostDescription() {
    std::string cpu;
    int threads = 0;
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("model name", 0) == 0 && cpu.empty()) cpu = line.substr(line.find(':') + 2);
        if (line.rfind("processor", 0) == 0) ++threads;
    }
    std::string out = cpu.empty() ? "unknown CPU" : cpu;
    if (threads > 0) out += " (" + std::to_string(threads) + " threads)";
    utsname u{};
    if (uname(&u) == 0) out += std::string(", ") + u.sysname + " " + u.release + " " + u.machine;
    return out;
}

std::string findOnPath(const std::string& name) {
    const char* path = std::getenv("PATH");
    if (!path || name.empty() || name.find('/') != std::string::npos) return "";
    std::stringstream dirs(path);
    for (std::string dir; std::getline(dirs, dir, ':');) {
        if (dir.empty()) continue;
        const std::string candidate = dir + "/" + name;
        struct stat st {};
        if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
            return candidate;
    }
    return "";
}

}  // namespace vpl
