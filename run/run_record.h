#pragma once
// run.json while a run writes its frames (docs/cli.md "What vplpool writes, and
// where"): one record, rewritten whole and atomically at each change, whose
// status goes "running" -> "complete", or "interrupted" (a signal stopped the
// run: the signal's name beside it), or "failed" (the error beside it), and
// which says how many frames are on disk and how long the frames took.
// `render` and `reference` keep theirs through it (run/run_session.h), and
// the farm's merge writes the merged sequence's with it; the other members
// (what the run is, for --resume: io/record/run_folder.h runIdentity; what it
// measured) are each command's own.
#include "pipeline/stats.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace vpl {

class RunRecord {
public:
    // The record of a run into `folder` (its run.json), holding `members`.
    RunRecord(const std::string& folder, nlohmann::json members);

    nlohmann::json& members() { return run_; }
    const std::string& path() const { return path_; }
    void write() const;

    // Says "running" and writes the record.
    void start();

    struct Frames {
        std::vector<FrameStats> stats;  // the rows of the frames on disk, this run's and a resumed run's
        bool stopped = false;           // a signal stopped the loop before its last frame
        double seconds = 0;             // the loop's wall time
    };
    // Runs the frame loop `loop` (runSequence, pipeline/sequence.h) of a run of
    // `total` frames. A throw from it is recorded, best effort, as "failed" with
    // its message and framesOnDisk(), and rethrown. Otherwise the record says
    // "complete" or "interrupted" (with the signal), frames_written and
    // wall_seconds, and is left unwritten: the caller adds its own members and
    // calls write().
    Frames runFrames(const std::function<std::vector<FrameStats>()>& loop, int total,
                     const std::function<std::size_t()>& framesOnDisk);
    // How the frames ended, as runFrames records it: "complete", or "interrupted" with the
    // signal when `stopped`; frames_written and wall_seconds. Leaves the record unwritten.
    void ended(std::size_t framesWritten, double wallSeconds, bool stopped);

private:
    std::string path_;
    nlohmann::json run_;
};

}  // namespace vpl
