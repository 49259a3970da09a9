#pragma once
// Files appear whole or not at all: data goes to a temporary name in the same
// folder, is flushed to disk, then renamed over the target. A failure (full
// disk, read-only folder) throws RuntimeFailure naming the path and the
// system's reason, and removes the temporary file.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vpl {

void writeFileAtomic(const std::string& path, std::string_view bytes);
void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes);

// Creates a folder and its parents; throws RuntimeFailure when it cannot, or
// when the folder exists but is not writable.
void ensureWritableFolder(const std::string& path);

}  // namespace vpl
