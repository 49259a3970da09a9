// The shared scenes folder holds exactly the scenes tests/shared_scenes.h
// lists, so that every-scene tests cover each one with a stated outcome.
#include "shared_scenes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

namespace {

namespace fs = std::filesystem;

TEST(SharedScenes, TheFolderHoldsExactlyTheListedScenes) {
    VPL_REQUIRE_SCENES(dir);
    std::set<std::string> listed, found;
    for (const auto& s : vpltest::sharedScenes()) listed.insert(s.path);
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        const auto ext = e.path().extension();
        if (ext == ".glb" || ext == ".gltf") found.insert(fs::relative(e.path(), dir).generic_string());
    }
    for (const auto& f : found)
        EXPECT_TRUE(listed.count(f)) << f << " is in " << dir
                                     << " but not in tests/shared_scenes.h: add it with its expected outcome";
    for (const auto& l : listed) EXPECT_TRUE(found.count(l)) << l << " is listed in tests/shared_scenes.h but not in " << dir;
}

}  // namespace
