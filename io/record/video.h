#pragma once
// --video: an H.264 MP4 of a finished sequence, encoded by ffmpeg (an external
// program, found with findOnPath in io/sys/host_info.h; the image sequence never needs it). The PNG frames
// are piped to ffmpeg in order, so any output pattern and any frame selection
// work; the MP4 plays them one after another at the sequence's fps.
#include <functional>
#include <string>
#include <vector>

namespace vpl {

// Its file name in the output folder.
inline constexpr const char* kVideoName = "video.mp4";

// Encodes `pngFiles` (paths, in order, all the same size) into `mp4Path` with
// `ffmpeg` (its path): H.264 (libx264), yuv420p (odd sizes padded to even),
// `fps` frames per second. ffmpeg writes `<mp4Path>.tmp-<pid>`, renamed over
// mp4Path when it succeeded and removed when it did not (or by a second
// Ctrl-C: the name is a TrackedTemporaryFile). ffmpeg runs in a process group
// of its own, so a Ctrl-C at the terminal does not cut it short (vplpool's own
// handler decides), and ends with vplpool (PR_SET_PDEATHSIG) however vplpool
// ends. `stopRequested` is asked while frames go to ffmpeg and while it
// finishes: once true, ffmpeg is ended, the temporary file removed and false
// returned (no video). Returns true when mp4Path was written. Throws
// RuntimeFailure with ffmpeg's last message lines when it fails or a frame
// cannot be read.
bool encodeVideo(const std::string& ffmpeg, const std::vector<std::string>& pngFiles, double fps,
                 const std::string& mp4Path, const std::function<bool()>& stopRequested = {});

}  // namespace vpl
