#include "io/sys/append_file.h"

#include "io/sys/fd_write.h"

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
    std::size_t written = 0;
    const int err = writeFully(fd_, bytes, &written);
    size_ += std::uint64_t(written);
    if (err) failAndCut(err);
    if (const int syncErr = syncData(fd_)) failAndCut(syncErr);
}

}  // namespace vpl
