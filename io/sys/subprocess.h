#pragma once
// Running another program and reading what it prints (`vplpool farm slurm`
// submits with sbatch). Its standard error goes where ours does, so the user
// reads the program's own words.
#include <functional>
#include <string>
#include <vector>

namespace vpl {

struct ProgramResult {
    int exitCode = 0;    // its exit status; 128 + N when signal N ended it
    std::string output;  // everything it wrote on standard output
    bool stopped = false;  // stopRequested ended it
};

// Runs `program` (a path) with `args` (argv[1..]), its stdin /dev/null, and
// waits for it; it is ended (SIGKILL) if vplpool ends first. `stopRequested`
// is asked while it runs: once true (a Ctrl-C), the program is ended and
// `stopped` is set in the result. Throws RuntimeFailure when it cannot be
// started.
ProgramResult runProgram(const std::string& program, const std::vector<std::string>& args,
                         const std::function<bool()>& stopRequested = {});

}  // namespace vpl
