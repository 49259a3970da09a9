#include "run/batch.h"

#include "pipeline/error.h"
#include "pipeline/text.h"
#include "run/signal_stop.h"

#include <chrono>
#include <cstdio>

namespace vpl {

int runBatch(const std::vector<std::string>& configs, const char* what,
             const std::function<RunOutcome(const std::string& configPath)>& one) {
    const std::vector<std::string> paths = configs.empty() ? std::vector<std::string>{""} : configs;
    const auto start = std::chrono::steady_clock::now();
    int stopSignal = 0;
    {
        const SignalStop signals;
        std::vector<std::string> failures, notStarted;
        bool anyRuntimeFailure = false;
        std::string stoppedIn;
        int finished = 0, checksFailed = 0;
        long long frames = 0;
        for (const auto& path : paths) {
            const std::string name = path.empty() ? std::string("(default config)") : path;
            if (SignalStop::stopRequested()) {
                notStarted.push_back(name);
                continue;
            }
            try {
                const RunOutcome outcome = one(path);
                frames += outcome.framesWritten;
                if (!outcome.checkPassed) ++checksFailed;
                if (outcome.finished) ++finished;
                else stoppedIn = name;
            } catch (const InputError& e) {
                if (paths.size() == 1) throw;
                failures.push_back(printableText(e.what()));
                std::fprintf(stderr, "vplpool: error: %s\n", failures.back().c_str());
            } catch (const RuntimeFailure& e) {
                if (paths.size() == 1) throw;
                failures.push_back(printableText(e.what()));
                std::fprintf(stderr, "vplpool: failed: %s\n", failures.back().c_str());
                anyRuntimeFailure = true;
            }
        }
        stopSignal = SignalStop::signal();
        if (paths.size() > 1) {
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::fprintf(stderr, "vplpool: batch of %zu %s in %.1f s: %d finished, %lld frame%s written\n", paths.size(),
                         what, seconds, finished, frames, frames == 1 ? "" : "s");
            if (stopSignal) {
                std::fprintf(stderr, "vplpool: batch interrupted by %s: %zu of %zu configs not started\n",
                             signalName(stopSignal), notStarted.size(), paths.size());
                if (!stoppedIn.empty()) std::fprintf(stderr, "  stopped early: %s\n", stoppedIn.c_str());
                for (const auto& n : notStarted) std::fprintf(stderr, "  not started: %s\n", n.c_str());
            }
            if (!failures.empty()) {
                std::fprintf(stderr, "vplpool: %zu of %zu %s failed:\n", failures.size(), paths.size(), what);
                for (const auto& f : failures) std::fprintf(stderr, "  %s\n", f.c_str());
            }
        }
        if (!stopSignal && !failures.empty()) return anyRuntimeFailure ? 1 : 2;
        if (!stopSignal && checksFailed) return kExitPastThreshold;
    }
    // The handlers are restored by now, so the signal ends the process as it would have.
    return stopSignal ? SignalStop::endBySignal(stopSignal) : 0;
}

}  // namespace vpl
