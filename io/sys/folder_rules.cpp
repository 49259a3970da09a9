#include "io/sys/folder_rules.h"

namespace vpl {

namespace fs = std::filesystem;

fs::path canonicalFolder(const std::string& path) {
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(fs::absolute(path), ec);
    if (ec) canonical = fs::absolute(path).lexically_normal();
    if (canonical.has_relative_path() && !canonical.has_filename()) canonical = canonical.parent_path();
    return canonical;
}

bool isSameOrInside(const fs::path& path, const fs::path& folder) {
    const fs::path rel = path.lexically_relative(folder);
    return !rel.empty() && *rel.begin() != "..";
}

void checkFolderToWrite(const FolderUse& target, const std::vector<std::string>& filesRead, const std::string& readBy,
                        const std::vector<FolderUse>& apart) {
    const fs::path canonical = canonicalFolder(target.path);
    const std::string folder = canonical.string();
    std::string held;
    int heldCount = 0;
    for (const auto& file : filesRead) {
        if (canonicalFolder(fs::path(file).parent_path().string()) != canonical) continue;
        if (++heldCount <= 3) held += (held.empty() ? "" : ", ") + fs::path(file).filename().string();
    }
    if (heldCount > 3) held += " and " + std::to_string(heldCount - 3) + " more";
    if (heldCount)
        throw InputError(target.where, target.role + " " + folder + " holds " + held + ", which " + readBy +
                                           "; writing there could overwrite " + (heldCount > 1 ? "them" : "it") +
                                           ": give the " + target.role + " a folder of its own");
    for (const FolderUse& other : apart) {
        const fs::path o = canonicalFolder(other.path);
        const char* how = canonical == o                  ? "is"
                          : isSameOrInside(canonical, o) ? "lies inside"
                          : isSameOrInside(o, canonical) ? "contains"
                                                         : nullptr;
        if (!how) continue;
        throw InputError(target.where, target.role + " " + folder + " " + how + " the " + other.role +
                                           (canonical == o ? std::string() : " " + o.string()) + " (" +
                                           other.where.str() + "): the two must be folders apart, neither inside "
                                           "the other");
    }
}

}  // namespace vpl
