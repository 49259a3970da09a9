#pragma once
// Ctrl-C and SIGTERM for the commands that write frame sequences: the first
// signal asks the run to stop after its frame, a second ends it at once.

namespace vpl {

// SIGINT and SIGTERM for commands that write frame sequences. While a
// SignalStop lives, the first signal only sets a flag (the command finishes
// the frame in progress, writes its statistics and run.json, then stops:
// pass stopRequested() to runSequence and check it between batch items); a
// second one removes the temporary files being written and ends the process
// at once. A signal ignored when the scope opened (nohup) stays ignored.
class SignalStop {
public:
    SignalStop();   // installs the handlers; resets the flag
    ~SignalStop();  // restores the previous handlers
    SignalStop(const SignalStop&) = delete;
    SignalStop& operator=(const SignalStop&) = delete;

    static bool stopRequested();  // async-signal-safe flag read
    static int signal();          // 0, or the first signal received
    // Ends the process by `sig` with its default action, as a shell expects of
    // a program stopped by Ctrl-C (so a shell loop around it stops too).
    // Returns 128 + sig only when the process survives that.
    static int endBySignal(int sig);
};

// "SIGINT", "SIGTERM" or "a signal", for messages and run.json.
const char* signalName(int sig);

}  // namespace vpl
