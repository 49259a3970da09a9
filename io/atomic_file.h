#pragma once
// Files appear whole or not at all: data goes to a temporary name in the same
// folder ("<name>.tmp-<pid>"), is flushed to disk, then renamed over the
// target. A failure (full disk, file too large, read-only folder, a folder in
// the way) throws RuntimeFailure naming the target file and the system's
// reason, and removes the temporary file; the target keeps its old content.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vpl {

void writeFileAtomic(const std::string& path, std::string_view bytes);
void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes);

// Removes the temporary files writeFileAtomic is writing at this moment. Only
// async-signal-safe calls (unlink), so a signal handler can call it before it
// ends the process in the middle of a write.
void removeTemporaryFilesNow() noexcept;

// Removes the temporary files that processes which no longer run (killed,
// crashed) left in a folder; returns how many. Other processes' live
// temporary files are kept.
int removeStaleTemporaryFiles(const std::string& folder);

// Creates a folder and its parents; throws RuntimeFailure when it cannot, or
// when the folder exists but is not writable.
void ensureWritableFolder(const std::string& path);

}  // namespace vpl
