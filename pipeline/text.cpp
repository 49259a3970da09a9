#include "pipeline/text.h"

#include <cstdio>

namespace vpl {

namespace {

// The length of the well-formed UTF-8 sequence at text[i] and its code point; 0 when it is not one.
std::size_t sequenceAt(std::string_view text, std::size_t i, unsigned& codePoint) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned b0 = byte(i);
    if (b0 < 0x80) {
        codePoint = b0;
        return 1;
    }
    std::size_t n = 0;
    unsigned min = 0;
    if (b0 >= 0xc2 && b0 <= 0xdf) n = 2, codePoint = b0 & 0x1f, min = 0x80;
    else if (b0 >= 0xe0 && b0 <= 0xef) n = 3, codePoint = b0 & 0x0f, min = 0x800;
    else if (b0 >= 0xf0 && b0 <= 0xf4) n = 4, codePoint = b0 & 0x07, min = 0x10000;
    else return 0;
    if (i + n > text.size()) return 0;
    for (std::size_t k = 1; k < n; ++k) {
        const unsigned b = byte(i + k);
        if ((b & 0xc0) != 0x80) return 0;
        codePoint = (codePoint << 6) | (b & 0x3f);
    }
    if (codePoint < min || codePoint > 0x10ffff || (codePoint >= 0xd800 && codePoint <= 0xdfff)) return 0;
    return n;
}

}  // namespace

bool isUtf8(std::string_view text) {
    unsigned cp = 0;
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t n = sequenceAt(text, i, cp);
        if (n == 0) return false;
        i += n;
    }
    return true;
}

namespace {

std::string escaped(std::string_view text, bool keepNewlines) {
    std::string out;
    out.reserve(text.size());
    const auto escape = [&](unsigned char b) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(b));
        out += buf;
    };
    unsigned cp = 0;
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t n = sequenceAt(text, i, cp);
        if (n == 0) {
            escape(static_cast<unsigned char>(text[i]));
            ++i;
            continue;
        }
        const bool kept = keepNewlines && (cp == '\n' || cp == '\t');
        const bool control = (cp < 0x20 && !kept) || cp == 0x7f || (cp >= 0x80 && cp <= 0x9f);
        if (control)
            for (std::size_t k = 0; k < n; ++k) escape(static_cast<unsigned char>(text[i + k]));
        else
            out.append(text.substr(i, n));
        i += n;
    }
    return out;
}

}  // namespace

std::string printableText(std::string_view text) { return escaped(text, true); }

std::string printableName(std::string_view text) { return escaped(text, false); }

}  // namespace vpl
