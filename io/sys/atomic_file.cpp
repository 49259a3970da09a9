#include "io/sys/atomic_file.h"

#include "io/sys/fd_write.h"
#include "io/sys/regular_file.h"

#include "pipeline/error.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>

namespace vpl {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
    throw RuntimeFailure("cannot " + what + " '" + path + "': " + std::strerror(err));
}

// Temporary files being written, readable from a signal handler: a slot's path
// is complete before `state` says Live, and the handler only reads Live slots.
// Slots for more writers at once than this are not tracked (files still stay
// whole; only an abort at that moment could leave a temporary file).
constexpr int kSlots = 8;
enum SlotState : int { kFree, kClaimed, kLive };
struct TempSlot {
    std::atomic<int> state{kFree};
    char path[PATH_MAX];
};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slots' states");
TempSlot g_tempSlots[kSlots];

class TrackedTemp {
public:
    explicit TrackedTemp(const std::string& path) {
        if (path.size() >= PATH_MAX) return;
        for (auto& s : g_tempSlots) {
            int expected = kFree;
            if (s.state.compare_exchange_strong(expected, kClaimed)) {
                std::memcpy(s.path, path.c_str(), path.size() + 1);
                s.state.store(kLive, std::memory_order_release);
                slot_ = &s;
                return;
            }
        }
    }
    ~TrackedTemp() {
        if (slot_) slot_->state.store(kFree, std::memory_order_release);
    }
    TrackedTemp(const TrackedTemp&) = delete;
    TrackedTemp& operator=(const TrackedTemp&) = delete;

private:
    TempSlot* slot_ = nullptr;
};

constexpr const char* kTempTag = ".tmp-";


}  // namespace

TrackedTemporaryFile::TrackedTemporaryFile(const std::string& path) : slot_(new TrackedTemp(path)) {}
TrackedTemporaryFile::~TrackedTemporaryFile() { delete static_cast<TrackedTemp*>(slot_); }

std::string temporaryNameOf(const std::string& path) { return path + kTempTag + std::to_string(::getpid()); }

void removeTemporaryFilesNow() noexcept {
    for (auto& s : g_tempSlots)
        if (s.state.load(std::memory_order_acquire) == kLive) ::unlink(s.path);
}

void writeFileAtomic(const std::string& path, std::string_view bytes) {
    // rename() would replace whatever is there: a device node (as root), a FIFO another program
    // reads, a symbolic link. Only a regular file (or nothing) is ours to replace.
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
        throw RuntimeFailure("cannot write '" + path + "': it is " + kindOfFile(st.st_mode) +
                             ", and vplpool replaces only regular files (remove it, or write to another path)");
    const std::string tmp = temporaryNameOf(path);
    // Tracked before it exists, so that no moment has an untracked temporary file.
    const TrackedTemp tracked(tmp);
    const auto failAndRemove = [&](int fd, const std::string& what, int err) {
        if (fd >= 0) ::close(fd);
        ::unlink(tmp.c_str());
        fail(what, path, err);
    };
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) fail("create a temporary file '" + tmp + "' for", path, errno);
    if (const int err = writeFully(fd, bytes)) failAndRemove(fd, "write", err);
    if (const int err = syncData(fd)) failAndRemove(fd, "write", err);
    // Linux releases the descriptor even when close() reports EINTR; the data is already synced.
    if (::close(fd) != 0 && errno != EINTR) failAndRemove(-1, "write", errno);
    if (::rename(tmp.c_str(), path.c_str()) != 0) failAndRemove(-1, "rename a temporary file to", errno);
}

void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

int removeStaleTemporaryFiles(const std::string& folder, const std::function<bool(const std::string& target)>& ours) {
    std::error_code ec;
    int removed = 0;
    for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
        const std::string name = e.path().filename().string();
        const auto tag = name.rfind(kTempTag);
        if (tag == std::string::npos || tag == 0) continue;
        const std::string pidText = name.substr(tag + std::strlen(kTempTag));
        if (pidText.empty() || pidText.size() > 9 || pidText.find_first_not_of("0123456789") != std::string::npos) continue;
        if (!ours(name.substr(0, tag))) continue;  // another program's file that only looks like ours
        std::error_code typeEc;
        if (!std::filesystem::is_regular_file(e.symlink_status(typeEc)) || typeEc) continue;  // we write regular files only
        const pid_t pid = pid_t(std::stol(pidText));
        // kill(pid, 0) fails with ESRCH only when no such process exists.
        if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
        if (std::filesystem::remove(e.path(), ec)) ++removed;
    }
    return removed;
}

void ensureWritableFolder(const std::string& path) {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) throw RuntimeFailure("cannot create output folder '" + path + "': " + ec.message());
    if (!std::filesystem::is_directory(path)) throw RuntimeFailure("output path '" + path + "' is not a folder");
    if (::access(path.c_str(), W_OK) != 0) fail("write into output folder", path, errno);
}

}  // namespace vpl
