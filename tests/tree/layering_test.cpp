// The house's arrows (docs/architecture.md): every room may include its own
// headers and those of the rooms below it, never one above or beside it. The
// link lines say the same for what each target links; this reads the sources,
// so an include that climbs is found even where no link would fail (a header
// used for a type alone, a static library no executable happens to pull).
#include "test_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Each room, and the rooms it may include (itself always). Rooms are matched
// longest first, so io/sys is not io.
const std::map<std::string, std::set<std::string>> kMayInclude = {
    {"pipeline", {}},
    {"io/sys", {"pipeline"}},
    {"io/formats", {"io/sys", "pipeline"}},
    {"io/record", {"io/formats", "io/sys", "pipeline"}},
    {"gpu", {"pipeline"}},
    {"reference", {"pipeline"}},
    {"run", {"io/record", "io/formats", "io/sys", "pipeline"}},
    {"farm", {"run", "io/record", "io/formats", "io/sys", "pipeline"}},
    {"cli", {"farm", "run", "gpu", "reference", "io/record", "io/formats", "io/sys", "pipeline"}},
    {"bench", {"gpu", "io/formats", "io/sys", "pipeline"}},
    {"fuzz", {"run", "io/formats", "io/sys", "pipeline"}},
};

// The room a repository path (or an include's path) is in, or "" for none.
std::string roomOf(const std::string& path) {
    std::string best;
    for (const auto& [room, allowed] : kMayInclude)
        if (path.rfind(room + "/", 0) == 0 && room.size() > best.size()) best = room;
    return best;
}

struct Include {
    std::string file;
    int line;
    std::string target;
};

std::vector<Include> includesUnder(const fs::path& root, const std::string& room) {
    std::vector<Include> out;
    const std::regex include(R"(^\s*#\s*include\s*"([^"]+)\")");
    for (const auto& entry : fs::recursive_directory_iterator(root / room)) {
        const std::string ext = entry.path().extension().string();
        if (!entry.is_regular_file() || (ext != ".h" && ext != ".cpp" && ext != ".glsl")) continue;
        const std::string rel = fs::relative(entry.path(), root).generic_string();
        if (roomOf(rel) != room) continue;  // a deeper room is checked as itself
        std::ifstream in(entry.path());
        std::string text;
        for (int n = 1; std::getline(in, text); ++n) {
            std::smatch m;
            if (std::regex_search(text, m, include)) out.push_back({rel, n, m[1].str()});
        }
    }
    return out;
}

}  // namespace

TEST(Layering, NoRoomIncludesARoomAboveOrBesideIt) {
    const fs::path root = vpltest::sourceDir();
    int checked = 0;
    for (const auto& [room, allowed] : kMayInclude) {
        ASSERT_TRUE(fs::is_directory(root / room)) << room;
        for (const Include& inc : includesUnder(root, room)) {
            const std::string target = roomOf(inc.target);
            if (target.empty() || target == room) continue;  // a system, generated or local header
            ++checked;
            EXPECT_TRUE(allowed.count(target)) << inc.file << ":" << inc.line << ": " << room << "/ includes "
                                               << inc.target << " (" << target << "/ is not below it)";
        }
    }
    // The walk found the includes between rooms (some hundreds): it did not pass by reading nothing.
    EXPECT_GT(checked, 100);
}

TEST(Layering, EveryFolderOfSourcesIsARoom) {
    // A new top-level folder of C++ sources must be given its arrows above.
    const fs::path root = vpltest::sourceDir();
    const std::set<std::string> notRooms = {"tests", "build", "cmake", "configs", "docs"};
    for (const auto& entry : fs::directory_iterator(root)) {
        const std::string name = entry.path().filename().string();
        if (!entry.is_directory() || name[0] == '.' || notRooms.count(name) || name.rfind("build", 0) == 0) continue;
        bool holdsSources = false;
        for (const auto& f : fs::recursive_directory_iterator(entry.path()))
            holdsSources = holdsSources || f.path().extension() == ".cpp";
        if (!holdsSources) continue;
        const bool known = kMayInclude.count(name) || name == "io";
        EXPECT_TRUE(known) << name << "/ holds C++ sources but has no place in the layering";
    }
    // io/ is its three rooms and nothing of its own.
    for (const auto& f : fs::directory_iterator(root / "io"))
        EXPECT_FALSE(f.path().extension() == ".cpp" || f.path().extension() == ".h")
            << "io/" << f.path().filename().string() << " belongs in io/sys, io/formats or io/record";
}
