#include "run/run_record.h"

#include "io/sys/atomic_file.h"
#include "pipeline/error.h"
#include "run/signal_stop.h"

#include <chrono>

namespace vpl {

RunRecord::RunRecord(const std::string& folder, nlohmann::json members)
    : path_(folder + "/run.json"), run_(std::move(members)) {}

void RunRecord::write() const { writeFileAtomic(path_, run_.dump(2) + "\n"); }

void RunRecord::start() {
    run_["status"] = "running";
    write();
}

RunRecord::Frames RunRecord::runFrames(const std::function<std::vector<FrameStats>()>& loop, int total,
                                       const std::function<std::size_t()>& framesOnDisk) {
    const auto t0 = std::chrono::steady_clock::now();
    Frames out;
    try {
        out.stats = loop();
    } catch (const std::exception& e) {
        // Best effort: the record says how the run ended, unless the disk refuses that too.
        run_["status"] = "failed";
        run_["error"] = e.what();
        run_["frames_written"] = framesOnDisk();
        try {
            write();
        } catch (const RuntimeFailure&) {
        }
        throw;
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.stopped = int(out.stats.size()) < total;
    ended(out.stats.size(), out.seconds, out.stopped);
    return out;
}

void RunRecord::ended(std::size_t framesWritten, double wallSeconds, bool stopped) {
    run_["status"] = stopped ? "interrupted" : "complete";
    run_["frames_written"] = framesWritten;
    run_["wall_seconds"] = wallSeconds;
    if (stopped) run_["signal"] = signalName(SignalStop::signal());
}

}  // namespace vpl
