#include "io/formats/uri_policy.h"

#include <filesystem>
#include <iterator>

namespace vpl {

namespace {

namespace fs = std::filesystem;

// "scheme:" as RFC 3986 spells one: a letter, then letters, digits, '+', '-' or '.'.
bool hasScheme(const std::string& uri) {
    const auto colon = uri.find(':');
    if (colon == std::string::npos || colon == 0) return false;
    const auto isAlpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
    if (!isAlpha(uri[0])) return false;
    for (std::size_t i = 1; i < colon; ++i) {
        const char c = uri[i];
        if (!isAlpha(c) && !(c >= '0' && c <= '9') && c != '+' && c != '-' && c != '.') return false;
    }
    return true;
}

// Absolute, symbolic links of the part that exists resolved, "." and ".." gone.
fs::path canonicalOf(const fs::path& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
    if (ec) c = fs::absolute(p).lexically_normal();
    return c;
}

// Whether `path` is `folder` or lies below it, comparing whole components.
bool isWithin(const fs::path& path, const fs::path& folder) {
    auto p = path.begin();
    for (auto f = folder.begin(); f != folder.end(); ++f, ++p) {
        if (f->empty() && std::next(f) == folder.end()) break;  // a trailing separator
        if (p == path.end() || *p != *f) return false;
    }
    return true;
}

}  // namespace

std::string decodeUri(const std::string& s) {  // as tinygltf's dlib::urldecode
    auto hex = [](char ch) -> int {
        if (ch >= '0' && ch <= '9') return ch - '0';
        if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
        if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
        return 0;
    };
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '+') {
            out += ' ';
        } else if (s[i] == '%' && s.size() > i + 2) {
            out += char(hex(s[i + 1]) << 4 | hex(s[i + 2]));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

ResolvedUri resolveSceneUri(const std::string& uri, const std::string& sceneFolder, const UriPolicy& policy) {
    ResolvedUri r;
    const std::string quoted = "'" + uri + "'";
    if (hasScheme(uri)) {
        r.error = "URI " + quoted + " has a scheme; only files beside the scene (relative paths) and data: URIs "
                  "are read (a file name with ':' in its first part is written with %3A)";
        return r;
    }
    const std::string decoded = decodeUri(uri);
    for (const char c : decoded) {
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
            r.error = "URI " + quoted + " holds a control character once percent-decoded; file names may not";
            return r;
        }
    }
    if (decoded.empty()) {
        r.error = "URI is empty";
        return r;
    }
    if (decoded.front() == '/') {
        r.error = "URI " + quoted + " is an absolute path; only files in the scene's folder are read, named "
                  "relative to it";
        return r;
    }
    const fs::path folder = sceneFolder.empty() ? fs::path(".") : fs::path(sceneFolder);
    r.path = sceneFolder.empty() ? decoded : (fs::path(sceneFolder) / decoded).string();
    const fs::path canonical = canonicalOf(folder / decoded);
    const fs::path home = canonicalOf(folder);
    bool inside = isWithin(canonical, home);
    for (const auto& extra : policy.allowedFolders) inside = inside || isWithin(canonical, canonicalOf(extra));
    if (!inside) {
        std::string allowed = home.string();
        for (const auto& extra : policy.allowedFolders) allowed += ", " + canonicalOf(extra).string();
        r.path.clear();
        r.error = "URI " + quoted + " leads outside the folders a scene may read (" + allowed +
                  ", with symbolic links followed); allow another folder with --allow-folder DIR";
        return r;
    }
    r.canonical = canonical.string();
    return r;
}

}  // namespace vpl
