#pragma once
// Reading the files a command is given or finds (configs, goldens, a run's
// run.json and statistics, a farm job, an OpenColorIO config and its LUTs):
// only a regular file is read, and that is checked on the opened descriptor,
// which is opened non-blocking, so a FIFO without a writer (or a device, a
// folder, a socket) is refused at once instead of blocking for ever or never
// ending (/dev/zero). Its size is checked against the caller's bound before
// anything is allocated, and at most one byte past the bound is read (a file
// still growing). Nothing here quotes a file's bytes.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vpl {

struct RegularFileRead {
    enum class Problem { None, Missing, NotRegular, TooLarge, Unreadable };
    Problem problem = Problem::None;
    std::string bytes;   // the whole file when problem is None
    std::string why;     // otherwise: what it is or what failed, e.g. "is a FIFO, not a regular file"
    std::uint64_t sizeBytes = 0;

    bool ok() const { return problem == Problem::None; }
};

// Reads `path` whole when it is a regular file of at most `maxBytes`. Never throws
// for the file's sake (a missing file is Problem::Missing). With `into`, the
// bytes go there instead of into the result's `bytes` (a scene's 4 GiB GLB is
// not held twice).
RegularFileRead readRegularFile(const std::string& path, std::uint64_t maxBytes,
                                std::vector<std::uint8_t>* into = nullptr);

// The first `headBytes` bytes of a regular file (fewer when it is shorter) and,
// in sizeBytes, its whole size: what a reader sniffs before it reads a file
// whole. Never TooLarge.
RegularFileRead readRegularFileHead(const std::string& path, std::size_t headBytes);

// The same, for files a caller must have: throws InputError at SourceLoc{path}
// with `what` (e.g. "the farm job") and the reason.
std::string readRegularFileOrThrow(const std::string& path, std::uint64_t maxBytes, const std::string& what);

// For a file a library opens itself (OpenColorIO's LUTs, OpenVDB, OpenImageIO):
// opens it as readRegularFile does, without reading it. nullopt: it is a regular
// file of at most maxBytes; otherwise the problem and its text.
std::optional<RegularFileRead> regularFileProblem(const std::string& path, std::uint64_t maxBytes);

// For a reader that streams: the descriptor of `path` opened as above (regular,
// at most maxBytes, blocking reads), which the caller closes; or -1 with
// `problem` filled.
int openRegularFile(const std::string& path, std::uint64_t maxBytes, RegularFileRead& problem);

// What a file that is not a regular one is, from its st_mode, for messages:
// "a symbolic link", "a folder", "a FIFO", "a character device", ...
const char* kindOfFile(unsigned mode);

// "1.5 GiB", "12 MiB", "300 bytes": a size for messages.
std::string describeBytes(std::uint64_t bytes);

}  // namespace vpl
