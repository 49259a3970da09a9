// Seed corpora made at run time (no third-party data is kept in the
// repository). For gltf_fuzzer, writes into OUT_DIR:
//   - the project's generated scenes (Draco GLB, as `vplpool generate` writes them),
//   - a small plain GLB (float accessors, uint32 indices) with a spot light and a camera,
//   - each FILE (.glb or .gltf) of at most --max-bytes; a .gltf gets its external
//     buffers and images embedded as base64 data URIs, since the fuzzer loads from memory.
// With --vdb, for vdb_fuzzer (a build with OpenVDB): small .vdb files written
// with OpenVDB (each compression, half floats, io::Stream's format without grid
// offsets, an instanced grid, an affine and a frustum transform, a level set, a
// vector grid), the reader's repro cases (an active box too wide for 32-bit
// sizes, a voxel at the index range's edge, a cut file, the magic number then
// garbage), and each FILE (.vdb) of at most --max-bytes.
// Usage: fuzz_seeds [--vdb] OUT_DIR [--max-bytes N] [FILE...]
#include "io/formats/glb_writer.h"
#include "io/formats/scene_gen.h"
#include "pipeline/procedural.h"

#include <nlohmann/json.hpp>

#if VPLPOOL_FUZZ_HAVE_OPENVDB
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#endif

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::vector<std::uint8_t> readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const fs::path& p, const void* data, std::size_t size) {
    std::ofstream out(p, std::ios::binary);
    out.write(static_cast<const char*>(data), std::streamsize(size));
}

std::string base64(const std::vector<std::uint8_t>& b) {
    static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < b.size(); i += 3) {
        std::uint32_t v = std::uint32_t(b[i]) << 16;
        if (i + 1 < b.size()) v |= std::uint32_t(b[i + 1]) << 8;
        if (i + 2 < b.size()) v |= b[i + 2];
        out += abc[v >> 18 & 63];
        out += abc[v >> 12 & 63];
        out += i + 1 < b.size() ? abc[v >> 6 & 63] : '=';
        out += i + 2 < b.size() ? abc[v & 63] : '=';
    }
    return out;
}

// A .gltf with every external URI replaced by a data URI; "" when a file it names is missing.
std::string embedded(const fs::path& gltf) {
    std::ifstream in(gltf);
    Json doc = Json::parse(in, nullptr, false);
    if (doc.is_discarded()) return {};
    for (const char* array : {"buffers", "images"}) {
        if (!doc.contains(array)) continue;
        for (Json& item : doc[array]) {
            if (!item.contains("uri") || !item["uri"].is_string()) continue;
            std::string uri = item["uri"];
            if (uri.rfind("data:", 0) == 0) continue;
            fs::path file = gltf.parent_path() / uri;
            if (!fs::is_regular_file(file)) return {};
            std::string ext = file.extension().string();
            std::string mime = std::string(array) == "buffers" ? "application/octet-stream"
                               : (ext == ".jpg" || ext == ".jpeg") ? "image/jpeg"
                                                                   : "image/png";
            item["uri"] = "data:" + mime + ";base64," + base64(readBytes(file));
        }
    }
    return doc.dump();
}

// A lit box written without Draco, so the plain accessor path has a seed too.
std::vector<std::uint8_t> plainGlb() {
    vpl::GlbScene s;
    s.materials.push_back(vpl::GlbMaterial{"white", glm::vec4(0.8f, 0.8f, 0.8f, 1.f)});
    s.meshes.push_back(vpl::GlbMesh{"box", vpl::makeBox(glm::vec3(-1.f), glm::vec3(1.f)), 0});
    vpl::GlbLight spot;
    spot.name = "Spot";
    spot.type = vpl::LightType::Spot;
    spot.innerConeRad = 0.2f;
    s.lights.push_back(spot);
    s.cameras.push_back(vpl::GlbCamera{"Camera"});
    vpl::GlbNode box, light, camera;
    box.mesh = 0;
    box.children = {1};
    light.light = 0;
    light.translation = glm::vec3(0.f, 3.f, 0.f);
    camera.camera = 0;
    camera.translation = glm::vec3(0.f, 0.f, 4.f);
    s.nodes = {box, light, camera};
    vpl::GlbWriteOptions options;
    options.draco = false;
    return vpl::writeGlb(s, options);
}

#if VPLPOOL_FUZZ_HAVE_OPENVDB
openvdb::FloatGrid::Ptr fog(const std::string& name) {
    auto g = openvdb::FloatGrid::create(0.f);
    g->setName(name);
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    return g;
}

// An 8^3 block of active tiles and a few hundred single voxels of varying
// density beside it: both ways fog grids store values.
openvdb::FloatGrid::Ptr tilesAndVoxels(const std::string& name) {
    auto g = fog(name);
    g->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(7)), 0.5f, true);
    for (int i = 0; i < 300; ++i)
        g->tree().setValueOn(openvdb::Coord(9 + i % 7, (5 * i) % 23, i % 11), 0.1f * float(i % 9));
    return g;
}

void writeVdb(const fs::path& file, const openvdb::GridPtrVec& grids, std::uint32_t compression) {
    openvdb::io::File f(file.string());
    f.setCompression(compression);
    f.write(grids);
}

int writeVdbSeeds(const fs::path& out) {
    openvdb::initialize();
    const std::uint32_t blosc = openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK;
    int written = 0;
    auto seed = [&](const std::string& name, const openvdb::GridPtrVec& grids, std::uint32_t compression) {
        writeVdb(out / name, grids, compression);
        ++written;
    };
    seed("blosc.vdb", {tilesAndVoxels("density")}, blosc);
    seed("zip.vdb", {tilesAndVoxels("density")}, openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
    // Inactive values left out, the rest stored as they are (COMPRESS_NONE would store each
    // internal node's 32^3 table whole: 170 kB, a slower seed for the same code).
    seed("mask_only.vdb", {tilesAndVoxels("density")}, openvdb::io::COMPRESS_ACTIVE_MASK);
    auto half = tilesAndVoxels("density");
    half->setSaveFloatAsHalf(true);
    seed("half.vdb", {half}, blosc);
    seed("two_grids.vdb", {tilesAndVoxels("temperature"), tilesAndVoxels("density")}, blosc);
    // A grid sharing another's tree is written as an instance: metadata and transform only.
    auto shared = tilesAndVoxels("smoke");
    auto instance = shared->copyGrid();
    instance->setName("density");
    seed("instance.vdb", {shared, instance}, blosc);
    auto rotated = tilesAndVoxels("density");
    auto affine = openvdb::math::Transform::createLinearTransform(0.1);
    affine->postRotate(0.5, openvdb::math::Y_AXIS);
    rotated->setTransform(affine);
    seed("affine.vdb", {rotated}, blosc);
    auto frustum = tilesAndVoxels("density");
    frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(16)), 0.5, 2.0, 0.1));
    seed("frustum.vdb", {frustum}, blosc);
    auto levelSet = tilesAndVoxels("density");
    levelSet->setGridClass(openvdb::GRID_LEVEL_SET);
    seed("level_set.vdb", {levelSet}, blosc);
    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("density");
    vec->tree().setValueOn(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1.f));
    seed("vector.vdb", {vec}, blosc);
    {
        // io::Stream's format: no grid offsets, grids read in order.
        std::ofstream stream(out / "stream.vdb", std::ios::binary);
        openvdb::io::Stream(stream).write({tilesAndVoxels("density")});
        ++written;
    }
    // The reader's repro cases (tests/io/formats/vdb_loader_test.cpp).
    auto wide = fog("density");
    wide->tree().setValueOn(openvdb::Coord(-1073741823), 1.f);
    wide->tree().setValueOn(openvdb::Coord(1073741822), 1.f);
    seed("repro_wide_box.vdb", {wide}, blosc);
    auto edge = fog("density");
    edge->tree().setValueOn(openvdb::Coord(INT_MAX, 0, 0), 1.f);
    seed("repro_index_edge.vdb", {edge}, blosc);
    const std::vector<std::uint8_t> whole = readBytes(out / "two_grids.vdb");
    writeBytes(out / "repro_cut.vdb", whole.data(), whole.size() * 3 / 4);
    ++written;
    std::string garbage("\x20\x42\x44\x56\0\0\0\0", 8);
    for (int i = 0; i < 256; ++i) garbage += char((i * 167 + 13) & 0xff);
    writeBytes(out / "repro_magic_garbage.vdb", garbage.data(), garbage.size());
    ++written;
    return written;
}
#endif

}  // namespace

int main(int argc, char** argv) {
    const bool vdb = argc > 1 && std::string(argv[1]) == "--vdb";
    if (vdb) {
        --argc;
        ++argv;
    }
    if (argc < 2) {
        std::fprintf(stderr, "usage: fuzz_seeds [--vdb] OUT_DIR [--max-bytes N] [FILE...]\n");
        return 2;
    }
    const fs::path out = argv[1];
    fs::create_directories(out);
    std::size_t maxBytes = 256 * 1024;
    int written = 0;
    if (vdb) {
#if VPLPOOL_FUZZ_HAVE_OPENVDB
        written = writeVdbSeeds(out);
#else
        std::fprintf(stderr, "fuzz_seeds: --vdb needs a build with OpenVDB\n");
        return 2;
#endif
    } else {
        for (const auto& name : vpl::generatedSceneNames()) {
            auto glb = vpl::generateSceneGlb(name);
            writeBytes(out / ("generated_" + name + ".glb"), glb.data(), glb.size());
            ++written;
        }
        auto plain = plainGlb();
        writeBytes(out / "plain_box.glb", plain.data(), plain.size());
        ++written;
    }
    for (int i = 2; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--max-bytes" && i + 1 < argc) {
            maxBytes = std::strtoull(argv[++i], nullptr, 10);
            continue;
        }
        fs::path file = arg;
        std::string ext = file.extension().string();
        if (vdb != (ext == ".vdb")) continue;
        if (ext == ".glb" || ext == ".vdb") {
            if (fs::file_size(file) > maxBytes) continue;
            auto b = readBytes(file);
            writeBytes(out / file.filename(), b.data(), b.size());
            ++written;
        } else if (ext == ".gltf") {
            std::string text = embedded(file);
            if (text.empty() || text.size() > maxBytes) continue;
            writeBytes(out / file.filename(), text.data(), text.size());
            ++written;
        }
    }
    std::printf("fuzz_seeds: %d seeds in %s\n", written, out.c_str());
    return 0;
}
