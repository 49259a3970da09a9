// Where a command may write (io/sys/folder_rules.h), the rule render, reference,
// --update-goldens, compare --diff and farm's job folder share: a folder
// written holds none of the files the command reads, and two folders kept
// apart are never the same or nested. The cases are the issue's: the goldens
// as the output folder (a check of frames against themselves passed), a
// goldens folder holding the scene's texture (overwritten by a render).
#include "io/sys/folder_rules.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>

namespace vpl {
namespace {

namespace fs = std::filesystem;

// The message of the refusal, "" when there was none.
std::string refusal(const FolderUse& target, const std::vector<std::string>& files, const std::vector<FolderUse>& apart) {
    try {
        checkFolderToWrite(target, files, "the scene s.gltf reads", apart);
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, target.where.file);
        return e.message();
    }
    return "";
}

TEST(FolderRules, AFolderHoldingAFileTheCommandReadsIsRefused) {
    const fs::path dir = vpltest::freshTempDir("rules");
    fs::create_directories(dir / "scan" / "renders");
    std::ofstream(dir / "scan" / "frame_0000.png") << "texture";
    const std::vector<std::string> files = {(dir / "scan" / "s.gltf").string(), (dir / "scan" / "frame_0000.png").string()};
    const FolderUse goldens{(dir / "scan" / "." ).string(), SourceLoc{"--check-against"}, "goldens folder"};
    const std::string m = refusal(goldens, files, {});
    EXPECT_EQ(m, "goldens folder " + (dir / "scan").string() +
                     " holds s.gltf, frame_0000.png, which the scene s.gltf reads; writing there could overwrite "
                     "them: give the goldens folder a folder of its own");
    // A folder of its own inside the scene's is not the scene's.
    EXPECT_EQ(refusal({(dir / "scan" / "renders").string(), SourceLoc{"--out"}, "output folder"}, files, {}), "");
}

TEST(FolderRules, TwoFoldersKeptApartAreNeitherTheSameNorNested) {
    const fs::path dir = vpltest::freshTempDir("rules");
    const FolderUse goldens{(dir / "goldens").string(), SourceLoc{"--check-against"}, "goldens folder"};
    const auto out = [&](const fs::path& p) { return FolderUse{p.string(), SourceLoc{"--out"}, "output folder"}; };
    EXPECT_EQ(refusal(out(dir / "goldens"), {}, {goldens}),
              "output folder " + (dir / "goldens").string() +
                  " is the goldens folder (--check-against): the two must be folders apart, neither inside the other");
    EXPECT_NE(refusal(out(dir / "goldens" / "run"), {}, {goldens}).find(" lies inside the goldens folder " +
                                                                      (dir / "goldens").string()),
              std::string::npos);
    EXPECT_NE(refusal(out(dir), {}, {goldens}).find(" contains the goldens folder"), std::string::npos);
    // Spelled otherwise, still the same folder; a sibling is apart.
    EXPECT_NE(refusal(out(dir / "x" / ".." / "goldens" / ""), {}, {goldens}).find(" is the goldens folder"),
              std::string::npos);
    EXPECT_EQ(refusal(out(dir / "goldens2"), {}, {goldens}), "");
}

}  // namespace
}  // namespace vpl
