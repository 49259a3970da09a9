// glTF 2.0 loader: three passes.
//  1. The container (GLB header and chunks) and the JSON are checked by hand,
//     and every index, byte range, count and required extension is checked
//     against the real sizes of the data, before tinygltf allocates anything or
//     follows an index (tinygltf 2.7 indexes arrays unchecked in places).
//  2. tinygltf parses the checked JSON, loads the buffers and decodes the images
//     that materials use (through our callback, straight to RGBA8: io/image_decode.h).
//  3. The tinygltf model becomes a vpl::Scene: accessors are read with their
//     types and values checked, Draco primitives are decoded here, geometry is
//     baked into world space at the rest pose.
#include "io/gltf_loader.h"
#include "io/file_sniff.h"
#include "io/image_decode.h"

#include "io/uri_policy.h"

#include "pipeline/error.h"
#include "pipeline/geometry.h"
#include "pipeline/keyframes.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include <draco/compression/decode.h>
#include <nlohmann/json.hpp>

// tinygltf is compiled in io/third_party.cpp, stb_image there too (io/image_decode.h).
#include "io/gltf/tinygltf.h"

namespace vpl {

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
// Accessors without a bufferView are zeros; a cap stops a declared count from
// allocating gigabytes that no data in the file backs.
constexpr std::uint64_t kMaxZeroAccessorElements = 1ull << 24;
// OpenGL's MAX_TEXTURE_SIZE on llvmpipe is 16384.
constexpr std::uint64_t kMaxImageSide = 16384;
// Every buffer is read into memory (and copied once), all together at most this.
constexpr std::uint64_t kMaxBufferBytes = std::uint64_t(1) << 31;
constexpr const char* kNotGltf = "not a glTF file (.gltf JSON or .glb)";
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxJsonDepth = 64;

const std::vector<std::string>& supportedRequiredExtensions() {
    static const std::vector<std::string> names = {
        "KHR_draco_mesh_compression", "KHR_materials_unlit",       "KHR_texture_transform",
        "KHR_lights_punctual",        "KHR_materials_emissive_strength", "KHR_mesh_quantization"};
    return names;
}

[[noreturn]] void fail(const std::string& file, const std::string& path, const std::string& message) {
    throw InputError(SourceLoc{file, 0, 0, path}, message);
}

std::string idx(const std::string& base, const char* array, std::size_t i) {
    std::string s = base;
    if (!s.empty()) s += '.';
    return s + array + "[" + std::to_string(i) + "]";
}

std::string inQuotes(const std::string& s) { return "'" + s + "'"; }

// "path.key", or "key" at the root.
std::string field(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

std::uint32_t readU32(const std::uint8_t* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

void appendU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
}

// ---------------------------------------------------------------------------
// Pass 1a: the container.

struct Container {
    std::string file;     // for messages
    std::string baseDir;  // where external URIs are resolved
    const UriPolicy* uriPolicy = nullptr;  // which files they may reach (io/uri_policy.h)
    bool binary = false;
    std::string_view json;
    const std::uint8_t* bin = nullptr;  // GLB BIN chunk payload
    std::size_t binSize = 0;
    bool hasBin = false;
    bool jsonTrimmed = false;  // trailing NUL padding removed from the GLB JSON chunk
};

Container parseGlb(const std::vector<std::uint8_t>& b, const std::string& file) {
    Container c;
    c.file = file;
    c.binary = true;
    const std::uint64_t size = b.size();
    if (size < 12)
        fail(file, "", "truncated GLB: " + std::to_string(size) + " bytes, less than the 12-byte header");
    if (readU32(b.data()) != kGlbMagic) fail(file, "", "not a GLB file: bad magic (expected 'glTF')");
    std::uint32_t version = readU32(b.data() + 4);
    if (version != 2) fail(file, "", "GLB container version " + std::to_string(version) + " is not supported (only 2)");
    std::uint64_t length = readU32(b.data() + 8);
    if (length > size)
        fail(file, "", "truncated GLB: the header declares " + std::to_string(length) + " bytes but the file has " +
                           std::to_string(size));
    if (length < size)
        fail(file, "", "GLB length mismatch: the header declares " + std::to_string(length) +
                           " bytes but the file has " + std::to_string(size));
    if (length < 20) fail(file, "", "truncated GLB: no room for the JSON chunk header");
    std::uint64_t jsonLen = readU32(b.data() + 12);
    std::uint32_t jsonType = readU32(b.data() + 16);
    if (jsonType != kChunkJson) fail(file, "", "the first GLB chunk is not JSON");
    if (jsonLen == 0) fail(file, "", "the GLB JSON chunk is empty");
    if (jsonLen > length - 20)
        fail(file, "", "truncated GLB: the JSON chunk declares " + std::to_string(jsonLen) + " bytes but only " +
                           std::to_string(length - 20) + " follow");
    c.json = std::string_view(reinterpret_cast<const char*>(b.data() + 20), jsonLen);
    // The spec pads with spaces; some writers pad with NULs, which JSON parsers reject.
    while (!c.json.empty() && c.json.back() == '\0') {
        c.json.remove_suffix(1);
        c.jsonTrimmed = true;
    }
    std::uint64_t off = 20 + jsonLen;
    if (off < length) {
        if (length - off < 8)
            fail(file, "", "truncated GLB: partial chunk header at byte " + std::to_string(off));
        std::uint64_t binLen = readU32(b.data() + off);
        std::uint32_t binType = readU32(b.data() + off + 4);
        if (binType != kChunkBin) fail(file, "", "the second GLB chunk is not BIN");
        if (binLen > length - off - 8)
            fail(file, "", "truncated GLB: the BIN chunk declares " + std::to_string(binLen) + " bytes but only " +
                               std::to_string(length - off - 8) + " follow");
        if (binLen % 4 != 0)
            fail(file, "", "GLB BIN chunk length " + std::to_string(binLen) + " is not a multiple of 4");
        if (binLen == 0) fail(file, "", "the GLB BIN chunk is empty");
        c.bin = b.data() + off + 8;
        c.binSize = binLen;
        c.hasBin = true;
    }
    return c;
}

// A GLB with new JSON and the same BIN payload, laid out so tinygltf accepts it.
std::vector<std::uint8_t> buildGlb(const std::string& json, const Container& c) {
    std::string text = json;
    while (text.size() % 4) text += ' ';
    std::size_t binPadded = (c.binSize + 3) / 4 * 4;
    std::size_t total = 12 + 8 + text.size() + (c.hasBin ? 8 + binPadded : 0);
    std::vector<std::uint8_t> out;
    out.reserve(total);
    appendU32(out, kGlbMagic);
    appendU32(out, 2);
    appendU32(out, std::uint32_t(total));
    appendU32(out, std::uint32_t(text.size()));
    appendU32(out, kChunkJson);
    out.insert(out.end(), text.begin(), text.end());
    if (c.hasBin) {
        appendU32(out, std::uint32_t(binPadded));
        appendU32(out, kChunkBin);
        out.insert(out.end(), c.bin, c.bin + c.binSize);
        out.resize(total, 0);
    }
    return out;
}

// The JSON is parsed without recursion, but nlohmann's copy and dump and
// tinygltf's conversion of extras and extensions recurse once per level: bound
// the nesting so that no file can overflow the stack. Real files nest about 8 deep.
void checkNesting(const Container& c, const Json& doc) {
    struct Frame {
        const Json* value;
        Json::const_iterator it;
        std::size_t index;
        std::string label;  // this value's step in the JSON path
    };
    if (!doc.is_structured()) return;
    std::vector<Frame> stack;
    stack.push_back(Frame{&doc, doc.cbegin(), 0, ""});
    while (!stack.empty()) {
        Frame& f = stack.back();
        if (f.it == f.value->cend()) {
            stack.pop_back();
            continue;
        }
        const Json& child = *f.it;
        // Appended piece by piece: `"[" + std::to_string(i)` trips a GCC 12 -Wrestrict false positive.
        std::string label;
        if (f.value->is_object()) {
            if (stack.size() > 1) label = ".";
            label += f.it.key();
        } else {
            label = "[";
            label += std::to_string(f.index);
            label += "]";
        }
        ++f.it;
        ++f.index;
        if (!child.is_structured()) continue;
        if (stack.size() >= kMaxJsonDepth) {
            std::string path;
            for (std::size_t i = 1; i < stack.size(); ++i) path += stack[i].label;
            fail(c.file, path + label, "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
        }
        stack.push_back(Frame{&child, child.cbegin(), 0, std::move(label)});
    }
}

Json parseJson(const Container& c) {
    try {
        Json doc = Json::parse(c.json.begin(), c.json.end());
        checkNesting(c, doc);
        return doc;
    } catch (const Json::parse_error& e) {
        // e.byte is the 1-based offset of the offending character.
        int line = 1, column = 1;
        std::size_t end = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, c.json.size());
        for (std::size_t i = 0; i < end; ++i) {
            if (c.json[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        std::string what = e.what();
        auto colon = what.find(": ");
        std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
        // nlohmann quotes the bytes it last read: a binary file's would go to the terminal as they are.
        if (auto quoted = detail.find("; last read:"); quoted != std::string::npos) detail.erase(quoted);
        std::string where = c.binary ? " in the GLB JSON chunk" : "";
        throw InputError(SourceLoc{c.file, line, column, ""}, "JSON syntax error" + where + ": " + detail);
    } catch (const Json::exception& e) {
        // Not a syntax error but a value nlohmann cannot hold (a number overflowing a double).
        std::string what = e.what();
        auto bracket = what.find("] ");
        throw InputError(SourceLoc{c.file, 0, 0, ""},
                         "invalid JSON: " + (bracket == std::string::npos ? what : what.substr(bracket + 2)));
    }
}

// ---------------------------------------------------------------------------
// Pass 1b: the JSON, checked before tinygltf reads it.

int componentSize(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
        default: return 0;
    }
}

const char* componentName(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
        default: return "?";
    }
}

// Components per element, 0 for an unknown type name.
int componentsOf(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    return 0;
}

const char* typeName(int tinyType) {
    switch (tinyType) {
        case TINYGLTF_TYPE_SCALAR: return "SCALAR";
        case TINYGLTF_TYPE_VEC2: return "VEC2";
        case TINYGLTF_TYPE_VEC3: return "VEC3";
        case TINYGLTF_TYPE_VEC4: return "VEC4";
        case TINYGLTF_TYPE_MAT2: return "MAT2";
        case TINYGLTF_TYPE_MAT3: return "MAT3";
        case TINYGLTF_TYPE_MAT4: return "MAT4";
        default: return "?";
    }
}

// Element size with the spec's column padding for byte/short matrices.
std::uint64_t elementSize(const std::string& type, int componentType) {
    std::uint64_t cs = std::uint64_t(componentSize(componentType));
    if (type == "MAT2" && cs == 1) return 8;
    if (type == "MAT3" && cs == 1) return 12;
    if (type == "MAT3" && cs == 2) return 24;
    return cs * std::uint64_t(componentsOf(type));
}

// The data URI prefixes tinygltf decodes, and the payload size in bytes; nullopt
// when `uri` is not a data URI tinygltf understands.
std::optional<std::uint64_t> dataUriPayloadSize(const std::string& uri) {
    static const char* prefixes[] = {"data:application/octet-stream;base64,", "data:image/jpeg;base64,",
                                     "data:image/png;base64,",                "data:image/bmp;base64,",
                                     "data:image/gif;base64,",                "data:text/plain;base64,",
                                     "data:application/gltf-buffer;base64,"};
    for (const char* p : prefixes) {
        std::size_t n = std::strlen(p);
        if (uri.compare(0, n, p) == 0) {
            std::uint64_t chars = 0;
            for (std::size_t i = n; i < uri.size(); ++i) {
                char ch = uri[i];
                if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '+' || ch == '/') {
                    ++chars;
                } else {
                    break;  // '=' padding or the end of the payload
                }
            }
            return chars * 6 / 8;
        }
    }
    return std::nullopt;
}

struct DracoPrimitive {
    int bufferView = -1;
    std::map<std::string, int> attributeIds;  // glTF attribute name -> Draco unique id
    int indicesAccessor = -1;                 // the primitive's "indices" (counts checked against it)
};

// What pass 1 learnt and later passes need.
struct Prepared {
    std::vector<std::vector<std::optional<DracoPrimitive>>> draco;  // [mesh][primitive]
    std::vector<char> imageNeeded;                                  // images decoded to pixels
    std::vector<std::uint64_t> bufferSizes;                         // declared byteLength
    std::vector<std::string> filesRead;                             // buffer and image files, canonical, each once
    bool quantization = false;                                      // KHR_mesh_quantization in use
    bool hasDraco = false;
};

class JsonChecker {
public:
    JsonChecker(const Container& c, const Json& doc) : c_(c), doc_(doc) {}

    Prepared run() {
        if (!doc_.is_object()) failAt("", "the JSON root is not an object");
        checkAsset();
        checkExtensions();
        for (const char* name : {"buffers", "bufferViews", "accessors", "meshes", "nodes", "scenes", "materials",
                                 "textures", "images", "samplers", "cameras", "animations", "skins"})
            counts_[name] = arrayOfObjects(doc_, name, "").size();
        checkBuffers();
        checkBufferViews();
        checkAccessors();
        checkLights();
        checkImagesTexturesSamplers();
        checkMaterials();
        checkMeshes();
        checkCameras();
        checkNodes();
        checkScenes();
        checkAnimations();
        return std::move(prep_);
    }

private:
    [[noreturn]] void failAt(const std::string& path, const std::string& message) const {
        fail(c_.file, path, message);
    }

    static const Json* member(const Json& o, const char* key) {
        auto it = o.find(key);
        return it == o.end() ? nullptr : &*it;
    }

    std::size_t count(const char* name) const { return counts_.at(name); }

    const Json& elements(const char* name) const {
        static const Json empty = Json::array();
        const Json* a = member(doc_, name);
        return a ? *a : empty;
    }

    // An optional array of objects; absent gives an empty array.
    const Json& arrayOfObjects(const Json& o, const char* key, const std::string& path) const {
        static const Json empty = Json::array();
        const Json* a = member(o, key);
        if (!a) return empty;
        std::string p = field(path, key);
        if (!a->is_array()) failAt(p, "must be an array");
        for (std::size_t i = 0; i < a->size(); ++i)
            if (!(*a)[i].is_object()) failAt(p + "[" + std::to_string(i) + "]", "must be an object");
        return *a;
    }

    const Json* object(const Json& o, const char* key, const std::string& path) const {
        const Json* v = member(o, key);
        if (v && !v->is_object()) failAt(field(path, key), "must be an object");
        return v;
    }

    static bool isUInt(const Json& v) {
        return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
    }

    std::optional<std::uint64_t> uintField(const Json& o, const char* key, const std::string& path,
                                           bool required = false) const {
        const Json* v = member(o, key);
        if (!v) {
            if (required) failAt(field(path, key), "is required");
            return std::nullopt;
        }
        if (!isUInt(*v)) failAt(field(path, key), "must be a non-negative integer");
        return v->get<std::uint64_t>();
    }

    // An index into an array of `n`; -1 when absent and optional.
    int indexField(const Json& o, const char* key, std::size_t n, const std::string& path, const char* target,
                   bool required = false) const {
        auto v = uintField(o, key, path, required);
        if (!v) return -1;
        if (*v >= n)
            failAt(field(path, key), "index " + std::to_string(*v) + " is out of range (" + std::to_string(n) +
                                         " " + target + ")");
        return int(*v);
    }

    // Numbers the scene keeps as floats: a double beyond float range would not
    // convert (undefined behaviour), so it is refused like infinity.
    static bool isFloat(const Json& v) {
        return v.is_number() && std::fabs(v.get<double>()) <= double(std::numeric_limits<float>::max());
    }

    void numberField(const Json& o, const char* key, const std::string& path) const {
        const Json* v = member(o, key);
        if (v && !isFloat(*v)) failAt(field(path, key), "must be a finite number in float range");
    }

    void numberArray(const Json& o, const char* key, std::size_t len, const std::string& path) const {
        const Json* v = member(o, key);
        if (!v) return;
        std::string p = field(path, key);
        if (!v->is_array() || v->size() != len) failAt(p, "must be an array of " + std::to_string(len) + " numbers");
        for (const Json& x : *v)
            if (!isFloat(x)) failAt(p, "must hold finite numbers in float range");
    }

    std::string stringField(const Json& o, const char* key, const std::string& path, bool required = false) const {
        const Json* v = member(o, key);
        if (!v) {
            if (required) failAt(field(path, key), "is required");
            return {};
        }
        if (!v->is_string()) failAt(field(path, key), "must be a string");
        return v->get<std::string>();
    }

    void checkAsset() {
        const Json* asset = object(doc_, "asset", "");
        if (!asset) failAt("asset", "is required (is this a glTF 2.0 file?)");
        std::string version = stringField(*asset, "version", "asset", true);
        if (version.empty() || version[0] != '2')
            failAt("asset.version", "glTF version " + inQuotes(version) + " is not supported (only 2.x)");
        std::string minVersion = stringField(*asset, "minVersion", "asset");
        if (!minVersion.empty() && minVersion != "2.0")
            failAt("asset.minVersion", "the file needs glTF " + inQuotes(minVersion) + "; only 2.0 is supported");
    }

    void checkExtensions() {
        for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
            const Json* a = member(doc_, key);
            if (!a) continue;
            if (!a->is_array()) failAt(key, "must be an array of strings");
            for (std::size_t i = 0; i < a->size(); ++i) {
                std::string p = std::string(key) + "[" + std::to_string(i) + "]";
                if (!(*a)[i].is_string()) failAt(p, "must be a string");
                std::string name = (*a)[i].get<std::string>();
                if (name == "KHR_mesh_quantization") prep_.quantization = true;
                if (std::string(key) == "extensionsRequired") {
                    const auto& ok = supportedRequiredExtensions();
                    if (std::find(ok.begin(), ok.end(), name) == ok.end()) {
                        std::string list;
                        for (const auto& s : ok) list += (list.empty() ? "" : ", ") + s;
                        failAt(p, "required extension " + inQuotes(name) + " is not supported (supported: " + list + ")");
                    }
                }
            }
        }
    }

    // The file a URI names, as tinygltf will open it; refused (at `path`.uri) when the
    // URI policy does not let the scene read it.
    std::string resolve(const std::string& uri, const std::string& path) {
        static const UriPolicy kNoExtraFolders;
        const ResolvedUri r = resolveSceneUri(uri, c_.baseDir, c_.uriPolicy ? *c_.uriPolicy : kNoExtraFolders);
        if (!r.error.empty()) failAt(path + ".uri", r.error);
        if (std::find(prep_.filesRead.begin(), prep_.filesRead.end(), r.canonical) == prep_.filesRead.end())
            prep_.filesRead.push_back(r.canonical);
        return r.path;
    }

    void checkBuffers() {
        const Json& buffers = elements("buffers");
        for (std::size_t i = 0; i < buffers.size(); ++i) {
            const Json& b = buffers[i];
            std::string p = idx("", "buffers", i);
            std::uint64_t len = *uintField(b, "byteLength", p, true);
            if (len == 0) failAt(p + ".byteLength", "must be at least 1");
            prep_.bufferSizes.push_back(len);
            std::string uri = stringField(b, "uri", p);
            if (!member(b, "uri")) {
                if (!c_.binary) failAt(p + ".uri", "is required outside GLB files");
                if (i != 0) failAt(p + ".uri", "only the first buffer of a GLB may use the BIN chunk");
                if (!c_.hasBin) failAt(p, "refers to the GLB BIN chunk, which the file lacks");
                if (len > c_.binSize)
                    failAt(p + ".byteLength", "is " + std::to_string(len) + " but the GLB BIN chunk holds only " +
                                                  std::to_string(c_.binSize) + " bytes");
                continue;
            }
            if (uri.rfind("data:", 0) == 0) {
                auto payload = dataUriPayloadSize(uri);
                if (!payload) failAt(p + ".uri", "unsupported data URI (base64 application/octet-stream expected)");
                if (*payload != len)
                    failAt(p + ".uri", "data URI holds " + std::to_string(*payload) + " bytes but byteLength is " +
                                           std::to_string(len));
                continue;
            }
            std::string path = resolve(uri, p);
            std::error_code ec;
            if (!fs::is_regular_file(path, ec))
                failAt(p + ".uri", "buffer file " + inQuotes(uri) + " not found (looked for " + path + ")");
            std::uint64_t size = fs::file_size(path, ec);
            if (ec) failAt(p + ".uri", "cannot read buffer file " + inQuotes(uri) + ": " + ec.message());
            if (size != len)
                failAt(p + ".byteLength", "is " + std::to_string(len) + " but buffer file " + inQuotes(uri) + " has " +
                                              std::to_string(size) + " bytes");
        }
        // Every buffer is read into memory: after the checks against what backs
        // each one (which say more), their sum against the cap.
        std::uint64_t bufferBytes = 0;
        for (std::size_t i = 0; i < prep_.bufferSizes.size(); ++i) {
            const std::uint64_t len = prep_.bufferSizes[i];
            if (len > kMaxBufferBytes - bufferBytes)
                failAt(idx("", "buffers", i) + ".byteLength",
                       "is " + std::to_string(len) + " bytes, past what a scene's buffers may hold: " +
                           std::to_string(kMaxBufferBytes) + " bytes (2 GiB) in all" +
                           (i ? ", and the buffers before it hold " + std::to_string(bufferBytes) : ""));
            bufferBytes += len;
        }
    }

    void checkBufferViews() {
        const Json& views = elements("bufferViews");
        for (std::size_t i = 0; i < views.size(); ++i) {
            const Json& v = views[i];
            std::string p = idx("", "bufferViews", i);
            int buffer = indexField(v, "buffer", count("buffers"), p, "buffers", true);
            std::uint64_t offset = uintField(v, "byteOffset", p).value_or(0);
            std::uint64_t len = *uintField(v, "byteLength", p, true);
            if (len == 0) failAt(p + ".byteLength", "must be at least 1");
            std::uint64_t bufLen = prep_.bufferSizes[std::size_t(buffer)];
            if (offset > bufLen || len > bufLen - offset)
                failAt(p, "byteOffset " + std::to_string(offset) + " + byteLength " + std::to_string(len) +
                              " exceeds buffers[" + std::to_string(buffer) + "].byteLength " + std::to_string(bufLen));
            if (auto stride = uintField(v, "byteStride", p)) {
                if (*stride < 4 || *stride > 252 || *stride % 4 != 0)
                    failAt(p + ".byteStride", "must be a multiple of 4 in [4, 252], got " + std::to_string(*stride));
            }
            viewLengths_.push_back(len);
            viewStrides_.push_back(uintField(v, "byteStride", p).value_or(0));
        }
    }

    void checkAccessors() {
        const Json& accessors = elements("accessors");
        for (std::size_t i = 0; i < accessors.size(); ++i) {
            const Json& a = accessors[i];
            std::string p = idx("", "accessors", i);
            std::uint64_t ct = *uintField(a, "componentType", p, true);
            if (ct > 5126 || componentSize(int(ct)) == 0)
                failAt(p + ".componentType", "unknown componentType " + std::to_string(ct));
            std::string type = stringField(a, "type", p, true);
            if (componentsOf(type) == 0) failAt(p + ".type", "unknown accessor type " + inQuotes(type));
            std::uint64_t n = *uintField(a, "count", p, true);
            if (n == 0) failAt(p + ".count", "must be at least 1");
            std::uint64_t offset = uintField(a, "byteOffset", p).value_or(0);
            const Json* norm = member(a, "normalized");
            if (norm && !norm->is_boolean()) failAt(p + ".normalized", "must be true or false");
            std::uint64_t elem = elementSize(type, int(ct));
            int view = indexField(a, "bufferView", count("bufferViews"), p, "bufferViews");
            if (view >= 0) {
                std::uint64_t viewLen = viewLengths_[std::size_t(view)];
                std::uint64_t stride = viewStrides_[std::size_t(view)] ? viewStrides_[std::size_t(view)] : elem;
                if (stride < elem)
                    failAt(p, "bufferViews[" + std::to_string(view) + "].byteStride " + std::to_string(stride) +
                                  " is smaller than the element size " + std::to_string(elem));
                // n <= viewLen first, so that stride * (n - 1) cannot overflow.
                if (offset > viewLen || n > viewLen || offset + stride * (n - 1) + elem > viewLen)
                    failAt(p, "byteOffset " + std::to_string(offset) + " + " + std::to_string(n) + " elements of " +
                                  std::to_string(elem) + " bytes (stride " + std::to_string(stride) +
                                  ") exceed bufferViews[" + std::to_string(view) + "].byteLength " +
                                  std::to_string(viewLen));
            } else if (member(a, "byteOffset") && offset != 0) {
                failAt(p + ".byteOffset", "is set but the accessor has no bufferView");
            }
            if (const Json* sparse = object(a, "sparse", p)) checkSparse(*sparse, p + ".sparse", n, elem);
            accessorCounts_.push_back(n);
            // Sparse accessors without a bufferView are zeros too, whatever their sparse count.
            accessorHasView_.push_back(view >= 0);
        }
    }

    void checkSparse(const Json& s, const std::string& p, std::uint64_t n, std::uint64_t elem) {
        std::uint64_t sc = *uintField(s, "count", p, true);
        // tinygltf keeps sparse counts and offsets in ints; bounding them first also
        // keeps the products below from overflowing.
        if (sc > INT32_MAX) failAt(p + ".count", "is too large");
        if (sc == 0 || sc > n)
            failAt(p + ".count", std::to_string(sc) + " must be in [1, accessor count " + std::to_string(n) + "]");
        const Json* ind = object(s, "indices", p);
        const Json* val = object(s, "values", p);
        if (!ind) failAt(p + ".indices", "is required");
        if (!val) failAt(p + ".values", "is required");
        std::string ip = p + ".indices", vp = p + ".values";
        int iv = indexField(*ind, "bufferView", count("bufferViews"), ip, "bufferViews", true);
        std::uint64_t ioff = uintField(*ind, "byteOffset", ip).value_or(0);
        if (ioff > INT32_MAX) failAt(ip + ".byteOffset", "is too large");
        std::uint64_t ict = *uintField(*ind, "componentType", ip, true);
        if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            failAt(ip + ".componentType", "must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
        std::uint64_t ilen = viewLengths_[std::size_t(iv)];
        if (ioff > ilen || sc * std::uint64_t(componentSize(int(ict))) > ilen - ioff)
            failAt(ip, std::to_string(sc) + " sparse indices exceed bufferViews[" + std::to_string(iv) + "]");
        int vv = indexField(*val, "bufferView", count("bufferViews"), vp, "bufferViews", true);
        std::uint64_t voff = uintField(*val, "byteOffset", vp).value_or(0);
        if (voff > INT32_MAX) failAt(vp + ".byteOffset", "is too large");
        std::uint64_t vlen = viewLengths_[std::size_t(vv)];
        if (voff > vlen || sc * elem > vlen - voff)
            failAt(vp, std::to_string(sc) + " sparse values exceed bufferViews[" + std::to_string(vv) + "]");
    }

    void checkLights() {
        const Json* ext = object(doc_, "extensions", "");
        const Json* lp = ext ? object(*ext, "KHR_lights_punctual", "extensions") : nullptr;
        if (!lp) return;
        std::string base = "extensions.KHR_lights_punctual";
        const Json& lights = arrayOfObjects(*lp, "lights", base);
        lightCount_ = lights.size();
        for (std::size_t i = 0; i < lights.size(); ++i) {
            const Json& l = lights[i];
            std::string p = idx(base, "lights", i);
            std::string type = stringField(l, "type", p, true);
            if (type != "point" && type != "spot" && type != "directional")
                failAt(p + ".type", "unknown light type " + inQuotes(type) + " (point, spot or directional)");
            numberArray(l, "color", 3, p);
            numberField(l, "intensity", p);
            numberField(l, "range", p);
            const Json* spot = object(l, "spot", p);
            if (type == "spot" && !spot) failAt(p + ".spot", "is required for a spot light");
            if (spot) {
                numberField(*spot, "innerConeAngle", p + ".spot");
                numberField(*spot, "outerConeAngle", p + ".spot");
            }
        }
    }

    void checkImagesTexturesSamplers() {
        const Json& images = elements("images");
        prep_.imageNeeded.assign(images.size(), 0);
        for (std::size_t i = 0; i < images.size(); ++i) {
            const Json& im = images[i];
            std::string p = idx("", "images", i);
            bool hasUri = member(im, "uri") != nullptr, hasView = member(im, "bufferView") != nullptr;
            if (hasUri == hasView) failAt(p, "needs exactly one of uri and bufferView");
            stringField(im, "mimeType", p);
            if (hasView) {
                indexField(im, "bufferView", count("bufferViews"), p, "bufferViews", true);
                continue;
            }
            std::string uri = stringField(im, "uri", p, true);
            if (uri.rfind("data:", 0) == 0) {
                if (!dataUriPayloadSize(uri)) failAt(p + ".uri", "unsupported data URI (base64 PNG or JPEG expected)");
                continue;
            }
            std::string path = resolve(uri, p);
            std::error_code ec;
            if (!fs::is_regular_file(path, ec))
                failAt(p + ".uri", "texture file " + inQuotes(uri) + " not found (looked for " + path + ")");
            if (fs::file_size(path, ec) == 0 || ec) failAt(p + ".uri", "texture file " + inQuotes(uri) + " is empty");
        }
        const Json& textures = elements("textures");
        for (std::size_t i = 0; i < textures.size(); ++i) {
            std::string p = idx("", "textures", i);
            textureSource_.push_back(indexField(textures[i], "source", count("images"), p, "images"));
            indexField(textures[i], "sampler", count("samplers"), p, "samplers");
        }
        const Json& samplers = elements("samplers");
        for (std::size_t i = 0; i < samplers.size(); ++i) {
            std::string p = idx("", "samplers", i);
            for (const char* k : {"magFilter", "minFilter", "wrapS", "wrapT"}) uintField(samplers[i], k, p);
        }
    }

    void checkTextureInfo(const Json& holder, const char* key, const std::string& path, bool needed) {
        const Json* t = object(holder, key, path);
        if (!t) return;
        std::string p = field(path, key);
        int tex = indexField(*t, "index", count("textures"), p, "textures", true);
        uintField(*t, "texCoord", p);
        numberField(*t, "scale", p);
        if (const Json* ext = object(*t, "extensions", p)) {
            if (const Json* tt = object(*ext, "KHR_texture_transform", p + ".extensions")) {
                std::string tp = p + ".extensions.KHR_texture_transform";
                numberArray(*tt, "offset", 2, tp);
                numberArray(*tt, "scale", 2, tp);
                numberField(*tt, "rotation", tp);
                uintField(*tt, "texCoord", tp);
            }
        }
        if (needed && textureSource_[std::size_t(tex)] >= 0) prep_.imageNeeded[std::size_t(textureSource_[std::size_t(tex)])] = 1;
    }

    void checkMaterials() {
        const Json& materials = elements("materials");
        for (std::size_t i = 0; i < materials.size(); ++i) {
            const Json& m = materials[i];
            std::string p = idx("", "materials", i);
            if (const Json* pbr = object(m, "pbrMetallicRoughness", p)) {
                std::string pp = p + ".pbrMetallicRoughness";
                numberArray(*pbr, "baseColorFactor", 4, pp);
                checkTextureInfo(*pbr, "baseColorTexture", pp, true);
                checkTextureInfo(*pbr, "metallicRoughnessTexture", pp, false);
                numberField(*pbr, "metallicFactor", pp);
                numberField(*pbr, "roughnessFactor", pp);
            }
            checkTextureInfo(m, "normalTexture", p, true);
            checkTextureInfo(m, "occlusionTexture", p, false);
            checkTextureInfo(m, "emissiveTexture", p, true);
            numberArray(m, "emissiveFactor", 3, p);
            numberField(m, "alphaCutoff", p);
            stringField(m, "alphaMode", p);
            const Json* ds = member(m, "doubleSided");
            if (ds && !ds->is_boolean()) failAt(p + ".doubleSided", "must be true or false");
            if (const Json* ext = object(m, "extensions", p)) {
                if (const Json* es = object(*ext, "KHR_materials_emissive_strength", p + ".extensions"))
                    numberField(*es, "emissiveStrength", p + ".extensions.KHR_materials_emissive_strength");
            }
        }
    }

    void checkAttributeAccessor(const Json& attrs, const std::string& p, const std::string& name) {
        const Json& v = attrs[name];
        if (!isUInt(v) || v.get<std::uint64_t>() >= count("accessors"))
            failAt(p + "." + name, "must be an accessor index below " + std::to_string(count("accessors")));
    }

    void checkMeshes() {
        const Json& meshes = elements("meshes");
        prep_.draco.resize(meshes.size());
        for (std::size_t m = 0; m < meshes.size(); ++m) {
            std::string mp = idx("", "meshes", m);
            const Json* prims = member(meshes[m], "primitives");
            if (!prims || !prims->is_array() || prims->empty())
                failAt(mp + ".primitives", "must be a non-empty array");
            arrayOfObjects(meshes[m], "primitives", mp);
            prep_.draco[m].resize(prims->size());
            for (std::size_t k = 0; k < prims->size(); ++k) {
                const Json& prim = (*prims)[k];
                std::string p = idx(mp, "primitives", k);
                const Json* attrs = object(prim, "attributes", p);
                if (!attrs) failAt(p + ".attributes", "is required");
                for (auto it = attrs->begin(); it != attrs->end(); ++it) checkAttributeAccessor(*attrs, p + ".attributes", it.key());
                int indices = indexField(prim, "indices", count("accessors"), p, "accessors");
                indexField(prim, "material", count("materials"), p, "materials");
                if (auto mode = uintField(prim, "mode", p); mode && *mode > 6)
                    failAt(p + ".mode", "unknown primitive mode " + std::to_string(*mode));
                if (const Json* targets = member(prim, "targets")) {
                    if (!targets->is_array()) failAt(p + ".targets", "must be an array");
                    for (std::size_t t = 0; t < targets->size(); ++t) {
                        const Json& tg = (*targets)[t];
                        std::string tp = idx(p, "targets", t);
                        if (!tg.is_object()) failAt(tp, "must be an object");
                        for (auto it = tg.begin(); it != tg.end(); ++it) checkAttributeAccessor(tg, tp, it.key());
                    }
                }
                const Json* ext = object(prim, "extensions", p);
                const Json* dr = ext ? object(*ext, "KHR_draco_mesh_compression", p + ".extensions") : nullptr;
                if (!dr) {
                    // Without Draco, vertex data must exist somewhere.
                    for (auto it = attrs->begin(); it != attrs->end(); ++it) checkBacked(it.value().get<std::size_t>(), p + ".attributes." + it.key());
                    if (indices >= 0) checkBacked(std::size_t(indices), p + ".indices");
                    continue;
                }
                std::string dp = p + ".extensions.KHR_draco_mesh_compression";
                DracoPrimitive d;
                d.bufferView = indexField(*dr, "bufferView", count("bufferViews"), dp, "bufferViews", true);
                d.indicesAccessor = indices;
                const Json* dattrs = object(*dr, "attributes", dp);
                if (!dattrs) failAt(dp + ".attributes", "is required");
                for (auto it = dattrs->begin(); it != dattrs->end(); ++it) {
                    if (!isUInt(it.value()) || it.value().get<std::uint64_t>() > INT32_MAX)
                        failAt(dp + ".attributes." + it.key(), "must be a Draco attribute id");
                    if (!attrs->contains(it.key()))
                        failAt(dp + ".attributes." + it.key(), "names an attribute the primitive does not declare");
                    d.attributeIds[it.key()] = it.value().get<int>();
                }
                prep_.draco[m][k] = std::move(d);
                prep_.hasDraco = true;
            }
        }
    }

    // A non-Draco vertex or index accessor without bufferView is zeros: cap its count.
    void checkBacked(std::size_t accessor, const std::string& use) const {
        if (!accessorHasView_[accessor] && accessorCounts_[accessor] > kMaxZeroAccessorElements)
            failAt("accessors[" + std::to_string(accessor) + "]",
                   "has no bufferView and declares " + std::to_string(accessorCounts_[accessor]) +
                       " elements (used by " + use + "); at most " + std::to_string(kMaxZeroAccessorElements) +
                       " zero elements are accepted");
    }

    void checkCameras() {
        const Json& cams = elements("cameras");
        for (std::size_t i = 0; i < cams.size(); ++i) {
            std::string p = idx("", "cameras", i);
            std::string type = stringField(cams[i], "type", p, true);
            if (type != "perspective" && type != "orthographic")
                failAt(p + ".type", "unknown camera type " + inQuotes(type));
            const Json* o = object(cams[i], type.c_str(), p);
            if (!o) failAt(p + "." + type, "is required for a " + type + " camera");
            for (const char* k : {"yfov", "aspectRatio", "znear", "zfar", "xmag", "ymag"}) numberField(*o, k, p + "." + type);
            auto required = type == "perspective" ? std::vector<const char*>{"yfov", "znear"}
                                                  : std::vector<const char*>{"xmag", "ymag", "znear", "zfar"};
            for (const char* k : required)
                if (!member(*o, k)) failAt(p + "." + type + "." + k, "is required");
        }
    }

    void checkNodes() {
        const Json& nodes = elements("nodes");
        const std::size_t n = nodes.size();
        parent_.assign(n, -1);
        for (std::size_t i = 0; i < n; ++i) {
            const Json& node = nodes[i];
            std::string p = idx("", "nodes", i);
            indexField(node, "mesh", count("meshes"), p, "meshes");
            indexField(node, "camera", count("cameras"), p, "cameras");
            indexField(node, "skin", count("skins"), p, "skins");
            numberArray(node, "matrix", 16, p);
            numberArray(node, "translation", 3, p);
            numberArray(node, "rotation", 4, p);
            numberArray(node, "scale", 3, p);
            if (const Json* ext = object(node, "extensions", p)) {
                if (const Json* lp = object(*ext, "KHR_lights_punctual", p + ".extensions"))
                    indexField(*lp, "light", lightCount_, p + ".extensions.KHR_lights_punctual", "lights", true);
            }
            const Json* children = member(node, "children");
            if (!children) continue;
            if (!children->is_array()) failAt(p + ".children", "must be an array");
            for (std::size_t k = 0; k < children->size(); ++k) {
                std::string cp = p + ".children[" + std::to_string(k) + "]";
                const Json& c = (*children)[k];
                if (!isUInt(c) || c.get<std::uint64_t>() >= n)
                    failAt(cp, "must be a node index below " + std::to_string(n));
                std::size_t child = c.get<std::size_t>();
                if (child == i) failAt(cp, "node " + std::to_string(i) + " lists itself as a child");
                if (parent_[child] >= 0)
                    failAt(cp, "node " + std::to_string(child) + " already has parent node " +
                                   std::to_string(parent_[child]) + " (the node hierarchy must be a forest)");
                parent_[child] = int(i);
            }
        }
        // With one parent per node, a cycle is a loop of parents that never reaches a root.
        std::vector<char> state(n, 0);  // 0 unknown, 1 on the current walk, 2 reaches a root
        for (std::size_t i = 0; i < n; ++i) {
            std::vector<std::size_t> walk;
            std::size_t cur = i;
            while (state[cur] == 0) {
                state[cur] = 1;
                walk.push_back(cur);
                if (parent_[cur] < 0) break;
                cur = std::size_t(parent_[cur]);
            }
            if (state[cur] == 1 && parent_[cur] >= 0)
                failAt(idx("", "nodes", cur) + ".children", "node " + std::to_string(cur) + " is its own ancestor (cycle)");
            for (std::size_t w : walk) state[w] = 2;
        }
    }

    void checkScenes() {
        const Json& scenes = elements("scenes");
        for (std::size_t s = 0; s < scenes.size(); ++s) {
            std::string p = idx("", "scenes", s);
            const Json* nodes = member(scenes[s], "nodes");
            if (!nodes) continue;
            if (!nodes->is_array()) failAt(p + ".nodes", "must be an array");
            for (std::size_t k = 0; k < nodes->size(); ++k) {
                std::string np = p + ".nodes[" + std::to_string(k) + "]";
                const Json& v = (*nodes)[k];
                if (!isUInt(v) || v.get<std::uint64_t>() >= count("nodes"))
                    failAt(np, "must be a node index below " + std::to_string(count("nodes")));
                std::size_t node = v.get<std::size_t>();
                if (parent_[node] >= 0)
                    failAt(np, "node " + std::to_string(node) + " is not a root node (its parent is node " +
                                   std::to_string(parent_[node]) + ")");
            }
        }
        indexField(doc_, "scene", count("scenes"), "", "scenes");
    }

    void checkAnimations() {
        const Json& anims = elements("animations");
        for (std::size_t a = 0; a < anims.size(); ++a) {
            std::string p = idx("", "animations", a);
            const Json& samplers = arrayOfObjects(anims[a], "samplers", p);
            for (std::size_t s = 0; s < samplers.size(); ++s) {
                std::string sp = idx(p, "samplers", s);
                indexField(samplers[s], "input", count("accessors"), sp, "accessors", true);
                indexField(samplers[s], "output", count("accessors"), sp, "accessors", true);
                std::string interp = stringField(samplers[s], "interpolation", sp);
                if (!interp.empty() && interp != "LINEAR" && interp != "STEP" && interp != "CUBICSPLINE")
                    failAt(sp + ".interpolation", "unknown interpolation " + inQuotes(interp));
                checkBacked(samplers[s]["input"].get<std::size_t>(), sp + ".input");
                checkBacked(samplers[s]["output"].get<std::size_t>(), sp + ".output");
            }
            const Json& channels = arrayOfObjects(anims[a], "channels", p);
            for (std::size_t c = 0; c < channels.size(); ++c) {
                std::string cp = idx(p, "channels", c);
                indexField(channels[c], "sampler", samplers.size(), cp, "samplers", true);
                const Json* target = object(channels[c], "target", cp);
                if (!target) failAt(cp + ".target", "is required");
                indexField(*target, "node", count("nodes"), cp + ".target", "nodes");
                stringField(*target, "path", cp + ".target", true);
            }
        }
    }

    const Container& c_;
    const Json& doc_;
    Prepared prep_;
    std::map<std::string, std::size_t> counts_;
    std::vector<std::uint64_t> viewLengths_, viewStrides_, accessorCounts_;
    std::vector<char> accessorHasView_;
    std::vector<int> textureSource_;
    std::vector<int> parent_;
    std::size_t lightCount_ = 0;
};

// The JSON handed to tinygltf: Draco primitives lose their extension and their
// indices (the fallback accessors have no data), so tinygltf neither decodes
// Draco itself nor rejects the data-less index accessor.
std::string jsonForTinygltf(const Json& doc, const Prepared& prep) {
    Json copy = doc;
    for (std::size_t m = 0; m < prep.draco.size(); ++m) {
        for (std::size_t p = 0; p < prep.draco[m].size(); ++p) {
            if (!prep.draco[m][p]) continue;
            Json& prim = copy["meshes"][m]["primitives"][p];
            prim.erase("indices");
            prim["extensions"].erase("KHR_draco_mesh_compression");
            if (prim["extensions"].empty()) prim.erase("extensions");
        }
    }
    return copy.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// ---------------------------------------------------------------------------
// Pass 2: tinygltf, with images decoded straight to RGBA8 (io/image_decode.h).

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

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (auto& ch : s)
        if (ch == '\n') ch = ';';
    return s;
}

// ---------------------------------------------------------------------------
// Pass 3: tinygltf model -> Scene.

float normalizedComponent(double v, int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: return float(std::max(v / 127.0, -1.0));
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return float(v / 255.0);
        case TINYGLTF_COMPONENT_TYPE_SHORT: return float(std::max(v / 32767.0, -1.0));
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return float(v / 65535.0);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return float(v / 4294967295.0);
        default: return float(v);
    }
}

template <class T>
void convertElements(const std::uint8_t* base, std::size_t stride, std::size_t count, int comps, bool normalized,
                     int componentType, float* out) {
    for (std::size_t e = 0; e < count; ++e) {
        const std::uint8_t* p = base + e * stride;
        for (int k = 0; k < comps; ++k) {
            T v;
            std::memcpy(&v, p + std::size_t(k) * sizeof(T), sizeof(T));
            out[e * std::size_t(comps) + std::size_t(k)] =
                normalized ? normalizedComponent(double(v), componentType) : float(v);
        }
    }
}

void convertAny(int componentType, const std::uint8_t* base, std::size_t stride, std::size_t count, int comps,
                bool normalized, float* out) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: convertElements<std::int8_t>(base, stride, count, comps, normalized, componentType, out); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: convertElements<std::uint8_t>(base, stride, count, comps, normalized, componentType, out); break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: convertElements<std::int16_t>(base, stride, count, comps, normalized, componentType, out); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: convertElements<std::uint16_t>(base, stride, count, comps, normalized, componentType, out); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: convertElements<std::uint32_t>(base, stride, count, comps, normalized, componentType, out); break;
        case TINYGLTF_COMPONENT_TYPE_FLOAT: convertElements<float>(base, stride, count, comps, false, componentType, out); break;
        default: break;
    }
}

// Which component types an accessor may use for a given role.
struct TypeRule {
    int tinyType;                       // TINYGLTF_TYPE_*
    bool allowFloat = true;
    std::vector<int> normalizedInts;    // integer types allowed with normalized = true
    std::vector<int> plainInts;         // integer types allowed with normalized = false
};

std::string describeRule(const TypeRule& r) {
    std::string s = std::string(typeName(r.tinyType)) + " of ";
    std::vector<std::string> parts;
    if (r.allowFloat) parts.push_back("FLOAT");
    for (int t : r.normalizedInts) parts.push_back(std::string("normalized ") + componentName(t));
    for (int t : r.plainInts) parts.push_back(componentName(t));
    for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? (i + 1 == parts.size() ? " or " : ", ") : "") + parts[i];
    return s;
}

std::vector<std::uint32_t> iota(std::size_t n) {
    std::vector<std::uint32_t> v(n);
    std::iota(v.begin(), v.end(), 0u);
    return v;
}

struct LocalPrimitive {
    bool valid = false;
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec4> tangents;
    std::vector<glm::vec2> uv0, uv1;
    std::vector<std::uint32_t> indices;
};

// One Draco-decoded primitive: attributes as floats, faces as indices.
struct DracoDecoded {
    std::size_t points = 0;
    std::map<std::string, std::vector<float>> attributes;
    std::vector<std::uint32_t> indices;
};

class SceneBuilder {
public:
    SceneBuilder(const std::string& file, const Prepared& prep, tinygltf::Model& model, Scene& scene)
        : file_(file), prep_(prep), model_(model), scene_(scene) {}

    void build() {
        scene_.sourcePath = file_;
        scene_.meshCount = int(model_.meshes.size());
        scene_.extensionsUsed = model_.extensionsUsed;
        scene_.extensionsRequired = model_.extensionsRequired;
        buildNodes();
        buildMaterials();
        buildGeometry();
        buildLightsAndCameras();
        buildAnimations();
        if (generatedNormals_ > 0)
            warn(std::to_string(generatedNormals_) +
                 " primitive(s) have no NORMAL: area-weighted smooth normals were generated");
    }

private:
    [[noreturn]] void failAt(const std::string& path, const std::string& message) const { fail(file_, path, message); }
    void warn(const std::string& w) { scene_.warnings.push_back(w); }

    // ---- accessors

    // Bytes [offset, offset+size) of a bufferView, checked against the real buffer.
    const std::uint8_t* viewBytes(int view, std::uint64_t offset, std::uint64_t size, const std::string& path) const {
        if (view < 0 || std::size_t(view) >= model_.bufferViews.size()) failAt(path, "bufferView out of range");
        const auto& v = model_.bufferViews[std::size_t(view)];
        if (v.buffer < 0 || std::size_t(v.buffer) >= model_.buffers.size()) failAt(path, "buffer out of range");
        const auto& data = model_.buffers[std::size_t(v.buffer)].data;
        if (offset > v.byteLength || size > v.byteLength - offset || v.byteOffset > data.size() ||
            v.byteLength > data.size() - v.byteOffset)
            failAt(path, "data range exceeds its bufferView or buffer");
        return data.data() + v.byteOffset + offset;
    }

    void checkRule(int accessor, const TypeRule& rule, const std::string& use) const {
        const auto& a = model_.accessors[std::size_t(accessor)];
        bool ok = a.type == rule.tinyType;
        if (ok) {
            if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
                ok = rule.allowFloat;
            } else {
                const auto& list = a.normalized ? rule.normalizedInts : rule.plainInts;
                ok = std::find(list.begin(), list.end(), a.componentType) != list.end();
            }
        }
        if (!ok)
            failAt(use, "accessors[" + std::to_string(accessor) + "] is " + typeName(a.type) + " of " +
                            (a.normalized ? "normalized " : "") + componentName(a.componentType) + "; expected " +
                            describeRule(rule));
    }

    // Elements of an accessor as floats (normalized integers mapped to [0,1] or
    // [-1,1]), sparse substitution applied, zeros when there is no bufferView.
    std::vector<float> readFloats(int accessor) const {
        const auto& a = model_.accessors[std::size_t(accessor)];
        const std::string ap = "accessors[" + std::to_string(accessor) + "]";
        const int comps = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
        const std::size_t cs = std::size_t(componentSize(a.componentType));
        const std::size_t elem = cs * std::size_t(comps);
        std::vector<float> out(a.count * std::size_t(comps), 0.f);
        if (a.bufferView >= 0) {
            const auto& v = model_.bufferViews[std::size_t(a.bufferView)];
            std::size_t stride = v.byteStride ? v.byteStride : elem;
            const std::uint8_t* base = viewBytes(a.bufferView, a.byteOffset, stride * (a.count - 1) + elem, ap);
            convertAny(a.componentType, base, stride, a.count, comps, a.normalized, out.data());
        }
        if (a.sparse.isSparse) {
            const auto& s = a.sparse;
            std::size_t n = std::size_t(s.count);
            std::size_t ics = std::size_t(componentSize(s.indices.componentType));
            const std::uint8_t* ib = viewBytes(s.indices.bufferView, std::uint64_t(s.indices.byteOffset), n * ics, ap + ".sparse.indices");
            const std::uint8_t* vb = viewBytes(s.values.bufferView, std::uint64_t(s.values.byteOffset), n * elem, ap + ".sparse.values");
            std::vector<float> values(n * std::size_t(comps));
            convertAny(a.componentType, vb, elem, n, comps, a.normalized, values.data());
            std::uint64_t prev = 0;
            for (std::size_t k = 0; k < n; ++k) {
                std::uint64_t target = 0;
                if (ics == 1) target = ib[k];
                else if (ics == 2) { std::uint16_t t; std::memcpy(&t, ib + 2 * k, 2); target = t; }
                else { std::uint32_t t; std::memcpy(&t, ib + 4 * k, 4); target = t; }
                if (target >= a.count || (k > 0 && target <= prev))
                    failAt(ap + ".sparse.indices", "index " + std::to_string(target) + " at position " +
                                                       std::to_string(k) + " is out of range or not increasing");
                prev = target;
                std::copy_n(values.begin() + std::ptrdiff_t(k * std::size_t(comps)), comps,
                            out.begin() + std::ptrdiff_t(target * std::uint64_t(comps)));
            }
        }
        return out;
    }

    std::vector<std::uint32_t> readIndices(int accessor, const std::string& use) const {
        static const TypeRule rule{TINYGLTF_TYPE_SCALAR, false, {},
                                   {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT}};
        checkRule(accessor, rule, use);
        const auto& a = model_.accessors[std::size_t(accessor)];
        std::vector<std::uint32_t> out(a.count, 0);
        if (a.bufferView >= 0 && !a.sparse.isSparse) {
            const auto& v = model_.bufferViews[std::size_t(a.bufferView)];
            std::size_t cs = std::size_t(componentSize(a.componentType));
            std::size_t stride = v.byteStride ? v.byteStride : cs;
            const std::uint8_t* base = viewBytes(a.bufferView, a.byteOffset, stride * (a.count - 1) + cs,
                                                 "accessors[" + std::to_string(accessor) + "]");
            for (std::size_t i = 0; i < a.count; ++i) {
                const std::uint8_t* p = base + i * stride;
                if (cs == 1) out[i] = *p;
                else if (cs == 2) { std::uint16_t t; std::memcpy(&t, p, 2); out[i] = t; }
                else { std::uint32_t t; std::memcpy(&t, p, 4); out[i] = t; }
            }
        } else {
            // Sparse or zero-initialised index data is rare: go through floats (exact below 2^24).
            std::vector<float> f = readFloats(accessor);
            // Saturated: float(UINT32_MAX) rounds to 2^32, which does not convert;
            // any such index is out of range and refused by the caller.
            for (std::size_t i = 0; i < out.size(); ++i)
                out[i] = f[i] >= 4294967295.f ? std::numeric_limits<std::uint32_t>::max() : std::uint32_t(f[i]);
        }
        return out;
    }

    // ---- nodes

    void buildNodes() {
        scene_.nodes.resize(model_.nodes.size());
        for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
            const auto& src = model_.nodes[i];
            Node& n = scene_.nodes[i];
            n.name = src.name;
            n.mesh = src.mesh;
            n.children = src.children;
            if (src.matrix.size() == 16) {
                n.hasMatrix = true;
                for (int k = 0; k < 16; ++k) glm::value_ptr(n.matrix)[k] = float(src.matrix[std::size_t(k)]);
            } else {
                if (src.translation.size() == 3)
                    n.translation = glm::vec3(float(src.translation[0]), float(src.translation[1]), float(src.translation[2]));
                if (src.scale.size() == 3) n.scale = glm::vec3(float(src.scale[0]), float(src.scale[1]), float(src.scale[2]));
                if (src.rotation.size() == 4) {
                    glm::dvec4 q(src.rotation[0], src.rotation[1], src.rotation[2], src.rotation[3]);
                    double len = glm::length(q);
                    if (!(len > 1e-12)) {
                        warn("nodes[" + std::to_string(i) + "].rotation is a zero quaternion; identity used");
                    } else {
                        if (std::abs(len - 1.0) > 1e-3)
                            warn("nodes[" + std::to_string(i) + "].rotation is not unit length; normalised");
                        q /= len;
                        n.rotation = glm::quat(float(q.w), float(q.x), float(q.y), float(q.z));
                    }
                }
            }
            if (src.skin >= 0) hasSkin_ = true;
        }
        for (std::size_t i = 0; i < scene_.nodes.size(); ++i)
            for (int c : scene_.nodes[i].children) scene_.nodes[std::size_t(c)].parent = int(i);

        int sceneIndex = model_.defaultScene >= 0 ? model_.defaultScene : (model_.scenes.empty() ? -1 : 0);
        if (sceneIndex >= 0) {
            scene_.rootNodes = model_.scenes[std::size_t(sceneIndex)].nodes;
        } else {
            for (std::size_t i = 0; i < scene_.nodes.size(); ++i)
                if (scene_.nodes[i].parent < 0) scene_.rootNodes.push_back(int(i));
        }
        // World transforms at rest, parents before children; only the displayed scene.
        world_.assign(scene_.nodes.size(), glm::mat4(1.f));
        reachable_.assign(scene_.nodes.size(), 0);
        std::vector<int> stack(scene_.rootNodes.rbegin(), scene_.rootNodes.rend());
        for (int r : scene_.rootNodes) world_[std::size_t(r)] = localFromNodeRest(scene_.nodes[std::size_t(r)]);
        while (!stack.empty()) {
            int n = stack.back();
            stack.pop_back();
            if (reachable_[std::size_t(n)]) continue;  // a root listed twice
            reachable_[std::size_t(n)] = 1;
            order_.push_back(n);
            const auto& node = scene_.nodes[std::size_t(n)];
            for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
                world_[std::size_t(*it)] = world_[std::size_t(n)] * localFromNodeRest(scene_.nodes[std::size_t(*it)]);
                stack.push_back(*it);
            }
        }
        std::sort(order_.begin(), order_.end());
        if (hasSkin_) warn("skins are not supported: skinned meshes are drawn unskinned at their rest pose");
    }

    // ---- materials and textures

    glm::mat3 uvTransform(const tinygltf::ExtensionMap& ext, int& texCoord) const {
        auto it = ext.find("KHR_texture_transform");
        if (it == ext.end()) return glm::mat3(1.f);
        const tinygltf::Value& t = it->second;
        auto num = [](const tinygltf::Value& v, double def) { return v.IsNumber() ? v.GetNumberAsDouble() : def; };
        glm::vec2 offset(0.f), scale(1.f);
        if (t.Has("offset")) offset = glm::vec2(float(num(t.Get("offset").Get(0), 0)), float(num(t.Get("offset").Get(1), 0)));
        if (t.Has("scale")) scale = glm::vec2(float(num(t.Get("scale").Get(0), 1)), float(num(t.Get("scale").Get(1), 1)));
        float rotation = float(num(t.Get("rotation"), 0));
        if (t.Has("texCoord") && t.Get("texCoord").IsNumber()) texCoord = t.Get("texCoord").GetNumberAsInt();
        // KHR_texture_transform: T * R * S, column-major as in the extension's GLSL.
        float c = std::cos(rotation), s = std::sin(rotation);
        glm::mat3 T(1, 0, 0, 0, 1, 0, offset.x, offset.y, 1);
        glm::mat3 R(c, -s, 0, s, c, 0, 0, 0, 1);
        glm::mat3 S(scale.x, 0, 0, 0, scale.y, 0, 0, 0, 1);
        return T * R * S;
    }

    int sceneTexture(int gltfTexture, const std::string& path) {
        const auto& t = model_.textures[std::size_t(gltfTexture)];
        // glTF textures with the same image and sampler become one Scene texture.
        const auto key = std::make_pair(t.source, t.sampler);
        if (auto it = textureMap_.find(key); it != textureMap_.end()) return it->second;
        int result = -1;
        if (t.source < 0) {
            warn(path + ": textures[" + std::to_string(gltfTexture) +
                 "] has no source image we can decode (extension-only images are not supported); ignored");
        } else {
            auto& img = model_.images[std::size_t(t.source)];
            Texture tex;
            tex.name = !img.name.empty() ? img.name : (!img.uri.empty() ? img.uri : "images[" + std::to_string(t.source) + "]");
            tex.width = img.width;
            tex.height = img.height;
            // Several glTF textures may share an image (with different samplers).
            if (auto prev = imageTexture_.find(t.source); prev != imageTexture_.end()) {
                tex.rgba8 = scene_.textures[std::size_t(prev->second)].rgba8;
            } else {
                if (img.width <= 0 || img.height <= 0 ||
                    img.image.size() != std::size_t(img.width) * std::size_t(img.height) * 4)
                    failAt("images[" + std::to_string(t.source) + "]", "image was not decoded");
                tex.rgba8 = std::move(img.image);
                imageTexture_[t.source] = int(scene_.textures.size());
            }
            if (t.sampler >= 0) {
                const auto& s = model_.samplers[std::size_t(t.sampler)];
                std::string sp = "samplers[" + std::to_string(t.sampler) + "]";
                auto pick = [&](int value, std::initializer_list<int> allowed, int& dst, const char* what) {
                    if (value < 0) return;  // absent: keep the default
                    if (std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
                        warn(sp + "." + what + " " + std::to_string(value) + " is not a valid value; default used");
                        return;
                    }
                    dst = value;
                };
                pick(s.wrapS, {33071, 33648, 10497}, tex.wrapS, "wrapS");
                pick(s.wrapT, {33071, 33648, 10497}, tex.wrapT, "wrapT");
                pick(s.minFilter, {9728, 9729, 9984, 9985, 9986, 9987}, tex.minFilter, "minFilter");
                pick(s.magFilter, {9728, 9729}, tex.magFilter, "magFilter");
            }
            result = int(scene_.textures.size());
            scene_.textures.push_back(std::move(tex));
        }
        textureMap_[key] = result;
        return result;
    }

    TextureRef textureRef(int index, int texCoord, const tinygltf::ExtensionMap& ext, const std::string& path) {
        TextureRef ref;
        if (index < 0) return ref;
        ref.texCoord = texCoord;
        ref.uvFromTexCoord = uvTransform(ext, ref.texCoord);
        if (ref.texCoord > 1) {
            warn(path + " uses TEXCOORD_" + std::to_string(ref.texCoord) + "; only TEXCOORD_0 and TEXCOORD_1 are supported, texture ignored");
            return TextureRef{};
        }
        ref.texture = sceneTexture(index, path);
        return ref;
    }

    void buildMaterials() {
        for (std::size_t i = 0; i < model_.materials.size(); ++i) {
            const auto& src = model_.materials[i];
            std::string p = "materials[" + std::to_string(i) + "]";
            Material m;
            m.name = src.name;
            const auto& pbr = src.pbrMetallicRoughness;
            if (pbr.baseColorFactor.size() == 4)
                m.baseColorFactor = glm::vec4(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                                              float(pbr.baseColorFactor[2]), float(pbr.baseColorFactor[3]));
            m.baseColorTexture = textureRef(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                            pbr.baseColorTexture.extensions, p + ".pbrMetallicRoughness.baseColorTexture");
            float strength = 1.f;
            if (auto it = src.extensions.find("KHR_materials_emissive_strength"); it != src.extensions.end()) {
                const auto& v = it->second.Get("emissiveStrength");
                if (v.IsNumber()) strength = float(v.GetNumberAsDouble());
                if (strength < 0.f) {
                    warn(p + ".extensions.KHR_materials_emissive_strength.emissiveStrength is negative; 0 used");
                    strength = 0.f;
                }
            }
            if (src.emissiveFactor.size() == 3)
                m.emissiveFactor = glm::vec3(float(src.emissiveFactor[0]), float(src.emissiveFactor[1]),
                                             float(src.emissiveFactor[2])) * strength;
            m.emissiveTexture = textureRef(src.emissiveTexture.index, src.emissiveTexture.texCoord,
                                           src.emissiveTexture.extensions, p + ".emissiveTexture");
            m.normalTexture = textureRef(src.normalTexture.index, src.normalTexture.texCoord,
                                         src.normalTexture.extensions, p + ".normalTexture");
            m.normalTexture.scale = float(src.normalTexture.scale);
            m.unlit = src.extensions.count("KHR_materials_unlit") > 0;
            m.doubleSided = src.doubleSided;
            if (src.alphaMode == "MASK") m.alphaMode = AlphaMode::Mask;
            else if (src.alphaMode == "BLEND") m.alphaMode = AlphaMode::Blend;
            else if (src.alphaMode != "OPAQUE" && !src.alphaMode.empty())
                warn(p + ".alphaMode " + inQuotes(src.alphaMode) + " is unknown; OPAQUE used");
            m.alphaCutoff = float(src.alphaCutoff);
            if (m.alphaCutoff < 0.f) {
                warn(p + ".alphaCutoff is negative; 0 used");
                m.alphaCutoff = 0.f;
            }
            scene_.materials.push_back(std::move(m));
        }
    }

    // ---- geometry

    DracoDecoded decodeDraco(int m, int p, const DracoPrimitive& d) const {
        const auto& prim = model_.meshes[std::size_t(m)].primitives[std::size_t(p)];
        const std::string path = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) +
                                 "].extensions.KHR_draco_mesh_compression";
        const auto& view = model_.bufferViews[std::size_t(d.bufferView)];
        const std::uint8_t* bytes = viewBytes(d.bufferView, 0, view.byteLength, path + ".bufferView");
        draco::DecoderBuffer buffer;
        buffer.Init(reinterpret_cast<const char*>(bytes), view.byteLength);
        auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
        if (!type.ok()) failAt(path, "corrupt Draco data: " + type.status().error_msg_string());
        if (type.value() != draco::TRIANGULAR_MESH) failAt(path, "the Draco data is not a triangle mesh");
        draco::Decoder decoder;
        auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
        if (!decoded.ok()) failAt(path, "corrupt Draco data: " + decoded.status().error_msg_string());
        const std::unique_ptr<draco::Mesh>& mesh = decoded.value();
        if (!mesh) failAt(path, "corrupt Draco data: no mesh decoded");

        DracoDecoded out;
        out.points = mesh->num_points();
        for (const auto& [name, id] : d.attributeIds) {
            bool used = name == "POSITION" || name == "NORMAL" || name == "TANGENT" || name == "TEXCOORD_0" ||
                        name == "TEXCOORD_1";
            if (!used) continue;
            const std::string ap = path + ".attributes." + name;
            const draco::PointAttribute* attr = mesh->GetAttributeByUniqueId(std::uint32_t(id));
            if (!attr) failAt(ap, "Draco attribute id " + std::to_string(id) + " is not in the Draco data");
            int acc = prim.attributes.at(name);
            const auto& a = model_.accessors[std::size_t(acc)];
            int comps = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
            if (attr->num_components() != comps)
                failAt(ap, "Draco attribute has " + std::to_string(int(attr->num_components())) +
                               " components but accessors[" + std::to_string(acc) + "] is " + typeName(a.type));
            if (a.count != out.points)
                failAt(ap, "Draco data decodes to " + std::to_string(out.points) + " vertices but accessors[" +
                               std::to_string(acc) + "].count is " + std::to_string(a.count));
            std::vector<float> values(out.points * std::size_t(comps));
            for (draco::PointIndex i(0); i < mesh->num_points(); ++i) {
                if (!attr->ConvertValue<float>(attr->mapped_index(i), std::int8_t(comps),
                                               values.data() + std::size_t(i.value()) * std::size_t(comps)))
                    failAt(ap, "Draco attribute value " + std::to_string(i.value()) + " cannot be converted");
            }
            // Integer Draco data the accessor calls normalized but Draco does not: normalise here.
            if (a.normalized && !attr->normalized() && attr->data_type() != draco::DT_FLOAT32 &&
                attr->data_type() != draco::DT_FLOAT64) {
                double maxValue = 1.0;
                switch (attr->data_type()) {
                    case draco::DT_INT8: maxValue = 127; break;
                    case draco::DT_UINT8: maxValue = 255; break;
                    case draco::DT_INT16: maxValue = 32767; break;
                    case draco::DT_UINT16: maxValue = 65535; break;
                    default: maxValue = 4294967295.0; break;
                }
                for (float& v : values) v = float(std::max(double(v) / maxValue, -1.0));
            }
            out.attributes[name] = std::move(values);
        }
        out.indices.resize(std::size_t(mesh->num_faces()) * 3);
        for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
            const auto& face = mesh->face(f);
            for (int k = 0; k < 3; ++k) out.indices[std::size_t(f.value()) * 3 + std::size_t(k)] = face[k].value();
        }
        if (d.indicesAccessor >= 0 && model_.accessors[std::size_t(d.indicesAccessor)].count != out.indices.size())
            failAt(path, "Draco data decodes to " + std::to_string(out.indices.size()) + " indices but accessors[" +
                             std::to_string(d.indicesAccessor) + "].count is " +
                             std::to_string(model_.accessors[std::size_t(d.indicesAccessor)].count));
        return out;
    }

    static const TypeRule& ruleFor(const std::string& name, bool quantization) {
        using C = int;
        constexpr C B = TINYGLTF_COMPONENT_TYPE_BYTE, UB = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                    S = TINYGLTF_COMPONENT_TYPE_SHORT, US = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        static const TypeRule position{TINYGLTF_TYPE_VEC3, true, {}, {}};
        static const TypeRule normal{TINYGLTF_TYPE_VEC3, true, {}, {}};
        static const TypeRule tangent{TINYGLTF_TYPE_VEC4, true, {}, {}};
        static const TypeRule texcoord{TINYGLTF_TYPE_VEC2, true, {UB, US}, {}};
        // KHR_mesh_quantization widens the allowed types.
        static const TypeRule qPosition{TINYGLTF_TYPE_VEC3, true, {B, UB, S, US}, {B, UB, S, US}};
        static const TypeRule qNormal{TINYGLTF_TYPE_VEC3, true, {B, S}, {}};
        static const TypeRule qTangent{TINYGLTF_TYPE_VEC4, true, {B, S}, {}};
        static const TypeRule qTexcoord{TINYGLTF_TYPE_VEC2, true, {B, UB, S, US}, {B, UB, S, US}};
        if (name == "POSITION") return quantization ? qPosition : position;
        if (name == "NORMAL") return quantization ? qNormal : normal;
        if (name == "TANGENT") return quantization ? qTangent : tangent;
        return quantization ? qTexcoord : texcoord;
    }

    LocalPrimitive buildLocal(int m, int p) {
        const auto& mesh = model_.meshes[std::size_t(m)];
        const auto& prim = mesh.primitives[std::size_t(p)];
        const std::string path = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
        LocalPrimitive out;
        static const char* modeNames[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
        if (prim.mode >= 0 && prim.mode <= 3) {
            warn(path + ": mode " + modeNames[prim.mode] + " is not drawn (triangles only); primitive skipped");
            return out;
        }
        if (prim.mode < 4 || prim.mode > 6) failAt(path + ".mode", "unknown primitive mode " + std::to_string(prim.mode));
        if (!prim.targets.empty()) hasMorphTargets_ = true;

        const auto& draco = prep_.draco[std::size_t(m)][std::size_t(p)];
        std::optional<DracoDecoded> decoded;
        if (draco) decoded = decodeDraco(m, p, *draco);
        const std::string dracoPath = path + ".extensions.KHR_draco_mesh_compression";

        if (!prim.attributes.count("POSITION")) {
            warn(path + " has no POSITION; primitive skipped");
            return out;
        }
        // Attribute values as floats and the path that names them in messages.
        auto attribute = [&](const std::string& name, std::string& where) -> std::optional<std::vector<float>> {
            auto it = prim.attributes.find(name);
            if (it == prim.attributes.end()) return std::nullopt;
            checkRule(it->second, ruleFor(name, prep_.quantization), path + ".attributes." + name);
            if (decoded && decoded->attributes.count(name)) {
                where = dracoPath + ".attributes." + name;
                return std::move(decoded->attributes[name]);
            }
            if (draco && model_.accessors[std::size_t(it->second)].count != decoded->points)
                failAt(path + ".attributes." + name,
                       "has " + std::to_string(model_.accessors[std::size_t(it->second)].count) +
                           " elements but the Draco data decodes to " + std::to_string(decoded->points) + " vertices");
            where = "accessors[" + std::to_string(it->second) + "]";
            return readFloats(it->second);
        };

        std::string posWhere;
        std::vector<float> pos = *attribute("POSITION", posWhere);
        const std::size_t n = pos.size() / 3;
        out.positions.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            out.positions[i] = glm::vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
            if (!isFinite(out.positions[i]))
                failAt(posWhere, "POSITION of vertex " + std::to_string(i) + " is not finite (used by " + path + ")");
        }
        auto sameCount = [&](const std::string& name, std::size_t count) {
            if (count != n)
                failAt(path + ".attributes." + name, "has " + std::to_string(count) + " elements but POSITION has " +
                                                         std::to_string(n));
        };
        std::string where;
        if (auto v = attribute("NORMAL", where)) {
            sameCount("NORMAL", v->size() / 3);
            out.normals.resize(n);
            bool bad = false;
            for (std::size_t i = 0; i < n; ++i) {
                glm::vec3 nv((*v)[3 * i], (*v)[3 * i + 1], (*v)[3 * i + 2]);
                float len = glm::length(nv);
                if (!isFinite(nv) || !(len > 1e-20f) || !std::isfinite(len)) {
                    bad = true;
                    break;
                }
                out.normals[i] = nv / len;
            }
            if (bad) {
                warn(path + ": NORMAL holds non-finite or zero vectors; normals regenerated");
                out.normals.clear();
            }
        }
        for (int set = 0; set < 2; ++set) {
            std::string name = "TEXCOORD_" + std::to_string(set);
            auto v = attribute(name, where);
            if (!v) continue;
            sameCount(name, v->size() / 2);
            auto& uv = set == 0 ? out.uv0 : out.uv1;
            uv.resize(n);
            bool repaired = false;
            for (std::size_t i = 0; i < n; ++i) {
                uv[i] = glm::vec2((*v)[2 * i], (*v)[2 * i + 1]);
                if (!isFinite(uv[i])) {
                    uv[i] = glm::vec2(0.f);
                    repaired = true;
                }
            }
            if (repaired) warn(path + ": " + name + " holds non-finite values; replaced by 0");
        }
        if (auto v = attribute("TANGENT", where)) {
            sameCount("TANGENT", v->size() / 4);
            out.tangents.resize(n);
            bool bad = false;
            for (std::size_t i = 0; i < n && !bad; ++i) {
                glm::vec4 t((*v)[4 * i], (*v)[4 * i + 1], (*v)[4 * i + 2], (*v)[4 * i + 3]);
                if (!isFinite(t) || !(glm::length(glm::vec3(t)) > 1e-20f)) bad = true;
                out.tangents[i] = t;
            }
            if (bad) {
                warn(path + ": TANGENT holds non-finite or zero vectors; tangents dropped");
                out.tangents.clear();
            }
        }

        // Triangle list.
        std::vector<std::uint32_t> idx;
        std::string idxPath;
        if (decoded) {
            idx = std::move(decoded->indices);
            idxPath = dracoPath;
        } else if (prim.indices >= 0) {
            idxPath = path + ".indices";
            idx = readIndices(prim.indices, idxPath);
        } else {
            idxPath = path + ".attributes.POSITION";
            idx = iota(n);
        }
        for (std::size_t i = 0; i < idx.size(); ++i)
            if (idx[i] >= n)
                failAt(idxPath, "index " + std::to_string(idx[i]) + " at position " + std::to_string(i) +
                                    " is out of range (the primitive has " + std::to_string(n) + " vertices)");
        if (decoded || prim.mode == TINYGLTF_MODE_TRIANGLES) {
            if (idx.size() % 3 != 0)
                failAt(idxPath, std::to_string(idx.size()) + " indices is not a multiple of 3 for TRIANGLES");
            out.indices = std::move(idx);
        } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            out.indices = triangleListFromStrip(idx);
        } else {
            out.indices = triangleListFromFan(idx);
        }
        if (out.indices.empty()) {
            warn(path + " has no triangles; primitive skipped");
            return out;
        }

        if (out.normals.empty()) {
            if (!prim.attributes.count("NORMAL")) ++generatedNormals_;
            out.normals = generateSmoothNormals(out.positions, out.indices);
        }
        // Tangents are needed only by normal maps; generate them in the normal map's UV frame.
        const Material* material =
            prim.material >= 0 ? &scene_.materials[std::size_t(prim.material)] : nullptr;
        if (out.tangents.empty() && material && material->normalTexture.valid()) {
            const auto& ref = material->normalTexture;
            const auto& uvSrc = ref.texCoord == 0 ? out.uv0 : out.uv1;
            std::vector<glm::vec2> uv(uvSrc.size());
            for (std::size_t i = 0; i < uv.size(); ++i) uv[i] = glm::vec2(ref.uvFromTexCoord * glm::vec3(uvSrc[i], 1.f));
            if (uv.empty())
                warn(path + ": the normal map uses TEXCOORD_" + std::to_string(ref.texCoord) +
                     ", which the primitive lacks; tangents are arbitrary");
            out.tangents = generateTangents(out.positions, out.normals, uv, out.indices);
        } else if (!out.tangents.empty()) {
            for (std::size_t i = 0; i < n; ++i) out.tangents[i] = orthonormalizeTangent(out.normals[i], out.tangents[i]);
        }
        out.valid = true;
        return out;
    }

    void buildGeometry() {
        std::map<std::pair<int, int>, LocalPrimitive> cache;
        for (int nodeIndex : order_) {
            const Node& node = scene_.nodes[std::size_t(nodeIndex)];
            if (node.mesh < 0) continue;
            const auto& mesh = model_.meshes[std::size_t(node.mesh)];
            const glm::mat4& world = world_[std::size_t(nodeIndex)];
            const glm::mat3 linear(world);
            const float det = glm::determinant(linear);
            const bool singular = !(std::abs(det) > 0.f) || !std::isfinite(det);
            const glm::mat3 normalMatrix = singular ? glm::mat3(1.f) : glm::inverseTranspose(linear);
            for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
                auto key = std::make_pair(node.mesh, int(p));
                auto it = cache.find(key);
                if (it == cache.end()) it = cache.emplace(key, buildLocal(node.mesh, int(p))).first;
                const LocalPrimitive& local = it->second;
                if (!local.valid) continue;
                std::string path = "meshes[" + std::to_string(node.mesh) + "].primitives[" + std::to_string(p) + "]";

                Primitive prim;
                prim.name = "mesh " + (mesh.name.empty() ? std::to_string(node.mesh) : inQuotes(mesh.name)) +
                            " primitive " + std::to_string(p);
                prim.mesh = node.mesh;
                prim.node = nodeIndex;
                prim.material = mesh.primitives[p].material;
                const std::size_t n = local.positions.size();
                prim.positions.resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    glm::vec3 w = glm::vec3(world * glm::vec4(local.positions[i], 1.f));
                    if (!isFinite(w))
                        failAt("nodes[" + std::to_string(nodeIndex) + "]",
                               "the node transform makes vertex " + std::to_string(i) + " of " + path + " non-finite");
                    prim.positions[i] = w;
                    prim.bounds.extend(w);
                }
                prim.indices = local.indices;
                // A mirroring transform turns counter-clockwise triangles clockwise.
                if (det < 0.f) flipWinding(prim.indices);
                bool normalsOk = !singular;
                if (normalsOk) {
                    prim.normals.resize(n);
                    for (std::size_t i = 0; i < n && normalsOk; ++i) {
                        glm::vec3 v = normalMatrix * local.normals[i];
                        float len = glm::length(v);
                        normalsOk = isFinite(v) && len > 1e-30f && std::isfinite(len);
                        prim.normals[i] = v / len;
                    }
                }
                if (!normalsOk) {
                    warn(path + " on nodes[" + std::to_string(nodeIndex) +
                         "]: the node transform is singular; normals regenerated in world space");
                    prim.normals = generateSmoothNormals(prim.positions, prim.indices);
                }
                if (!local.tangents.empty()) {
                    prim.tangents.resize(n);
                    float handedness = det < 0.f ? -1.f : 1.f;
                    for (std::size_t i = 0; i < n; ++i) {
                        glm::vec3 t = linear * glm::vec3(local.tangents[i]);
                        prim.tangents[i] = orthonormalizeTangent(prim.normals[i], glm::vec4(t, local.tangents[i].w * handedness));
                    }
                }
                prim.uv0 = local.uv0;
                prim.uv1 = local.uv1;
                scene_.bounds.extend(prim.bounds);
                scene_.primitives.push_back(std::move(prim));
            }
        }
        if (hasMorphTargets_) warn("morph targets are not supported: meshes are drawn with their base shape");
    }

    // ---- lights and cameras

    void buildLightsAndCameras() {
        std::vector<char> lightUsed(model_.lights.size(), 0);
        for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
            const auto& src = model_.nodes[i];
            auto ext = src.extensions.find("KHR_lights_punctual");
            if (ext != src.extensions.end()) {
                int li = ext->second.Get("light").GetNumberAsInt();
                lightUsed[std::size_t(li)] = 1;
                if (reachable_[i]) {
                    scene_.nodes[i].light = int(scene_.lights.size());
                    scene_.lights.push_back(makeLight(li, int(i)));
                }
            }
            if (src.camera >= 0 && reachable_[i]) {
                scene_.nodes[i].camera = int(scene_.cameras.size());
                scene_.cameras.push_back(makeCamera(src.camera, int(i)));
            }
        }
        for (std::size_t l = 0; l < lightUsed.size(); ++l)
            if (!lightUsed[l])
                warn("extensions.KHR_lights_punctual.lights[" + std::to_string(l) + "] is on no node; ignored");
    }

    Light makeLight(int index, int node) {
        const auto& src = model_.lights[std::size_t(index)];
        std::string p = "extensions.KHR_lights_punctual.lights[" + std::to_string(index) + "]";
        Light l;
        l.name = src.name.empty() ? "light " + std::to_string(index) : src.name;
        l.node = node;
        l.type = src.type == "spot" ? LightType::Spot : (src.type == "directional" ? LightType::Directional : LightType::Point);
        if (src.color.size() == 3) l.color = glm::vec3(float(src.color[0]), float(src.color[1]), float(src.color[2]));
        if (glm::any(glm::lessThan(l.color, glm::vec3(0.f)))) {
            warn(p + ".color has negative components; clamped to 0");
            l.color = glm::max(l.color, glm::vec3(0.f));
        }
        l.intensity = float(src.intensity);
        if (l.intensity < 0.f) {
            warn(p + ".intensity is negative; 0 used");
            l.intensity = 0.f;
        }
        l.range = float(src.range);
        if (l.range < 0.f) {
            warn(p + ".range is negative; infinite range used");
            l.range = 0.f;
        }
        if (l.type == LightType::Directional) l.range = 0.f;
        if (l.type == LightType::Spot) {
            float inner = float(src.spot.innerConeAngle), outer = float(src.spot.outerConeAngle);
            const float halfPi = float(kPi / 2);
            if (!(outer > 0.f) || outer > halfPi) {
                warn(p + ".spot.outerConeAngle " + std::to_string(outer) + " is outside (0, pi/2]; clamped");
                outer = std::clamp(outer, 1e-4f, halfPi);
            }
            if (inner < 0.f || inner >= outer) {
                warn(p + ".spot.innerConeAngle " + std::to_string(inner) + " is outside [0, outerConeAngle); clamped");
                inner = std::clamp(inner, 0.f, outer * 0.999f);
            }
            l.innerConeRad = inner;
            l.outerConeRad = outer;
        }
        return l;
    }

    Camera makeCamera(int index, int node) {
        const auto& src = model_.cameras[std::size_t(index)];
        std::string p = "cameras[" + std::to_string(index) + "]";
        Camera c;
        c.name = src.name.empty() ? "camera " + std::to_string(index) : src.name;
        c.node = node;
        c.perspective = src.type == "perspective";
        if (c.perspective) {
            const auto& s = src.perspective;
            if (!(s.yfov > 0.0) || s.yfov >= kPi) failAt(p + ".perspective.yfov", "must be in (0, pi)");
            if (!(s.znear > 0.0)) failAt(p + ".perspective.znear", "must be positive");
            if (s.zfar != 0.0 && !(s.zfar > s.znear)) failAt(p + ".perspective.zfar", "must be greater than znear");
            if (s.aspectRatio < 0.0) failAt(p + ".perspective.aspectRatio", "must be positive");
            c.yfovRad = float(s.yfov);
            c.aspect = float(s.aspectRatio);
            c.znear = float(s.znear);
            c.zfar = float(s.zfar);  // 0 when absent: infinite
        } else {
            const auto& s = src.orthographic;
            if (s.xmag == 0.0 || s.ymag == 0.0) failAt(p + ".orthographic", "xmag and ymag must not be zero");
            if (s.znear < 0.0) failAt(p + ".orthographic.znear", "must not be negative");
            if (!(s.zfar > s.znear)) failAt(p + ".orthographic.zfar", "must be greater than znear");
            c.xmag = float(s.xmag);
            c.ymag = float(s.ymag);
            c.znear = float(s.znear);
            c.zfar = float(s.zfar);
        }
        return c;
    }

    // ---- animations

    void buildAnimations() {
        std::set<int> animatedNodes;
        for (std::size_t a = 0; a < model_.animations.size(); ++a) {
            const auto& src = model_.animations[a];
            std::string p = "animations[" + std::to_string(a) + "]";
            Animation anim;
            anim.name = src.name.empty() ? "animation " + std::to_string(a) : src.name;
            anim.samplers.resize(src.samplers.size());
            std::vector<int> samplerPath(src.samplers.size(), -1);  // path that decides how a sampler is read
            int skippedWeights = 0;
            for (std::size_t c = 0; c < src.channels.size(); ++c) {
                const auto& ch = src.channels[c];
                std::string cp = p + ".channels[" + std::to_string(c) + "]";
                if (ch.target_node < 0) continue;  // no target: nothing to animate (the spec allows this)
                AnimationPath path;
                if (ch.target_path == "translation") path = AnimationPath::Translation;
                else if (ch.target_path == "rotation") path = AnimationPath::Rotation;
                else if (ch.target_path == "scale") path = AnimationPath::Scale;
                else if (ch.target_path == "weights") { ++skippedWeights; continue; }
                else failAt(cp + ".target.path", "unknown animation path " + inQuotes(ch.target_path));
                if (scene_.nodes[std::size_t(ch.target_node)].hasMatrix) {
                    warn(cp + " animates nodes[" + std::to_string(ch.target_node) +
                         "], which has a matrix (glTF forbids this); channel ignored");
                    continue;
                }
                int& sp = samplerPath[std::size_t(ch.sampler)];
                if (sp < 0) {
                    sp = int(path);
                    anim.samplers[std::size_t(ch.sampler)] = readSampler(src.samplers[std::size_t(ch.sampler)], path,
                                                                         p + ".samplers[" + std::to_string(ch.sampler) + "]");
                } else if ((sp == int(AnimationPath::Rotation)) != (path == AnimationPath::Rotation)) {
                    failAt(cp, "shares a sampler with a channel of another value type");
                }
                anim.channels.push_back(AnimationChannel{ch.sampler, ch.target_node, path});
                animatedNodes.insert(ch.target_node);
            }
            if (skippedWeights > 0)
                warn(p + ": " + std::to_string(skippedWeights) +
                     " morph-target weights channel(s) skipped (morph targets are not supported)");
            for (const auto& s : anim.samplers)
                if (!s.timesSec.empty()) anim.durationSec = std::max(anim.durationSec, s.timesSec.back());
            scene_.animations.push_back(std::move(anim));
        }
        // Geometry is baked at rest: say so once if an animation moves a mesh.
        int movedMeshNodes = 0;
        std::string example;
        std::vector<char> seen(scene_.nodes.size(), 0);
        std::vector<int> stack(animatedNodes.begin(), animatedNodes.end());
        while (!stack.empty()) {
            int n = stack.back();
            stack.pop_back();
            if (seen[std::size_t(n)]) continue;
            seen[std::size_t(n)] = 1;
            const Node& node = scene_.nodes[std::size_t(n)];
            if (node.mesh >= 0 && reachable_[std::size_t(n)]) {
                ++movedMeshNodes;
                if (example.empty()) example = node.name.empty() ? "nodes[" + std::to_string(n) + "]" : inQuotes(node.name);
            }
            for (int c : node.children) stack.push_back(c);
        }
        if (movedMeshNodes > 0)
            warn("animations move " + std::to_string(movedMeshNodes) + " node(s) with meshes (e.g. " + example +
                 "); geometry is static and is rendered at its rest pose (animations drive only lights and cameras)");
    }

    AnimationSampler readSampler(const tinygltf::AnimationSampler& src, AnimationPath path, const std::string& p) {
        AnimationSampler s;
        if (src.interpolation == "STEP") s.interpolation = Interpolation::Step;
        else if (src.interpolation == "CUBICSPLINE") s.interpolation = Interpolation::CubicSpline;
        else s.interpolation = Interpolation::Linear;
        static const TypeRule timeRule{TINYGLTF_TYPE_SCALAR, true, {}, {}};
        checkRule(src.input, timeRule, p + ".input");
        s.timesSec = readFloats(src.input);
        for (std::size_t i = 0; i < s.timesSec.size(); ++i) {
            if (!std::isfinite(s.timesSec[i]) || s.timesSec[i] < 0.f)
                failAt(p + ".input", "key time " + std::to_string(i) + " is negative or not finite");
            if (i > 0 && s.timesSec[i] < s.timesSec[i - 1])
                failAt(p + ".input", "key times decrease at key " + std::to_string(i));
        }
        using C = int;
        constexpr C B = TINYGLTF_COMPONENT_TYPE_BYTE, UB = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                    S = TINYGLTF_COMPONENT_TYPE_SHORT, US = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        static const TypeRule vec3Rule{TINYGLTF_TYPE_VEC3, true, {}, {}};
        static const TypeRule rotationRule{TINYGLTF_TYPE_VEC4, true, {B, UB, S, US}, {}};
        const bool rotation = path == AnimationPath::Rotation;
        checkRule(src.output, rotation ? rotationRule : vec3Rule, p + ".output");
        std::vector<float> v = readFloats(src.output);
        const std::size_t comps = rotation ? 4 : 3;
        const std::size_t keys = s.timesSec.size();
        const std::size_t perKey = s.interpolation == Interpolation::CubicSpline ? 3 : 1;
        if (v.size() / comps != keys * perKey)
            failAt(p + ".output", std::to_string(v.size() / comps) + " values for " + std::to_string(keys) + " keys (" +
                                      (perKey == 3 ? "CUBICSPLINE needs 3 per key" : "needs 1 per key") + ")");
        s.values.resize(v.size() / comps);
        for (std::size_t i = 0; i < s.values.size(); ++i) {
            glm::vec4 value(v[comps * i], v[comps * i + 1], v[comps * i + 2], rotation ? v[comps * i + 3] : 0.f);
            if (!isFinite(value)) failAt(p + ".output", "value " + std::to_string(i) + " is not finite");
            s.values[i] = value;
        }
        return s;
    }

    const std::string& file_;
    const Prepared& prep_;
    tinygltf::Model& model_;
    Scene& scene_;
    std::vector<glm::mat4> world_;
    std::vector<char> reachable_;
    std::vector<int> order_;  // reachable nodes, by index
    std::map<std::pair<int, int>, int> textureMap_;  // (glTF image, sampler) -> Scene::textures
    std::map<int, int> imageTexture_;  // glTF image -> first Scene::textures using its pixels
    int generatedNormals_ = 0;
    bool hasSkin_ = false, hasMorphTargets_ = false;
};

Scene loadContainer(const std::vector<std::uint8_t>& bytes, Container c) {
    Json doc = parseJson(c);
    Prepared prep = JsonChecker(c, doc).run();

    tinygltf::TinyGLTF loader;
    ImageDecodeContext imageCtx;
    imageCtx.needed = &prep.imageNeeded;
    loader.SetImageLoader(&loadMaterialImage, &imageCtx);
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    if (prep.hasDraco || c.jsonTrimmed) {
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

    Scene scene;
    SceneBuilder(c.file, prep, model, scene).build();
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
    std::error_code ec;
    if (!fs::exists(path, ec)) fail(path, "", "file not found");
    if (!fs::is_regular_file(path, ec)) fail(path, "", "not a regular file");
    std::uint64_t size = fs::file_size(path, ec);
    if (ec) fail(path, "", "cannot read: " + ec.message());
    // GLB lengths are 32-bit, and tinygltf takes sizes as unsigned int.
    if (size > std::numeric_limits<std::uint32_t>::max()) fail(path, "", "file is larger than 4 GiB");
    std::vector<std::uint8_t> bytes(size);
    std::ifstream in(path, std::ios::binary);
    if (!in || !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)))
        fail(path, "", "cannot read the file");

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

glm::mat4 restWorld(const Scene& scene, int node) {
    glm::mat4 m(1.f);
    std::size_t steps = 0;  // bounded: a hand-made Scene could hold a parent cycle
    for (int n = node; n >= 0 && std::size_t(n) < scene.nodes.size() && steps <= scene.nodes.size();
         n = scene.nodes[std::size_t(n)].parent, ++steps)
        m = localFromNodeRest(scene.nodes[std::size_t(n)]) * m;
    return m;
}

std::string named(const std::string& name) { return name.empty() ? "(unnamed)" : inQuotes(name); }

}  // namespace

std::string describeScene(const Scene& scene) {
    std::ostringstream o;
    std::size_t vertices = 0;
    for (const auto& p : scene.primitives) vertices += p.positions.size();
    o << "file: " << scene.sourcePath << "\n";
    o << "nodes: " << scene.nodes.size() << " (" << scene.rootNodes.size() << " root(s) in the displayed scene)\n";
    o << "meshes: " << scene.meshCount << ", primitives drawn: " << scene.primitives.size()
      << ", triangles: " << scene.triangleCount() << ", vertices: " << vertices << "\n";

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
            glm::mat4 w = restWorld(scene, l.node);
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
            glm::mat4 w = restWorld(scene, c.node);
            glm::vec3 dir = glm::vec3(w * glm::vec4(0, 0, -1, 0));
            if (glm::length(dir) > 0.f) dir = glm::normalize(dir);
            o << ", at " << fmt(glm::vec3(w[3])) << ", looking " << fmt(dir);
        }
        o << "\n";
    }

    o << "animations: " << scene.animations.size() << "\n";
    for (std::size_t i = 0; i < scene.animations.size(); ++i) {
        const Animation& a = scene.animations[i];
        o << "  [" << i << "] " << named(a.name) << ": " << a.channels.size() << " channel(s), " << fmt(a.durationSec)
          << " s\n";
    }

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
