#include "io/sys/regular_file.h"

#include "pipeline/error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>

namespace vpl {

namespace {

// Opens `path` for reading, checked regular and within the bound; -1 with `out` saying why.
int openChecked(const std::string& path, std::uint64_t maxBytes, RegularFileRead& out) {
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
        const int err = errno;
        out.problem = err == ENOENT ? RegularFileRead::Problem::Missing : RegularFileRead::Problem::Unreadable;
        out.why = err == ENOENT ? std::string("does not exist") : std::string("cannot be opened: ") + std::strerror(err);
        return -1;
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        out.problem = RegularFileRead::Problem::Unreadable;
        out.why = std::string("cannot be read: ") + std::strerror(errno);
        ::close(fd);
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        out.problem = RegularFileRead::Problem::NotRegular;
        out.why = std::string("is ") + kindOfFile(st.st_mode) + ", not a regular file";
        ::close(fd);
        return -1;
    }
    out.sizeBytes = std::uint64_t(st.st_size);
    if (out.sizeBytes > maxBytes) {
        out.problem = RegularFileRead::Problem::TooLarge;
        out.why = "is " + describeBytes(out.sizeBytes) + ", more than the " + describeBytes(maxBytes) +
                  " such a file may hold";
        ::close(fd);
        return -1;
    }
    // A regular file never blocks; reads go on as usual.
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    return fd;
}

}  // namespace

const char* kindOfFile(unsigned mode) {
    if (S_ISLNK(mode)) return "a symbolic link";
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

std::string describeBytes(std::uint64_t bytes) {
    char buf[48];
    if (bytes >= (std::uint64_t(1) << 30)) std::snprintf(buf, sizeof buf, "%.1f GiB", double(bytes) / double(1 << 30));
    else if (bytes >= (std::uint64_t(1) << 20)) std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1 << 20));
    else if (bytes >= 1024) std::snprintf(buf, sizeof buf, "%.1f KiB", double(bytes) / 1024.0);
    else std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(bytes));
    return buf;
}

namespace {

template <class Bytes>
bool readAllInto(int fd, std::uint64_t sizeHint, std::uint64_t maxBytes, Bytes& bytes, RegularFileRead& out) {
    // Up to one byte past the bound, whatever the size said: a file may grow while it is read.
    const std::uint64_t cap = maxBytes + 1;
    bytes.resize(std::size_t(std::min<std::uint64_t>(sizeHint + 1, cap)));
    std::size_t have = 0;
    for (;;) {
        if (have == bytes.size()) {
            if (have >= cap) break;
            bytes.resize(std::size_t(std::min<std::uint64_t>(std::uint64_t(have) * 2 + 4096, cap)));
        }
        const ssize_t n = ::read(fd, reinterpret_cast<char*>(bytes.data()) + have, bytes.size() - have);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            out.problem = RegularFileRead::Problem::Unreadable;
            out.why = std::string("cannot be read: ") + std::strerror(errno);
            bytes.clear();
            return false;
        }
        if (n == 0) break;
        have += std::size_t(n);
    }
    bytes.resize(have);
    if (have > maxBytes) {
        out.problem = RegularFileRead::Problem::TooLarge;
        out.why = "grew past the " + describeBytes(maxBytes) + " such a file may hold while it was read";
        bytes.clear();
        return false;
    }
    return true;
}

}  // namespace

RegularFileRead readRegularFile(const std::string& path, std::uint64_t maxBytes, std::vector<std::uint8_t>* into) {
    RegularFileRead out;
    const int fd = openChecked(path, maxBytes, out);
    if (fd < 0) return out;
    if (into) readAllInto(fd, out.sizeBytes, maxBytes, *into, out);
    else readAllInto(fd, out.sizeBytes, maxBytes, out.bytes, out);
    ::close(fd);
    return out;
}

RegularFileRead readRegularFileHead(const std::string& path, std::size_t headBytes) {
    RegularFileRead out;
    const int fd = openChecked(path, std::numeric_limits<std::uint64_t>::max(), out);
    if (fd < 0) return out;
    out.bytes.resize(std::size_t(std::min<std::uint64_t>(out.sizeBytes, headBytes)));
    std::size_t have = 0;
    while (have < out.bytes.size()) {
        const ssize_t n = ::read(fd, out.bytes.data() + have, out.bytes.size() - have);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            out.problem = RegularFileRead::Problem::Unreadable;
            out.why = std::string("cannot be read: ") + std::strerror(errno);
            break;
        }
        if (n == 0) break;
        have += std::size_t(n);
    }
    out.bytes.resize(out.ok() ? have : 0);
    ::close(fd);
    return out;
}

std::string readRegularFileOrThrow(const std::string& path, std::uint64_t maxBytes, const std::string& what) {
    RegularFileRead r = readRegularFile(path, maxBytes);
    if (!r.ok()) throw InputError(SourceLoc{path}, what + " " + r.why);
    return std::move(r.bytes);
}

int openRegularFile(const std::string& path, std::uint64_t maxBytes, RegularFileRead& problem) {
    return openChecked(path, maxBytes, problem);
}

std::optional<RegularFileRead> regularFileProblem(const std::string& path, std::uint64_t maxBytes) {
    RegularFileRead out;
    const int fd = openChecked(path, maxBytes, out);
    if (fd < 0) return out;
    ::close(fd);
    return std::nullopt;
}

}  // namespace vpl
