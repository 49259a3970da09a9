// EXT_meshopt_compression (io/formats/gltf/meshopt.cpp), on GLB files the test
// writes with meshoptimizer's own encoder, as gltfpack -c writes them: the
// compressed bytes in buffer 0, the views' declared ranges in a fallback buffer
// with no data. Positions and indices decode exactly, octahedral normals to
// their 8-bit precision; bad streams and settings are refused at their paths.
// A build without meshoptimizer refuses the required extension, naming the package.
#include "gltf_test_files.h"
#include "io/formats/gltf_loader.h"

#include <gtest/gtest.h>

#if VPLPOOL_TEST_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

using namespace gltftest;

namespace {

const std::vector<glm::vec3> kPositions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5f}};
const std::vector<std::uint16_t> kIndices = {0, 1, 2, 0, 2, 3};

// The quad as gltfpack -c lays it out: views 0 (positions), 1 (normals, octahedral
// bytes) and 2 (indices) declare ranges of the fallback buffer 1 and decode from
// compressed bytes in buffer 0 (`compressed[i]`, at `offsets[i]`).
struct Compressed {
    Json doc;
    std::vector<std::uint8_t> bin;
    std::vector<std::size_t> offsets, sizes;

    std::vector<std::uint8_t> glb() const {
        Json d = doc;
        std::vector<std::uint8_t> b = bin;
        while (b.size() % 4) b.push_back(0);
        d["buffers"] = {{{"byteLength", b.size()}},
                        {{"byteLength", 128}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}};
        return Glb{d, b}.bytes();
    }
};

#if VPLPOOL_TEST_HAVE_MESHOPT
Compressed compressedQuad() {
    Compressed c;
    const auto add = [&](const std::vector<unsigned char>& bytes) {
        while (c.bin.size() % 4) c.bin.push_back(0);
        c.offsets.push_back(c.bin.size());
        c.sizes.push_back(bytes.size());
        c.bin.insert(c.bin.end(), bytes.begin(), bytes.end());
    };
    std::vector<unsigned char> out(meshopt_encodeVertexBufferBound(4, 12));
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), kPositions.data(), 4, 12));
    add(out);
    std::vector<float> normals(4 * 4);
    for (int v = 0; v < 4; ++v) normals[std::size_t(v) * 4 + 2] = 1.f;  // +z, w unused
    std::vector<std::int8_t> oct(16);
    meshopt_encodeFilterOct(oct.data(), 4, 4, 8, normals.data());
    out.assign(meshopt_encodeVertexBufferBound(4, 4), 0);
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), oct.data(), 4, 4));
    add(out);
    const std::vector<unsigned int> idx(kIndices.begin(), kIndices.end());
    out.assign(meshopt_encodeIndexBufferBound(6, 4), 0);
    out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), idx.data(), 6));
    add(out);
    const auto ext = [&](std::size_t i, std::size_t stride, std::size_t count, const char* mode, const char* filter) {
        Json e = {{"buffer", 0}, {"byteOffset", c.offsets[i]}, {"byteLength", c.sizes[i]},
                  {"byteStride", stride}, {"count", count}, {"mode", mode}};
        if (filter) e["filter"] = filter;
        return Json{{"EXT_meshopt_compression", e}};
    };
    c.doc = {{"asset", {{"version", "2.0"}}},
             {"extensionsUsed", {"EXT_meshopt_compression", "KHR_mesh_quantization"}},
             {"extensionsRequired", {"EXT_meshopt_compression", "KHR_mesh_quantization"}},
             {"scenes", {{{"nodes", {0}}}}},
             {"scene", 0},
             {"nodes", {{{"mesh", 0}}}},
             {"bufferViews",
              {{{"buffer", 1}, {"byteOffset", 0}, {"byteLength", 48}, {"byteStride", 12}, {"extensions", ext(0, 12, 4, "ATTRIBUTES", nullptr)}},
               {{"buffer", 1}, {"byteOffset", 48}, {"byteLength", 16}, {"byteStride", 4}, {"extensions", ext(1, 4, 4, "ATTRIBUTES", "OCTAHEDRAL")}},
               {{"buffer", 1}, {"byteOffset", 64}, {"byteLength", 12}, {"extensions", ext(2, 2, 6, "TRIANGLES", nullptr)}}}},
             {"accessors",
              {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
               {{"bufferView", 1}, {"componentType", 5120}, {"normalized", true}, {"count", 4}, {"type", "VEC3"}},
               {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
             {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}}}}}}}};
    return c;
}
#endif

}  // namespace

#if VPLPOOL_TEST_HAVE_MESHOPT

TEST(GltfMeshopt, CompressedViewsDecodeToTheMeshTheEncoderWasGiven) {
    const Compressed c = compressedQuad();
    const vpl::Scene s = vpl::loadGlbFromMemory(c.glb(), "meshopt.glb");
    for (const auto& w : s.warnings) EXPECT_EQ(w.find("meshopt"), std::string::npos) << w;
    ASSERT_EQ(s.primitives.size(), 1u);
    const vpl::Primitive& p = s.primitives[0];
    EXPECT_EQ(p.positions, kPositions) << "the vertex codec is lossless";
    EXPECT_EQ(p.indices, std::vector<std::uint32_t>(kIndices.begin(), kIndices.end()));
    for (const auto& n : p.normals) EXPECT_LT(glm::length(n - glm::vec3(0, 0, 1)), 1e-2f) << "octahedral, 8 bits";
}

TEST(GltfMeshopt, BadStreamsAndSettingsAreRefusedAtTheirPaths) {
    Compressed corrupt = compressedQuad();
    corrupt.bin[corrupt.offsets[0]] ^= 0xff;  // the vertex stream's header byte
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(corrupt.glb(), "m.glb"),
                       "bufferViews[0].extensions.EXT_meshopt_compression", "do not decode");
    Compressed mode = compressedQuad();
    mode.doc["bufferViews"][2]["extensions"]["EXT_meshopt_compression"]["mode"] = "STRIPS";
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(mode.glb(), "m.glb"),
                       "bufferViews[2].extensions.EXT_meshopt_compression.mode", "unknown mode 'STRIPS'");
    Compressed count = compressedQuad();
    count.doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = 3;
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(count.glb(), "m.glb"), "bufferViews[0].extensions.EXT_meshopt_compression",
                       "count 3 x byteStride 12 must equal the bufferView's byteLength 48");
    Compressed filter = compressedQuad();
    filter.doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["filter"] = "QUATERNION";
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(filter.glb(), "m.glb"),
                       "bufferViews[0].extensions.EXT_meshopt_compression.byteStride", "QUATERNION needs a byteStride of 8");
    Compressed plain = compressedQuad();
    plain.doc["bufferViews"][1].erase("extensions");
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(plain.glb(), "m.glb"), "bufferViews[1]",
                       "fallback buffer that holds no data");
    Compressed past = compressedQuad();
    past.doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] = 100000;
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(past.glb(), "m.glb"), "bufferViews[0].extensions.EXT_meshopt_compression",
                       "is not within buffers[0].byteLength");
}

#else

TEST(GltfMeshopt, WithoutTheDecoderTheRequiredExtensionIsRefusedNamingThePackage) {
    Compressed c;
    c.doc = {{"asset", {{"version", "2.0"}}}, {"extensionsRequired", {"EXT_meshopt_compression"}}};
    c.bin.assign(4, 0);
    EXPECT_INPUT_ERROR(vpl::loadGlbFromMemory(c.glb(), "m.glb"), "extensionsRequired[0]",
                       "this build has no decoder for it (Debian: libmeshoptimizer-dev)");
}

#endif
