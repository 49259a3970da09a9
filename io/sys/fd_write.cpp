#include "io/sys/fd_write.h"

#include <unistd.h>

#include <cerrno>

namespace vpl {

int writeFully(int fd, std::string_view bytes, std::size_t* written) {
    std::size_t done = 0;
    int err = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            err = n < 0 ? errno : ENOSPC;
            break;
        }
        done += std::size_t(n);
    }
    if (written) *written = done;
    return err;
}

int syncData(int fd) {
    int synced;
    do synced = ::fdatasync(fd);
    while (synced != 0 && errno == EINTR);
    return synced != 0 && errno != EINVAL ? errno : 0;
}

}  // namespace vpl
