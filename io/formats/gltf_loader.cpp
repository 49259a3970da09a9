// glTF 2.0 loader: the entry points of io/formats/gltf_loader.h, and describeScene. Three passes:
//  1. The container (GLB header and chunks, io/formats/gltf/glb.cpp) and the JSON
//     (io/formats/gltf/json_check.cpp) are checked by hand, and every index, byte
//     range, count and required extension is checked against the real sizes
//     of the data, before tinygltf allocates anything or follows an index
//     (tinygltf 2.7 indexes arrays unchecked in places).
//  2. tinygltf parses the checked JSON, loads the buffers and decodes the images
//     that materials use (through our callback, straight to RGBA8: io/formats/image_decode.h).
//  3. The tinygltf model becomes a vpl::Scene (io/formats/gltf/scene_builder.cpp):
//     accessors are read with their types and values checked
//     (io/formats/gltf/accessors.cpp), Draco primitives are decoded (io/formats/gltf/draco.cpp),
//     geometry is baked into world space at the rest pose.
// tinygltf and stb_image are compiled in io/formats/third_party.cpp.
#include "io/formats/gltf_loader.h"

#include "io/formats/file_sniff.h"
#include "io/formats/gltf/internal.h"
#include "io/formats/image_decode.h"
#include "io/sys/regular_file.h"

#include "pipeline/geometry.h"
#include "pipeline/keyframes.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace vpl {

using namespace gltf;

namespace {

namespace fs = std::filesystem;

// OpenGL's MAX_TEXTURE_SIZE on llvmpipe is 16384.
constexpr std::uint64_t kMaxImageSide = 16384;
constexpr const char* kNotGltf = "not a glTF file (.gltf JSON or .glb)";

// ---------------------------------------------------------------------------
// Pass 2: tinygltf, with images decoded straight to RGBA8 (io/formats/image_decode.h).

struct ImageDecodeContext {
    const std::vector<char>* needed = nullptr;
    std::string errorPath, errorMessage;
};

bool loadMaterialImage(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                       const unsigned char* bytes, int size, void* user) {
    auto* ctx = static_cast<ImageDecodeContext*>(user);
    std::size_t i = std::size_t(index);
    if (index < 0 || i >= ctx->needed->size() || !(*ctx->needed)[i]) {
        image->width = image->height = 0;  // not used by any material slot we draw
        return true;
    }
    std::string label = image->name.empty() ? (image->uri.empty() ? "embedded image" : image->uri) : image->name;
    auto reject = [&](const std::string& why) {
        ctx->errorPath = "images[" + std::to_string(index) + "]";
        ctx->errorMessage = "cannot decode " + inQuotes(label) + ": " + why;
        if (err) *err += ctx->errorMessage;
        return false;
    };
    // The header's size first: stb_image reports an image past its own limits
    // as "unknown image type", and decoding allocates before it reads.
    const std::optional<ImageHeader> header = readImageHeader(bytes, size < 0 ? 0 : std::size_t(size));
    if (!header) return reject("no PNG or JPEG header found (PNG or JPEG expected)");
    if (header->width == 0 || header->height == 0 || header->width > kMaxImageSide || header->height > kMaxImageSide)
        return reject("the " + std::string(header->kind) + "'s " + std::to_string(header->width) + "x" +
                      std::to_string(header->height) + " is outside 1.." + std::to_string(kMaxImageSide) +
                      " pixels per side");
    ImageRgba8 pixels;
    const std::string error = decodeImageRgba8(bytes, std::size_t(size), *header, pixels);
    if (!error.empty()) return reject(error);
    image->image = std::move(pixels.rgba);
    const int w = pixels.width, h = pixels.height;
    image->width = w;
    image->height = h;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    return true;
}

// tinygltf reads external buffers and images through this: only regular files (on the
// opened descriptor: a FIFO put in place of a checked file cannot block the load), and no
// more than the 4 GiB a glTF's byte lengths can describe.
bool readWholeRegularFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
    RegularFileRead r = readRegularFile(path, std::numeric_limits<std::uint32_t>::max());
    if (!r.ok()) {
        if (err) *err += "file '" + path + "' " + r.why + "\n";
        return false;
    }
    out->assign(r.bytes.begin(), r.bytes.end());
    return true;
}

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (auto& ch : s)
        if (ch == '\n') ch = ';';
    return s;
}

Scene loadContainer(const std::vector<std::uint8_t>& bytes, Container c) {
    Json doc = parseJson(c);
    Prepared prep = checkJson(c, doc);

    tinygltf::TinyGLTF loader;
    ImageDecodeContext imageCtx;
    imageCtx.needed = &prep.imageNeeded;
    loader.SetImageLoader(&loadMaterialImage, &imageCtx);
    loader.SetFsCallbacks(
        tinygltf::FsCallbacks{&tinygltf::FileExists, &tinygltf::ExpandFilePath, &readWholeRegularFile, &tinygltf::WriteWholeFile, nullptr});
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    const bool hasFallback = std::find(prep.fallbackBuffers.begin(), prep.fallbackBuffers.end(), 1) != prep.fallbackBuffers.end();
    if (prep.hasDraco || hasFallback || c.jsonTrimmed) {
        std::string json = jsonForTinygltf(doc, prep);
        if (c.binary) {
            std::vector<std::uint8_t> glb = buildGlb(json, c);
            ok = loader.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), unsigned(glb.size()), c.baseDir);
        } else {
            ok = loader.LoadASCIIFromString(&model, &err, &warn, json.data(), unsigned(json.size()), c.baseDir);
        }
    } else if (c.binary) {
        ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), c.baseDir);
    } else {
        ok = loader.LoadASCIIFromString(&model, &err, &warn, c.json.data(), unsigned(c.json.size()), c.baseDir);
    }
    if (!imageCtx.errorMessage.empty()) fail(c.file, imageCtx.errorPath, imageCtx.errorMessage);
    if (!ok) fail(c.file, "", "glTF parser: " + trimmed(err.empty() ? "unknown error" : err));
    if (!warn.empty()) fail(c.file, "", "glTF parser: " + trimmed(warn));
    decodeMeshoptViews(c.file, prep, model);

    Scene scene;
    buildScene(c.file, prep, model, scene);
    scene.sourceFiles.insert(scene.sourceFiles.end(), prep.filesRead.begin(), prep.filesRead.end());
    return scene;
}

std::string baseDirOf(const std::string& path) {
    fs::path parent = fs::path(path).parent_path();
    return parent.string();
}

// .gltf JSON or GLB bytes, read as GLB when they start with its magic or
// `glb` says they must be one; `name` is used in messages, and external URIs
// resolve against its folder.
Scene loadBytes(const std::vector<std::uint8_t>& bytes, const std::string& name, bool glb, const UriPolicy& policy,
                std::vector<std::string> sceneFiles) {
    Container c;
    if (glb || (bytes.size() >= 4 && readU32(bytes.data()) == kGlbMagic)) {
        c = parseGlb(bytes, name);
    } else {
        c.file = name;
        c.json = std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        if (c.json.empty()) fail(name, "", "the file is empty");
        if (!looksLikeJsonObject(bytes)) fail(name, "", kNotGltf);
    }
    c.baseDir = baseDirOf(name);
    c.uriPolicy = &policy;
    Scene scene = loadContainer(bytes, c);
    sceneFiles.insert(sceneFiles.end(), scene.sourceFiles.begin(), scene.sourceFiles.end());
    scene.sourceFiles = std::move(sceneFiles);
    return scene;
}

}  // namespace

Scene loadGltfFile(const std::string& path, const UriPolicy& policy) {
    // GLB lengths are 32-bit, and tinygltf takes sizes as unsigned int.
    std::vector<std::uint8_t> bytes;
    const RegularFileRead file = readRegularFile(path, std::numeric_limits<std::uint32_t>::max(), &bytes);
    using Problem = RegularFileRead::Problem;
    if (file.problem == Problem::Missing) fail(path, "", "file not found");
    if (file.problem == Problem::NotRegular) fail(path, "", "not a regular file (it " + file.why + ")");
    if (file.problem == Problem::TooLarge) fail(path, "", "file is larger than 4 GiB");
    if (!file.ok()) fail(path, "", "cannot read the file: it " + file.why);

    std::error_code ec;
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    std::string canonical = fs::weakly_canonical(fs::absolute(path, ec), ec).string();
    if (ec) canonical = fs::absolute(path).lexically_normal().string();
    return loadBytes(bytes, path, ext == ".glb", policy, {canonical});  // a .glb without the magic fails there
}

Scene loadGlbFromMemory(const std::vector<std::uint8_t>& glb, const std::string& name, const UriPolicy& policy) {
    if (glb.size() > std::numeric_limits<std::uint32_t>::max()) fail(name, "", "GLB is larger than 4 GiB");
    return loadBytes(glb, name, true, policy, {});
}

Scene loadGltfFromMemory(const std::vector<std::uint8_t>& bytes, const std::string& name, const UriPolicy& policy) {
    if (bytes.size() > std::numeric_limits<std::uint32_t>::max()) fail(name, "", "input is larger than 4 GiB");
    return loadBytes(bytes, name, false, policy, {});
}

// ---------------------------------------------------------------------------
// describeScene

namespace {

std::string fmt(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", double(v));
    return buf;
}

std::string fmtList(std::initializer_list<float> values) {
    std::string s = "(";
    for (float v : values) {
        if (s.size() > 1) s += ", ";
        s += fmt(v);
    }
    s += ")";
    return s;
}
std::string fmt(const glm::vec3& v) { return fmtList({v.x, v.y, v.z}); }
std::string fmt(const glm::vec4& v) { return fmtList({v.x, v.y, v.z, v.w}); }
std::string degrees(float rad) { return fmt(rad * float(180.0 / kPi)) + "°"; }

std::string named(const std::string& name) { return name.empty() ? "(unnamed)" : inQuotes(name); }

}  // namespace

std::string describeScene(const Scene& scene) {
    std::ostringstream o;
    std::size_t vertices = 0;
    for (const auto& p : scene.primitives) vertices += p.positions.size();
    o << "file: " << scene.sourcePath << "\n";
    o << "nodes: " << scene.nodes.size() << " (" << scene.rootNodes.size() << " root(s) in the displayed scene)\n";
    std::size_t coloured = 0;
    for (const auto& p : scene.primitives) coloured += !p.colors.empty();
    o << "meshes: " << scene.meshCount << ", primitives drawn: " << scene.primitives.size()
      << ", triangles: " << scene.triangleCount() << ", vertices: " << vertices << "\n";
    if (coloured > 0) o << "vertex colours (COLOR_0): " << coloured << " of the primitives drawn\n";

    o << "materials: " << scene.materials.size() << "\n";
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        o << "  [" << i << "] " << named(m.name) << ": base colour " << fmt(m.baseColorFactor)
          << (m.baseColorTexture.valid() ? " x texture " + std::to_string(m.baseColorTexture.texture) : ", untextured");
        if (m.normalTexture.valid()) o << ", normal map " << m.normalTexture.texture;
        if (glm::length(m.emissiveFactor) > 0.f || m.emissiveTexture.valid())
            o << ", emissive " << fmt(m.emissiveFactor)
              << (m.emissiveTexture.valid() ? " x texture " + std::to_string(m.emissiveTexture.texture) : "");
        if (m.unlit) o << ", unlit";
        if (m.doubleSided) o << ", double-sided";
        if (m.alphaMode == AlphaMode::Mask) o << ", alpha mask " << fmt(m.alphaCutoff);
        if (m.alphaMode == AlphaMode::Blend) o << ", alpha blend";
        o << "\n";
    }

    o << "textures: " << scene.textures.size() << "\n";
    for (std::size_t i = 0; i < scene.textures.size(); ++i) {
        const Texture& t = scene.textures[i];
        o << "  [" << i << "] " << named(t.name) << ": " << t.width << "x" << t.height << " RGBA8\n";
    }

    o << "lights: " << scene.lights.size() << "\n";
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        const char* type = l.type == LightType::Spot ? "spot" : (l.type == LightType::Directional ? "directional" : "point");
        o << "  [" << i << "] " << named(l.name) << ": " << type << ", colour " << fmt(l.color) << ", "
          << fmt(l.intensity) << (l.type == LightType::Directional ? " lx" : " cd");
        if (l.type == LightType::Spot)
            o << ", cone inner " << degrees(l.innerConeRad) << " outer " << degrees(l.outerConeRad);
        if (l.range > 0.f) o << ", range " << fmt(l.range);
        if (l.node >= 0) {
            glm::mat4 w = worldFromNodeAtRest(scene, l.node);
            glm::vec3 dir = glm::vec3(w * glm::vec4(0, 0, -1, 0));
            if (glm::length(dir) > 0.f) dir = glm::normalize(dir);
            if (l.type != LightType::Directional) o << ", at " << fmt(glm::vec3(w[3]));
            if (l.type != LightType::Point) o << ", pointing " << fmt(dir);
        }
        o << "\n";
    }

    o << "cameras: " << scene.cameras.size() << "\n";
    for (std::size_t i = 0; i < scene.cameras.size(); ++i) {
        const Camera& c = scene.cameras[i];
        o << "  [" << i << "] " << named(c.name) << ": ";
        if (c.perspective) {
            o << "perspective, yfov " << degrees(c.yfovRad) << ", aspect "
              << (c.aspect > 0.f ? fmt(c.aspect) : std::string("from output")) << ", znear " << fmt(c.znear)
              << ", zfar " << (c.zfar > 0.f ? fmt(c.zfar) : std::string("infinite"));
        } else {
            o << "orthographic, xmag " << fmt(c.xmag) << ", ymag " << fmt(c.ymag) << ", znear " << fmt(c.znear)
              << ", zfar " << fmt(c.zfar);
        }
        if (c.node >= 0) {
            glm::mat4 w = worldFromNodeAtRest(scene, c.node);
            glm::vec3 dir = glm::vec3(w * glm::vec4(0, 0, -1, 0));
            if (glm::length(dir) > 0.f) dir = glm::normalize(dir);
            o << ", at " << fmt(glm::vec3(w[3])) << ", looking " << fmt(dir);
        }
        o << "\n";
    }

    o << "animations: " << scene.animations.size() << "\n";
    for (std::size_t i = 0; i < scene.animations.size(); ++i) {
        const Animation& a = scene.animations[i];
        o << "  [" << i << "] " << named(a.name) << ": " << a.channels.size() + a.morphChannels.size()
          << " channel(s)";
        if (!a.morphChannels.empty()) o << " (" << a.morphChannels.size() << " of morph weights)";
        o << ", " << fmt(a.durationSec) << " s\n";
    }
    if (!scene.skins.empty()) {
        std::size_t skinned = 0;
        for (const auto& p : scene.primitives) skinned += p.skin >= 0;
        o << "skins: " << scene.skins.size() << " (" << skinned << " primitive(s) skinned)\n";
    }
    std::size_t morphed = 0;
    for (const auto& p : scene.primitives) morphed += !p.morphTargets.empty();
    if (morphed > 0) o << "morph targets: " << morphed << " primitive(s)\n";

    auto list = [](const std::vector<std::string>& v) {
        std::string s;
        for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
        return s.empty() ? std::string("none") : s;
    };
    o << "extensions used: " << list(scene.extensionsUsed) << "\n";
    o << "extensions required: " << list(scene.extensionsRequired) << "\n";
    if (scene.bounds.empty()) {
        o << "bounds: empty\n";
    } else {
        o << "bounds (scene units): min " << fmt(scene.bounds.min) << ", max " << fmt(scene.bounds.max) << ", size "
          << fmt(scene.bounds.size()) << "\n";
    }
    o << "warnings: " << scene.warnings.size() << "\n";
    for (const auto& w : scene.warnings) o << "  - " << w << "\n";
    return o.str();
}

}  // namespace vpl

