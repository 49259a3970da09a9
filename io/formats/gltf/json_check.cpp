// The glTF JSON's checks: every index, size and extension checked before tinygltf reads it
// (parsing it and what tinygltf is handed: io/formats/gltf/json_parse.cpp).
#include "io/formats/gltf/internal.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <set>

namespace vpl::gltf {

namespace {

namespace fs = std::filesystem;

// Accessors without a bufferView are zeros; a cap stops a declared count from
// allocating gigabytes that no data in the file backs.
constexpr std::uint64_t kMaxZeroAccessorElements = 1ull << 24;
// Every buffer is read into memory (and copied once), all together at most this.
constexpr std::uint64_t kMaxBufferBytes = std::uint64_t(1) << 31;

std::string idx(const std::string& base, const char* array, std::size_t i) {
    std::string s = base;
    if (!s.empty()) s += '.';
    return s + array + "[" + std::to_string(i) + "]";
}

// "path.key", or "key" at the root.
std::string field(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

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
        checkSkins();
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
                        const std::string why = name == "EXT_meshopt_compression"
                                                    ? "; this build has no decoder for it (Debian: libmeshoptimizer-dev)"
                                                    : "";
                        failAt(p, "required extension " + inQuotes(name) + " is not supported (supported: " + list +
                                      ")" + why);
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
            prep_.fallbackBuffers.push_back(isMeshoptFallbackBuffer(b) ? 1 : 0);
            std::string uri = stringField(b, "uri", p);
            if (prep_.fallbackBuffers.back()) continue;  // never read: its views decode from their compressed sources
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
            std::optional<MeshoptView> compressed;
            if (meshoptDecoderBuilt())
                compressed = checkMeshoptView(c_.file, v, int(i), p, len, prep_.bufferSizes, prep_.fallbackBuffers);
            if (compressed) prep_.meshopt.push_back(*compressed);
            else if (prep_.fallbackBuffers[std::size_t(buffer)])
                failAt(p, "reads buffers[" + std::to_string(buffer) + "], an EXT_meshopt_compression fallback buffer "
                          "that holds no data" +
                              (meshoptDecoderBuilt() ? std::string(", without a compressed source of its own")
                                                     : std::string(": this build has no EXT_meshopt_compression "
                                                                   "decoder (Debian: libmeshoptimizer-dev)")));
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
                if (const Json* sg = object(*ext, "KHR_materials_pbrSpecularGlossiness", p + ".extensions")) {
                    const std::string sp = p + ".extensions.KHR_materials_pbrSpecularGlossiness";
                    numberArray(*sg, "diffuseFactor", 4, sp);
                    checkTextureInfo(*sg, "diffuseTexture", sp, true);
                    numberArray(*sg, "specularFactor", 3, sp);
                    numberField(*sg, "glossinessFactor", sp);
                    checkTextureInfo(*sg, "specularGlossinessTexture", sp, false);
                }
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

    void checkSkins() {
        const Json& skins = elements("skins");
        for (std::size_t i = 0; i < skins.size(); ++i) {
            const std::string p = idx("", "skins", i);
            const Json& skin = skins[i];
            if (!skin.is_object()) failAt(p, "must be an object");
            indexField(skin, "inverseBindMatrices", count("accessors"), p, "accessors");
            indexField(skin, "skeleton", count("nodes"), p, "nodes");
            const Json* joints = member(skin, "joints");
            if (!joints) failAt(p + ".joints", "is required");
            if (!joints->is_array() || joints->empty()) failAt(p + ".joints", "must be a non-empty array of node indices");
            if (joints->size() > 65536) failAt(p + ".joints", "holds more than 65536 joints");
            for (std::size_t k = 0; k < joints->size(); ++k) {
                const Json& j = (*joints)[k];
                if (!isUInt(j) || j.get<std::uint64_t>() >= count("nodes"))
                    failAt(p + ".joints[" + std::to_string(k) + "]", "must be a node index below " + std::to_string(count("nodes")));
            }
        }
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
                const std::string gp = p + ".extensions.EXT_mesh_gpu_instancing";
                if (const Json* gi = object(*ext, "EXT_mesh_gpu_instancing", p + ".extensions")) {
                    const Json* attrs = object(*gi, "attributes", gp);
                    if (!attrs) failAt(gp + ".attributes", "is required");
                    for (auto it = attrs->begin(); it != attrs->end(); ++it) {
                        checkAttributeAccessor(*attrs, gp + ".attributes", it.key());
                        checkBacked(it.value().get<std::size_t>(), gp + ".attributes." + it.key());
                    }
                }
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

}  // namespace

Prepared checkJson(const Container& c, const Json& doc) { return JsonChecker(c, doc).run(); }

}  // namespace vpl::gltf
