#pragma once
// Files appear whole or not at all: data goes to a temporary name in the same
// folder ("<name>.tmp-<pid>"), is flushed to disk, then renamed over the
// target. A failure (full disk, file too large, read-only folder, a folder in
// the way) throws RuntimeFailure naming the target file and the system's
// reason, and removes the temporary file; the target keeps its old content.
// Only regular files are replaced: a target that exists as anything else (a
// device such as /dev/full, a FIFO, a folder, a socket, a symbolic link, even
// one to a regular file) is refused before anything is written.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace vpl {

void writeFileAtomic(const std::string& path, std::string_view bytes);
void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes);

// Removes the temporary files writeFileAtomic is writing at this moment, and
// those another writer registered (TrackedTemporaryFile). Only
// async-signal-safe calls (unlink), so a signal handler can call it before it
// ends the process in the middle of a write.
void removeTemporaryFilesNow() noexcept;

// A temporary file another writer makes (ffmpeg's video.mp4.tmp-<pid>),
// registered for removeTemporaryFilesNow while this object lives, so that a
// process ended by a second Ctrl-C leaves no part of it behind.
class TrackedTemporaryFile {
public:
    explicit TrackedTemporaryFile(const std::string& path);
    ~TrackedTemporaryFile();
    TrackedTemporaryFile(const TrackedTemporaryFile&) = delete;
    TrackedTemporaryFile& operator=(const TrackedTemporaryFile&) = delete;

private:
    void* slot_ = nullptr;
};

// The name writeFileAtomic (and every other writer of this program) gives the
// temporary file of `path`: "<path>.tmp-<pid>".
std::string temporaryNameOf(const std::string& path);

// Removes the temporary files that processes which no longer run (killed,
// crashed) left in a folder; returns how many. Only names writeFileAtomic
// makes for a target this program writes there are candidates:
// "<target>.tmp-<pid>" with ours(target) true, a regular file (not a symbolic
// link), and no process <pid> running. Everything else stays: other
// programs' files that look alike, other processes' live temporary files.
int removeStaleTemporaryFiles(const std::string& folder, const std::function<bool(const std::string& target)>& ours);

// Creates a folder and its parents; throws RuntimeFailure when it cannot, or
// when the folder exists but is not writable.
void ensureWritableFolder(const std::string& path);

}  // namespace vpl
