#include "run/signal_stop.h"

#include "io/sys/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace vpl {

namespace {

// The signal that stopped the run, written by the handler; 0 while none.
std::atomic<int> g_stopSignal{0};
static_assert(std::atomic<int>::is_always_lock_free, "read and written in a signal handler");
struct sigaction g_previousInt, g_previousTerm;
bool g_installedInt = false, g_installedTerm = false;
bool g_stderrIsTty = false;

void onStopSignal(int sig) {
    int none = 0;
    if (g_stopSignal.compare_exchange_strong(none, sig)) {
        // On a terminal the progress bar holds the line: start a new one.
        static const char msg[] = "\nvplpool: stopping after this frame (interrupt again to stop now)\n";
        const int skip = g_stderrIsTty ? 0 : 1;
        [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg + skip, sizeof msg - 1 - skip);
        return;
    }
    // A second signal: no half-written file may stay behind, then end as the signal would.
    removeTemporaryFilesNow();
    ::signal(sig, SIG_DFL);
    ::raise(sig);  // delivered (and fatal) as soon as this handler returns
}

bool install(int sig, struct sigaction& previous) {
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    if (::sigaction(sig, nullptr, &previous) != 0 || previous.sa_handler == SIG_IGN) return false;
    return ::sigaction(sig, &sa, nullptr) == 0;
}

}  // namespace

SignalStop::SignalStop() {
    g_stopSignal.store(0);
    g_stderrIsTty = ::isatty(STDERR_FILENO);
    g_installedInt = install(SIGINT, g_previousInt);
    g_installedTerm = install(SIGTERM, g_previousTerm);
}

SignalStop::~SignalStop() {
    if (g_installedInt) ::sigaction(SIGINT, &g_previousInt, nullptr);
    if (g_installedTerm) ::sigaction(SIGTERM, &g_previousTerm, nullptr);
    g_installedInt = g_installedTerm = false;
}

bool SignalStop::stopRequested() { return g_stopSignal.load() != 0; }
int SignalStop::signal() { return g_stopSignal.load(); }

int SignalStop::endBySignal(int sig) {
    std::fflush(stdout);
    std::fflush(stderr);
    ::signal(sig, SIG_DFL);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, sig);
    ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    ::raise(sig);
    return 128 + sig;
}

const char* signalName(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

}  // namespace vpl
