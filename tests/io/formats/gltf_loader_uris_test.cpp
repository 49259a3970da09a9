// Which files URIs may reach (io/formats/uri_policy.h): vplpool renders collections it
// did not make, so a URI must not read files outside the scene's folder.
#include "gltf_test_files.h"
#include "test_util.h"

#include <gtest/gtest.h>

using namespace gltftest;

namespace {

// A triangle whose buffer is `uri`, its bytes written to `binPath` (when given);
// the .gltf sits in dir/scene/.
fs::path triangleWithBufferUri(const fs::path& dir, const std::string& uri, const fs::path& binPath) {
    Mini m = Mini::triangle();
    m.finishBuffer(uri);
    fs::create_directories(dir / "scene");
    if (!binPath.empty()) {
        fs::create_directories(binPath.parent_path());
        writeBytes(binPath, m.bin);
    }
    writeText(dir / "scene" / "s.gltf", m.doc.dump(1));
    return dir / "scene" / "s.gltf";
}

}  // namespace

TEST(GltfLoaderUris, UrisLeadingOutsideTheScenesFolderAreRefusedWithoutTellingWhatIsThere) {
    const auto tmp = vpltest::freshTempDir("gltf");
    // The file outside exists and has the right size: only the policy stands in the way.
    const fs::path outside = tmp / "secret.bin";
    for (const std::string& uri : std::vector<std::string>{"../secret.bin", "%2E%2E/secret.bin", "sub/../../secret.bin", (tmp / "secret.bin").string(),
                                  "file://" + (tmp / "secret.bin").string(), "https://example.com/secret.bin"}) {
        const auto path = triangleWithBufferUri(tmp, uri, outside);
        auto err = errorOf([&] { vpl::loadGltfFile(path.string()); });
        ASSERT_TRUE(err) << uri;
        EXPECT_EQ(err->where().jsonPath, "buffers[0].uri") << uri;
        const std::string msg = err->what();
        EXPECT_NE(msg.find("'" + uri + "'"), std::string::npos) << msg;
        // Nothing about the file: neither its size nor whether it exists.
        EXPECT_EQ(msg.find(std::to_string(fs::file_size(outside))), std::string::npos) << msg;
        EXPECT_EQ(msg.find("not found"), std::string::npos) << msg;
    }
    // A symbolic link inside the folder that leads out is followed, and refused.
    const auto linked = triangleWithBufferUri(tmp, "link.bin", outside);
    fs::create_symlink(outside, tmp / "scene" / "link.bin");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(linked.string()), "buffers[0].uri", "leads outside");
    // Images alike.
    Mini m = Mini::triangle();
    m.doc["images"] = {{{"uri", "../secret.png"}}};
    writeText(tmp / "secret.png", "not an image");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(m.writeGltf(tmp / "scene", "img").string()), "images[0].uri", "leads outside");
    // A NUL decoded from %00 would end the path where the C library stops reading it.
    const auto nul = triangleWithBufferUri(tmp, "s.bin%00../../secret.bin", {});
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(nul.string()), "buffers[0].uri", "control character");
}

TEST(GltfLoaderUris, SubfoldersAndAllowedFoldersLoadAndEveryFileReadIsListed) {
    const auto tmp = vpltest::freshTempDir("gltf");
    const auto sub = triangleWithBufferUri(tmp, "data/tri%20angle.bin", tmp / "scene" / "data" / "tri angle.bin");
    const vpl::Scene s = vpl::loadGltfFile(sub.string());
    EXPECT_EQ(s.triangleCount(), 1u);
    ASSERT_EQ(s.sourceFiles.size(), 2u);
    EXPECT_EQ(s.sourceFiles[0], fs::canonical(sub).string());
    EXPECT_EQ(s.sourceFiles[1], fs::canonical(tmp / "scene" / "data" / "tri angle.bin").string());
    // A folder the user allows (--allow-folder) may be reached, with its subfolders.
    const auto shared = triangleWithBufferUri(tmp, "../shared/x/tri.bin", tmp / "shared" / "x" / "tri.bin");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(shared.string()), "buffers[0].uri", "--allow-folder");
    const vpl::Scene allowed = vpl::loadGltfFile(shared.string(), vpl::UriPolicy{{(tmp / "shared").string()}});
    EXPECT_EQ(allowed.triangleCount(), 1u);
    ASSERT_EQ(allowed.sourceFiles.size(), 2u);
    EXPECT_EQ(allowed.sourceFiles[1], fs::canonical(tmp / "shared" / "x" / "tri.bin").string());
    // A folder whose name merely starts like the allowed one is another folder.
    const auto lookalike = triangleWithBufferUri(tmp, "../shared2/tri.bin", tmp / "shared2" / "tri.bin");
    EXPECT_INPUT_ERROR(vpl::loadGltfFile(lookalike.string(), vpl::UriPolicy{{(tmp / "shared").string()}}),
                       "buffers[0].uri", "leads outside");
    // Data URIs are inside the scene file; a GLB's BIN chunk too: nothing else is read.
    const vpl::Scene glb = vpl::loadGlbFromMemory(Mini::triangle().glb(), "mem.glb");
    EXPECT_TRUE(glb.sourceFiles.empty());
}
