#include "io/append_file.h"

#include "pipeline/error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vpl {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
    throw RuntimeFailure("cannot " + what + " '" + path + "': " + std::strerror(err));
}

}  // namespace

AppendFile::AppendFile(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) fail("open", path, errno);
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
        const int err = errno;
        ::close(fd_);
        fail("open", path, err);
    }
    size_ = std::uint64_t(st.st_size);
}

AppendFile::~AppendFile() {
    if (fd_ >= 0) ::close(fd_);
}

void AppendFile::cutBackTo(std::uint64_t sizeBytes) noexcept {
    int r;
    do r = ::ftruncate(fd_, off_t(sizeBytes));
    while (r != 0 && errno == EINTR);
    if (r == 0) size_ = sizeBytes;
}

void AppendFile::append(std::string_view bytes) {
    const std::uint64_t before = size_;
    const auto failAndCut = [&](int err) {
        // A short write (a size limit reached part way) leaves part of the record: take it off again.
        cutBackTo(before);
        fail("write", path_, err);
    };
    const char* p = bytes.data();
    size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd_, p, left);
        if (n < 0 && errno == EINTR) continue;
        // write() returning 0 for a non-empty buffer means no room was left.
        if (n <= 0) failAndCut(n < 0 ? errno : ENOSPC);
        p += n;
        left -= size_t(n);
        size_ += std::uint64_t(n);
    }
    // fdatasync reports a full disk on file systems that allocate late (and NFS).
    int synced;
    do synced = ::fdatasync(fd_);
    while (synced != 0 && errno == EINTR);
    if (synced != 0 && errno != EINVAL) failAndCut(errno);
}

}  // namespace vpl
