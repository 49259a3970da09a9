#pragma once
// video.mp4 of a finished sequence (--video, io/record/video.h), and what
// became of it in the run's record.
#include "pipeline/config.h"

#include <nlohmann/json.hpp>

#include <string>

namespace vpl {

// video.mp4 from the sequence's PNG frames, in order (--video). Records in `run` what exists:
// "video" when it was written; "video_error" when a Ctrl-C (or SIGTERM) stopped the encoder,
// which `--resume --video` runs again. Throws RuntimeFailure when ffmpeg fails.
void writeVideo(const Config& cfg, const std::string& ffmpeg, nlohmann::json& run);

}  // namespace vpl
