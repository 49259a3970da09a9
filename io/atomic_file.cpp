#include "io/atomic_file.h"

#include "pipeline/error.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace vpl {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
    throw RuntimeFailure("cannot " + what + " '" + path + "': " + std::strerror(err));
}

}  // namespace

void writeFileAtomic(const std::string& path, std::string_view bytes) {
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail("create", tmp, errno);
    const char* p = bytes.data();
    size_t left = bytes.size();
    while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            int err = n < 0 ? errno : ENOSPC;
            ::close(fd);
            ::unlink(tmp.c_str());
            fail("write", path, err);
        }
        p += n;
        left -= size_t(n);
    }
    // fdatasync reports a full disk on file systems that allocate late.
    if (::fdatasync(fd) != 0 && errno != EINVAL) {
        int err = errno;
        ::close(fd);
        ::unlink(tmp.c_str());
        fail("write", path, err);
    }
    if (::close(fd) != 0) {
        int err = errno;
        ::unlink(tmp.c_str());
        fail("write", path, err);
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        int err = errno;
        ::unlink(tmp.c_str());
        fail("rename a temporary file to", path, err);
    }
}

void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void ensureWritableFolder(const std::string& path) {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) throw RuntimeFailure("cannot create output folder '" + path + "': " + ec.message());
    if (!std::filesystem::is_directory(path)) throw RuntimeFailure("output path '" + path + "' is not a folder");
    if (::access(path.c_str(), W_OK) != 0) fail("write into output folder", path, errno);
}

}  // namespace vpl
