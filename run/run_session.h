#pragma once
// One run of a command that writes a frame sequence into an output folder
// (`render`, `reference`, and `farm task` through render): the life such a run
// has whatever draws its frames. In order:
//   1. RunSession(): the output folder opened and locked (OutputFolders::open);
//   2. resume(): with --resume, where an earlier run of the same render stopped
//      (io/record/run_folder.h findResumePoint), said on stderr;
//   3. start(): the statistics files (when the run writes them) and run.json
//      "running" (RunRecord);
//   4. runFrames(): the frame loop (pipeline/sequence.h runSequence) with the
//      command's hooks, which draw, write and report each frame; a stop by
//      signal ends it early, a throw is recorded as "failed";
//   5. finish(): run.json written, then the contact sheet and report.html
//      (when asked, after a complete run for the sheet) and video.mp4 (when
//      asked, after a complete run), run.json rewritten with what became of it.
// The command keeps what only it knows: its members of run.json (what the run
// is and what it measured), its hooks and its closing message. GL-free: the
// frames are the hooks' business.
#include "io/record/run_folder.h"
#include "pipeline/config.h"
#include "pipeline/scene.h"
#include "pipeline/sequence.h"
#include "run/output_folders.h"
#include "run/run_record.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace vpl {

// The first n frames a range writes, for messages: "frame 3", "frames 0-4", or with
// gaps "3 frames (0 to 10)".
std::string firstFrames(const FrameRange& frames, int n);

class RunSession {
public:
    // Opens `cfg`'s output folder among `folders` (its rules, its lock); `sceneFiles`
    // and `apart` as OutputFolders::open takes them.
    RunSession(const Config& cfg, const std::string& configPath, OutputFolders& folders,
               const std::vector<std::string>& sceneFiles, const std::vector<FolderUse>& apart = {});

    // --resume: the frames an earlier run into the folder completed, when its record's
    // identity (`run`, run.json's members so far) agrees with this run's but for `ignored`
    // (kResumeIgnores), and says on stderr where the run goes on. `carriesState`: frames
    // depend on the ones before (framesCarryState), so completed ones are stepped through again.
    // Throws as findResumePoint does.
    void resume(const nlohmann::json& run, const std::vector<std::string>& ignored, bool carriesState);
    const ResumePoint& resumePoint() const { return resumeAt_; }
    int framesDone() const { return int(resumeAt_.completed.size()); }
    // A run resumed after a complete one: nothing is left to draw.
    bool finishedBefore() const;
    // The frames done are stepped through again before the first one drawn.
    bool replays() const;

    // run.json's record from `members` on, and, when `statsPasses` is set, the
    // statistics files listing exactly the frames done (with those passes' columns),
    // each row appended as its frame finishes. Says "running".
    void start(nlohmann::json members, const std::optional<std::vector<std::string>>& statsPasses);
    RunRecord& record() { return *record_; }

    // The frame loop over `scene` with `hooks` (their statsChanged is the session's);
    // RunRecord::runFrames.
    RunRecord::Frames runFrames(const Scene& scene, SequenceHooks hooks);

    // Writes run.json; with `report`, the contact sheet (a complete run's PNGs) and
    // report.html; with `ffmpeg` (its path, "" for none) and a complete run, video.mp4
    // and run.json again with its record. Throws RuntimeFailure when ffmpeg fails,
    // run.json then saying so.
    void finish(const RunRecord::Frames& ran, bool report, const std::string& ffmpeg);
    // finishedBefore(): adds video.mp4 when `ffmpeg` is set and the folder lacks it,
    // recorded in the earlier run.json.
    void addMissingVideo(const std::string& ffmpeg) const;

private:
    const Config& cfg_;
    std::string configPath_;
    ResumePoint resumeAt_;
    std::optional<RunRecord> record_;
    std::optional<StatsFiles> statsFiles_;
    std::size_t framesOnDisk_ = 0;
};

}  // namespace vpl
