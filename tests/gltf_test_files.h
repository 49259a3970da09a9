#pragma once
// Files for the glTF loader's tests, built in code: a PNG by hand, a GLB split
// into its chunks and put back together, a tiny glTF of one mesh (Mini), the
// project's own scenes as GLB bytes, and the check that a load fails with an
// InputError at a JSON path (EXPECT_INPUT_ERROR). Used by
// tests/io/formats/gltf_loader*_test.cpp.
#include "io/formats/glb_writer.h"
#include "io/formats/gltf_loader.h"
#include "io/formats/scene_gen.h"
#include "pipeline/error.h"
#include "pipeline/procedural.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gltftest {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr float kPi = 3.14159265358979f;

inline std::vector<std::uint8_t> readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

inline void writeBytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

inline void writeText(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// A PNG written by hand (one stored deflate block), so tests can make bit
// depths and channel counts that no encoder at hand writes: 16-bit grey here.
inline std::vector<std::uint8_t> pngGrey16(int w, int h, const std::vector<std::uint16_t>& pixels) {
    auto crc32 = [](const std::uint8_t* d, std::size_t n) {
        std::uint32_t c = 0xFFFFFFFFu;
        for (std::size_t i = 0; i < n; ++i) {
            c ^= d[i];
            for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
        }
        return ~c;
    };
    auto be32 = [](std::vector<std::uint8_t>& b, std::uint32_t v) {
        for (int i = 3; i >= 0; --i) b.push_back(std::uint8_t(v >> (8 * i)));
    };
    std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    auto chunk = [&](const char* type, const std::vector<std::uint8_t>& data) {
        be32(out, std::uint32_t(data.size()));
        std::vector<std::uint8_t> body(type, type + 4);
        body.insert(body.end(), data.begin(), data.end());
        out.insert(out.end(), body.begin(), body.end());
        be32(out, crc32(body.data(), body.size()));
    };
    std::vector<std::uint8_t> ihdr;
    be32(ihdr, std::uint32_t(w));
    be32(ihdr, std::uint32_t(h));
    ihdr.insert(ihdr.end(), {16, 0, 0, 0, 0});  // 16-bit, greyscale
    chunk("IHDR", ihdr);
    std::vector<std::uint8_t> raw;
    for (int y = 0; y < h; ++y) {
        raw.push_back(0);  // filter: none
        for (int x = 0; x < w; ++x) {
            std::uint16_t v = pixels[std::size_t(y * w + x)];
            raw.push_back(std::uint8_t(v >> 8));
            raw.push_back(std::uint8_t(v));
        }
    }
    std::vector<std::uint8_t> z = {0x78, 0x01, 0x01, std::uint8_t(raw.size()), std::uint8_t(raw.size() >> 8),
                                   std::uint8_t(~raw.size()), std::uint8_t(~raw.size() >> 8)};
    z.insert(z.end(), raw.begin(), raw.end());
    std::uint32_t a = 1, b = 0;
    for (std::uint8_t c : raw) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    be32(z, b << 16 | a);
    chunk("IDAT", z);
    chunk("IEND", {});
    return out;
}

inline std::uint32_t u32(const std::uint8_t* p) { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
inline void putU32(std::vector<std::uint8_t>& b, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t(v >> (8 * i)));
}

// A GLB whose JSON chunk is `text` verbatim, with the given BIN payload.
inline std::vector<std::uint8_t> glbWithJsonText(std::string text, const std::vector<std::uint8_t>& bin) {
    while (text.size() % 4) text += ' ';
    std::vector<std::uint8_t> out;
    putU32(out, 0x46546C67);
    putU32(out, 2);
    putU32(out, std::uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
    putU32(out, std::uint32_t(text.size()));
    putU32(out, 0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    if (!bin.empty()) {
        putU32(out, std::uint32_t(bin.size()));
        putU32(out, 0x004E4942);
        out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
}

// A GLB split into its JSON and BIN chunk, and put back together.
struct Glb {
    Json json;
    std::vector<std::uint8_t> bin;

    static Glb parse(const std::vector<std::uint8_t>& b) {
        Glb g;
        std::uint32_t jsonLen = u32(&b[12]);
        g.json = Json::parse(b.begin() + 20, b.begin() + 20 + jsonLen);
        std::size_t off = 20 + jsonLen;
        if (off + 8 <= b.size()) g.bin.assign(b.begin() + std::ptrdiff_t(off + 8), b.begin() + std::ptrdiff_t(off + 8 + u32(&b[off])));
        return g;
    }
    std::vector<std::uint8_t> bytes() const {
        std::vector<std::uint8_t> b = bin;
        while (b.size() % 4) b.push_back(0);
        return glbWithJsonText(json.dump(), b);
    }
};

// A tiny glTF built in code: one mesh of triangles in buffer 0.
struct Mini {
    Json doc;
    std::vector<std::uint8_t> bin;

    Mini() {
        doc = {{"asset", {{"version", "2.0"}}},
               {"scenes", {{{"nodes", {0}}}}},
               {"scene", 0},
               {"nodes", {{{"mesh", 0}}}},
               {"buffers", Json::array()},
               {"bufferViews", Json::array()},
               {"accessors", Json::array()},
               {"meshes", Json::array()}};
    }
    int addView(const void* data, std::size_t size) {
        while (bin.size() % 4) bin.push_back(0);
        std::size_t offset = bin.size();
        bin.insert(bin.end(), static_cast<const std::uint8_t*>(data), static_cast<const std::uint8_t*>(data) + size);
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
        return int(doc["bufferViews"].size() - 1);
    }
    int addAccessor(const void* data, std::size_t size, int componentType, std::size_t count, const char* type) {
        int view = addView(data, size);
        doc["accessors"].push_back({{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}});
        return int(doc["accessors"].size() - 1);
    }
    int addPositions(const std::vector<glm::vec3>& p) {
        return addAccessor(p.data(), p.size() * 12, 5126, p.size(), "VEC3");
    }
    int addIndices(const std::vector<std::uint16_t>& i) {
        return addAccessor(i.data(), i.size() * 2, 5123, i.size(), "SCALAR");
    }
    Json& addPrimitive(Json attributes, int indices = -1, int mode = 4) {
        if (doc["meshes"].empty()) doc["meshes"].push_back({{"primitives", Json::array()}});
        Json prim = {{"attributes", attributes}, {"mode", mode}};
        if (indices >= 0) prim["indices"] = indices;
        doc["meshes"][0]["primitives"].push_back(prim);
        return doc["meshes"][0]["primitives"].back();
    }
    // One counter-clockwise triangle facing +Z.
    static Mini triangle() {
        Mini m;
        int pos = m.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
        int idx = m.addIndices({0, 1, 2});
        m.addPrimitive({{"POSITION", pos}}, idx);
        return m;
    }
    void finishBuffer(const std::string& uri) {
        while (bin.size() % 4) bin.push_back(0);
        doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
        if (!uri.empty()) doc["buffers"][0]["uri"] = uri;
    }
    // name.gltf + name.bin in dir.
    fs::path writeGltf(const fs::path& dir, const std::string& name = "scene") {
        finishBuffer(name + ".bin");
        writeBytes(dir / (name + ".bin"), bin);
        writeText(dir / (name + ".gltf"), doc.dump(1));
        return dir / (name + ".gltf");
    }
    std::vector<std::uint8_t> glb() {
        finishBuffer("");
        Glb g{doc, bin};
        return g.bytes();
    }
};

// Runs fn, expects an InputError, returns it (or fails the test).
inline std::optional<vpl::InputError> errorOf(const std::function<void()>& fn) {
    try {
        fn();
    } catch (const vpl::InputError& e) {
        return e;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
        return std::nullopt;
    }
    ADD_FAILURE() << "expected InputError, but loading succeeded";
    return std::nullopt;
}

#define EXPECT_INPUT_ERROR(expr, pathPrefix, messagePart)                                           \
    do {                                                                                            \
        auto err_ = errorOf([&] { (void)(expr); });                                                 \
        if (err_) {                                                                                 \
            EXPECT_EQ(err_->where().jsonPath.rfind(pathPrefix, 0), 0u)                              \
                << "jsonPath '" << err_->where().jsonPath << "' should start with '" << pathPrefix \
                << "'; message: " << err_->what();                                                  \
            EXPECT_NE(std::string(err_->what()).find(messagePart), std::string::npos)              \
                << "message lacks '" << messagePart << "': " << err_->what();                      \
            EXPECT_FALSE(err_->where().file.empty());                                               \
        }                                                                                           \
    } while (0)

// ---------------------------------------------------------------------------
// Broken files derived from the project's own scenes, so that every kind of
// defect is covered without the shared scenes: relic_room (a Draco GLB with
// eight meshes and a camera) and a plain GLB of a box (float accessors, uint32
// indices) with a light.

inline const std::vector<std::uint8_t>& relicRoom() {
    static const std::vector<std::uint8_t> bytes = vpl::generateSceneGlb("relic_room");
    return bytes;
}

inline const std::vector<std::uint8_t>& plainBox() {
    static const std::vector<std::uint8_t> bytes = [] {
        vpl::GlbScene s;
        s.meshes.push_back(vpl::GlbMesh{"box", vpl::makeBox(glm::vec3(-1.f), glm::vec3(1.f)), -1});
        vpl::GlbLight light;
        light.name = "Lamp";
        s.lights.push_back(light);
        vpl::GlbNode box, lamp;
        box.mesh = 0;
        lamp.light = 0;
        lamp.translation = glm::vec3(0.f, 3.f, 0.f);
        s.nodes = {box, lamp};
        vpl::GlbWriteOptions options;
        options.draco = false;
        return vpl::writeGlb(s, options);
    }();
    return bytes;
}


// Every primitive of a loaded scene is well formed: attribute counts, indices in range, unit normals and tangents.
inline void expectSaneScene(const vpl::Scene& s, const std::string& name) {
    EXPECT_FALSE(s.primitives.empty()) << name;
    EXPECT_FALSE(s.bounds.empty()) << name;
    for (const auto& p : s.primitives) {
        const std::size_t n = p.positions.size();
        ASSERT_EQ(p.normals.size(), n) << name << " " << p.name;
        ASSERT_TRUE(p.tangents.empty() || p.tangents.size() == n) << name << " " << p.name;
        ASSERT_TRUE(p.uv0.empty() || p.uv0.size() == n) << name << " " << p.name;
        ASSERT_EQ(p.indices.size() % 3, 0u) << name << " " << p.name;
        for (std::uint32_t i : p.indices) ASSERT_LT(i, n) << name << " " << p.name;
        for (std::size_t i = 0; i < n; ++i) {
            ASSERT_TRUE(std::isfinite(p.positions[i].x) && std::isfinite(p.positions[i].y) && std::isfinite(p.positions[i].z));
            ASSERT_NEAR(glm::length(p.normals[i]), 1.f, 1e-3f) << name << " " << p.name << " vertex " << i;
        }
        for (const auto& t : p.tangents) {
            ASSERT_NEAR(glm::length(glm::vec3(t)), 1.f, 1e-3f) << name;
            ASSERT_TRUE(t.w == 1.f || t.w == -1.f) << name;
        }
    }
}

}  // namespace gltftest
