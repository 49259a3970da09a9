#pragma once
// A file that grows by whole records: each append is written and flushed
// (fdatasync) before it returns, and an append that fails (full disk, file
// too large) is cut off again, so the file holds whole records only. A process
// killed in the middle of an append can leave a last record without its end
// (its newline, for line records): readers drop such a tail.
#include <cstdint>
#include <string>
#include <string_view>

namespace vpl {

class AppendFile {
public:
    // Opens an existing file for appending. Throws RuntimeFailure naming it.
    explicit AppendFile(const std::string& path);
    ~AppendFile();
    AppendFile(const AppendFile&) = delete;
    AppendFile& operator=(const AppendFile&) = delete;

    // Appends `bytes` and flushes them. Throws RuntimeFailure ("cannot write
    // 'PATH': REASON") when it cannot; the file then ends where it did before.
    void append(std::string_view bytes);
    // Cuts the file back to `sizeBytes` (best effort: no error when it cannot).
    void cutBackTo(std::uint64_t sizeBytes) noexcept;
    std::uint64_t sizeBytes() const { return size_; }
    const std::string& path() const { return path_; }

private:
    std::string path_;
    int fd_ = -1;
    std::uint64_t size_ = 0;
};

}  // namespace vpl
