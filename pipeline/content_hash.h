#pragma once
// FNV-1a, 64 bit, over bytes and strings: how a run tells that what it reads
// (a scene's files, an OpenColorIO config and its LUTs) changed between two
// runs (--resume, farm chunks). A change detector, not a security measure.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace vpl {

class ContentHash {
public:
    void add(const void* p, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 0x100000001b3ull;
    }
    // With a terminator, so that consecutive fields stay apart ("ab","c" is not "a","bc").
    void add(std::string_view s) {
        add(s.data(), s.size());
        const char end = '\0';
        add(&end, 1);
    }
    std::string hex() const {
        char buf[17];
        std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
        return buf;
    }

private:
    std::uint64_t h_ = 0xcbf29ce484222325ull;
};

}  // namespace vpl
