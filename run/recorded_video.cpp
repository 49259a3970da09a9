#include "run/recorded_video.h"

#include "io/record/video.h"
#include "pipeline/error.h"
#include "pipeline/sequence.h"
#include "run/signal_stop.h"

#include <chrono>
#include <cstdio>
#include <vector>

namespace vpl {

void writeVideo(const Config& cfg, const std::string& ffmpeg, nlohmann::json& run) {
    std::vector<std::string> pngs;
    for (int i = 0; i < cfg.frames.count(); ++i)
        pngs.push_back(cfg.output.folder + "/" + frameFileStem(cfg.output, cfg.frames.at(i)) + ".png");
    const auto t0 = std::chrono::steady_clock::now();
    run.erase("video");
    run.erase("video_error");
    bool written = false;
    try {
        written = encodeVideo(ffmpeg, pngs, cfg.frames.fps, cfg.output.folder + "/" + kVideoName,
                              &SignalStop::stopRequested);
    } catch (const RuntimeFailure& e) {
        run["video_error"] = e.what();
        throw;
    }
    if (!written) {
        run["video_error"] = std::string("stopped by ") + signalName(SignalStop::signal()) +
                             " before the video was finished; `render --resume --video` encodes it";
        std::fprintf(stderr, "vplpool: %s: no video (the frames are complete)\n", run["video_error"].get<std::string>().c_str());
        return;
    }
    run["video"] = kVideoName;
    std::fprintf(stderr, "vplpool: wrote %s/%s (%zu frames at %g fps, H.264, %.2f s)\n", cfg.output.folder.c_str(),
                 kVideoName, pngs.size(), double(cfg.frames.fps),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace vpl
