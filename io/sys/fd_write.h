#pragma once
// Whole writes to a file descriptor and data syncs, each retried through
// EINTR: the loops the atomic writer, the append-only statistics files and
// the video pipe share.
#include <cstddef>
#include <string_view>

namespace vpl {

// Writes every byte of `bytes` to fd. Returns 0, or the errno of the write
// that failed (ENOSPC for a write that took nothing: no room was left).
// `written`, when given, receives the bytes written before a failure (all of
// them on success), so a caller can take a partial record back off.
int writeFully(int fd, std::string_view bytes, std::size_t* written = nullptr);

// fdatasync(fd): 0, or its errno. EINVAL (a descriptor that cannot be synced,
// e.g. a pipe or a special file) counts as success. A full disk on file systems
// that allocate late (and NFS) shows here rather than at write().
int syncData(int fd);

}  // namespace vpl
