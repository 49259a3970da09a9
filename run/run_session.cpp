#include "run/run_session.h"

#include "io/record/run_summary.h"
#include "io/record/video.h"
#include "io/sys/atomic_file.h"
#include "pipeline/error.h"
#include "run/recorded_video.h"

#include <cstdio>
#include <filesystem>

namespace vpl {

namespace {

std::string frameSpan(int first, int last) {
    return first == last ? "frame " + std::to_string(first) : "frames " + std::to_string(first) + "-" + std::to_string(last);
}

}  // namespace

std::string firstFrames(const FrameRange& frames, int n) {
    if (frames.picked.empty() || n == 1) return frameSpan(frames.start, frames.at(n - 1));
    return std::to_string(n) + " frames (" + std::to_string(frames.start) + " to " + std::to_string(frames.at(n - 1)) + ")";
}

RunSession::RunSession(const Config& cfg, const std::string& configPath, OutputFolders& folders,
                       const std::vector<std::string>& sceneFiles, const std::vector<FolderUse>& apart)
    : cfg_(cfg), configPath_(configPath) {
    folders.open(cfg, configPath, sceneFiles, apart);
}

void RunSession::resume(const nlohmann::json& run, const std::vector<std::string>& ignored, bool carriesState) {
    const std::string& folder = cfg_.output.folder;
    resumeAt_ = findResumePoint(folder, runIdentity(run.dump()), ignored, cfg_.output, cfg_.frames);
    const int done = framesDone(), total = cfg_.frames.count();
    if (!resumeAt_.previousRun)
        std::fprintf(stderr, "vplpool: nothing to resume in %s (no run.json): rendering from frame %d\n", folder.c_str(),
                     cfg_.frames.start);
    else if (done == total)
        std::fprintf(stderr, "vplpool: all %d frames in %s are already complete\n", total, folder.c_str());
    else if (done == 0)
        std::fprintf(stderr, "vplpool: no frame in %s is complete: rendering from frame %d\n", folder.c_str(),
                     cfg_.frames.start);
    else
        std::fprintf(stderr, "vplpool: resuming at frame %d: %s complete%s\n", cfg_.frames.at(done),
                     firstFrames(cfg_.frames, done).c_str(),
                     carriesState ? " (stepping the VPL pool through them again, nothing drawn)" : "");
}

bool RunSession::finishedBefore() const {
    return framesDone() == cfg_.frames.count() && resumeAt_.previousStatus == "complete";
}

bool RunSession::replays() const {
    return framesDone() > 0 && framesDone() < cfg_.frames.count() && framesCarryState(cfg_.render.mode);
}

void RunSession::addMissingVideo(const std::string& ffmpeg) const {
    const std::string& folder = cfg_.output.folder;
    std::error_code ec;
    if (ffmpeg.empty() || std::filesystem::exists(folder + "/" + kVideoName, ec)) return;
    nlohmann::json previous = nlohmann::json::parse(readRunJsonText(folder + "/run.json"));
    const auto record = [&] { writeFileAtomic(folder + "/run.json", previous.dump(2) + "\n"); };
    try {
        writeVideo(cfg_, ffmpeg, previous);
    } catch (const RuntimeFailure&) {
        record();
        throw;
    }
    record();
}

void RunSession::start(nlohmann::json members, const std::optional<std::vector<std::string>>& statsPasses) {
    // The statistics files list exactly the complete frames from now on, before run.json names
    // this run: rows another render left there must never pass for this one's on --resume.
    if (statsPasses) statsFiles_.emplace(cfg_.output.folder, *statsPasses, resumeAt_.completed);
    framesOnDisk_ = resumeAt_.completed.size();
    record_.emplace(cfg_.output.folder, std::move(members));
    record_->start();
}

RunRecord::Frames RunSession::runFrames(const Scene& scene, SequenceHooks hooks) {
    // A row is appended after every frame, so a stop at any point leaves the statistics matching the frames on disk.
    hooks.statsChanged = [this](const std::vector<FrameStats>& all) {
        if (statsFiles_) statsFiles_->append(all.back());
        framesOnDisk_ = all.size();
    };
    return record_->runFrames([&] { return runSequence(scene, cfg_, hooks, resumeAt_.completed); }, cfg_.frames.count(),
                              [this] { return framesOnDisk_; });
}

void RunSession::finish(const RunRecord::Frames& ran, bool report, const std::string& ffmpeg) {
    record_->write();
    if (report) {
        const std::string sheet = !ran.stopped && cfg_.output.png ? writeContactSheet(cfg_) : std::string();
        writeReport(cfg_, configPath_, record_->members(), ran.stats, sheet);
    }
    if (!ran.stopped && !ffmpeg.empty()) {
        // The frames are complete whatever the encoder does; run.json says what became of the video.
        try {
            writeVideo(cfg_, ffmpeg, record_->members());
        } catch (const RuntimeFailure&) {
            record_->write();
            throw;
        }
        record_->write();
    }
}

}  // namespace vpl
