#pragma once
// A batch of configs, each run in turn, with the exit code of the whole.
#include <functional>
#include <string>
#include <vector>

namespace vpl {

// The exit code of a run whose check (render --check-against, compare) found a
// value past its threshold.
inline constexpr int kExitPastThreshold = 3;

// What one config's run did: whether it reached its last frame (false: a
// signal stopped it part way) and how many frames it wrote.
struct RunOutcome {
    bool finished = true;
    int framesWritten = 0;
    bool checkPassed = true;  // render --check-against: every frame within the thresholds
};

// Runs `one` for each config of a batch (an empty list: one run with the
// default config) while a SignalStop is held: keeps going past a config that
// fails (a single config's error is thrown instead); after SIGINT/SIGTERM
// starts no further config. A batch of several ends with a summary: configs,
// frames written, time, and each failure with its reason, each config not
// started. `what` names the runs in messages ("renders"). Returns the exit
// code: 0, 2 when every failure was bad input, 1 otherwise, 3
// (kExitPastThreshold) when all ran but a check failed; a signal ends the
// process by it.
int runBatch(const std::vector<std::string>& configs, const char* what,
             const std::function<RunOutcome(const std::string& configPath)>& one);

}  // namespace vpl
