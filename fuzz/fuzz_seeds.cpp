// Seed corpus for gltf_fuzzer, made at run time (no third-party data is kept
// in the repository). Writes into OUT_DIR:
//   - the project's generated scenes (Draco GLB, as `vplpool generate` writes them),
//   - a small plain GLB (float accessors, uint32 indices) with a spot light and a camera,
//   - each FILE (.glb or .gltf) of at most --max-bytes; a .gltf gets its external
//     buffers and images embedded as base64 data URIs, since the fuzzer loads from memory.
// Usage: fuzz_seeds OUT_DIR [--max-bytes N] [FILE...]
#include "io/glb_writer.h"
#include "io/scene_gen.h"
#include "pipeline/procedural.h"

#include <nlohmann/json.hpp>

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

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: fuzz_seeds OUT_DIR [--max-bytes N] [FILE...]\n");
        return 2;
    }
    const fs::path out = argv[1];
    fs::create_directories(out);
    std::size_t maxBytes = 256 * 1024;
    int written = 0;
    for (const auto& name : vpl::generatedSceneNames()) {
        auto glb = vpl::generateSceneGlb(name);
        writeBytes(out / ("generated_" + name + ".glb"), glb.data(), glb.size());
        ++written;
    }
    auto plain = plainGlb();
    writeBytes(out / "plain_box.glb", plain.data(), plain.size());
    ++written;
    for (int i = 2; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--max-bytes" && i + 1 < argc) {
            maxBytes = std::strtoull(argv[++i], nullptr, 10);
            continue;
        }
        fs::path file = arg;
        std::string ext = file.extension().string();
        if (ext == ".glb") {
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
