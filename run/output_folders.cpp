#include "run/output_folders.h"

#include "io/record/run_folder.h"
#include "io/sys/atomic_file.h"
#include "pipeline/error.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace vpl {

namespace {

namespace fs = std::filesystem;

// The PID a lock file holds, for messages; "unknown" when it holds none.
std::string lockHolder(int fd) {
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    std::string pid = n > 0 ? std::string(buf, size_t(n)) : "";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) pid = "unknown";
    return pid;
}

InputError folderInUse(const std::string& folder, const SourceLoc& where, const std::string& pid) {
    return InputError(where, "output folder " + folder + " is in use by another vplpool process (pid " + pid +
                                 ", holding " + kOutputLockName + "); two runs into one folder would mix their "
                                 "frames: wait for it to end, or give this run another folder");
}

// Takes the folder's lock for as long as the returned descriptor stays open;
// throws InputError at `where` naming the PID of the process holding it.
int lockFolder(const std::string& folder, const SourceLoc& where) {
    const std::string path = folder + "/" + kOutputLockName;
    // O_NOFOLLOW: a symbolic link planted under the lock's name is not followed to truncate its target.
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) throw RuntimeFailure("cannot open the lock file '" + path + "': " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const std::string pid = lockHolder(fd);
        ::close(fd);
        if (err != EWOULDBLOCK) throw RuntimeFailure("cannot lock '" + path + "': " + std::strerror(err));
        throw folderInUse(folder, where, pid);
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
        // The lock holds without the PID; only the message of a refused second writer lacks it.
    }
    return fd;
}

}  // namespace

std::optional<std::string> folderLockHolder(const std::string& folder) {
    const std::string path = folder + "/" + kOutputLockName;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) return std::nullopt;  // no lock file: nobody writes there
    std::optional<std::string> holder;
    // Shared: it conflicts with a writer's exclusive lock, and is let go at once.
    if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
        if (errno == EWOULDBLOCK) holder = lockHolder(fd);
    } else {
        ::flock(fd, LOCK_UN);
    }
    ::close(fd);
    return holder;
}

OutputFolders::~OutputFolders() {
    for (const int fd : locks_) ::close(fd);  // the lock files stay: deleting one would race a waiting writer
}

void OutputFolders::check(const Config& cfg, const std::vector<std::string>& sceneFiles,
                          const std::vector<FolderUse>& apart) const {
    const OutputSettings& output = cfg.output;
    const std::string folder = canonicalFolder(output.folder).string();
    if (const auto at = owners_.find(folder); at != owners_.end())
        throw InputError(output.folderWhere, "output folder " + folder + " is where " + at->second +
                                                 ", earlier in this batch, writes its frames; this config would "
                                                 "overwrite them: give it an output.folder of its own");
    checkFolderToWrite(FolderUse{output.folder, output.folderWhere, "output folder"}, sceneFiles,
                       "the scene " + cfg.scenePath + " reads", apart);
    // Another process writing there is found before this one spends time on a probe or metering.
    if (const auto pid = folderLockHolder(output.folder)) throw folderInUse(folder, output.folderWhere, *pid);
}

void OutputFolders::open(const Config& cfg, const std::string& configPath, const std::vector<std::string>& sceneFiles,
                         const std::vector<FolderUse>& apart) {
    check(cfg, sceneFiles, apart);
    const OutputSettings& output = cfg.output;
    const std::string folder = canonicalFolder(output.folder).string();
    ensureWritableFolder(output.folder);
    locks_.push_back(lockFolder(output.folder, output.folderWhere));
    owners_.emplace(folder, configPath.empty() ? "the default config" : configPath);
    const auto ours = [&](const std::string& target) { return isOwnOutputName(output, target); };
    if (const int stale = removeStaleTemporaryFiles(output.folder, ours))
        std::fprintf(stderr, "vplpool: removed %d temporary file(s) that a killed run left in %s\n", stale,
                     output.folder.c_str());
    const auto others = framesOfOtherRuns(output.folder, output, cfg.frames);
    if (!others.empty())
        std::fprintf(stderr,
                     "vplpool: warning: %s holds %zu frame file(s) of an earlier run that this run does not write "
                     "(%s%s); they stay, but run.json and the statistics describe this run alone\n",
                     output.folder.c_str(), others.size(), others.front().c_str(),
                     others.size() > 1 ? (" ... " + others.back()).c_str() : "");
}

}  // namespace vpl
