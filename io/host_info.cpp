// Machine description for reports (see host_info.h).
#include "io/host_info.h"

#include <sys/utsname.h>

#include <fstream>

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

}  // namespace vpl
