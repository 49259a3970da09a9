#include "io/formats/glb_writer.h"

#include "pipeline/config.h"
#include "pipeline/error.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace vpl {
namespace {

using nlohmann::json;

// Uncompressed attributes are copied from memory as they lie; glTF is little-endian.
static_assert(std::endian::native == std::endian::little, "GLB writer assumes a little-endian host");

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kGlbVersion = 2;
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr int kComponentFloat = 5126;
constexpr int kComponentUint = 5125;
constexpr int kTargetArrayBuffer = 34962;
constexpr int kTargetElementArrayBuffer = 34963;
constexpr int kModeTriangles = 4;
constexpr const char* kDraco = "KHR_draco_mesh_compression";
constexpr const char* kLights = "KHR_lights_punctual";

[[noreturn]] void bad(const std::string& jsonPath, const std::string& message) {
    throw InputError(SourceLoc{"GLB writer", 0, 0, jsonPath}, message);
}

// The float's shortest decimal form as a double, so that the JSON reads
// "0.725" rather than "0.7250000238418579" and parses back to the same float.
double jsonNumber(float f) {
    char buf[64];
    auto end = std::to_chars(buf, buf + sizeof(buf), f).ptr;
    double d = 0;
    std::from_chars(buf, end, d);
    return d;
}

template <int N>
json jsonVec(const glm::vec<N, float>& v) {
    json a = json::array();
    for (int i = 0; i < N; ++i) a.push_back(jsonNumber(v[i]));
    return a;
}

// The BIN chunk being assembled plus the bufferViews that index into it.
struct BinBuilder {
    std::vector<std::uint8_t> bytes;
    json views = json::array();

    // Appends `size` bytes at a 4-byte aligned offset; returns the bufferView index.
    int add(const void* data, std::size_t size, int target) {
        while (bytes.size() % 4) bytes.push_back(0);
        json view = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", size}};
        if (target) view["target"] = target;
        const auto* p = static_cast<const std::uint8_t*>(data);
        bytes.insert(bytes.end(), p, p + size);
        views.push_back(std::move(view));
        return int(views.size()) - 1;
    }
};

void validate(const GlbScene& scene) {
    const auto inRange = [](int i, std::size_t n) { return i >= 0 && std::size_t(i) < n; };
    for (std::size_t i = 0; i < scene.images.size(); ++i) {
        const GlbImage& image = scene.images[i];
        const std::string path = "images[" + std::to_string(i) + "]";
        if (image.bytes.empty()) bad(path, "image '" + image.name + "' has no bytes");
        if (image.mimeType != "image/png" && image.mimeType != "image/jpeg")
            bad(path + ".mimeType", "expected image/png or image/jpeg, got '" + image.mimeType + "'");
    }
    for (std::size_t i = 0; i < scene.textures.size(); ++i)
        if (!inRange(scene.textures[i].image, scene.images.size()))
            bad("textures[" + std::to_string(i) + "].source",
                "image " + std::to_string(scene.textures[i].image) + " of " + std::to_string(scene.images.size()));
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const GlbMaterial& m = scene.materials[i];
        const std::string path = "materials[" + std::to_string(i) + "]";
        const auto checkTexture = [&](int t, const std::string& what) {
            if (t != -1 && !inRange(t, scene.textures.size()))
                bad(path + "." + what, "texture " + std::to_string(t) + " of " + std::to_string(scene.textures.size()));
        };
        checkTexture(m.baseColorTexture, "pbrMetallicRoughness.baseColorTexture.index");
        checkTexture(m.normalTexture, "normalTexture.index");
        if (m.alphaMode == AlphaMode::Mask && !(m.alphaCutoff >= 0.f && std::isfinite(m.alphaCutoff)))
            bad(path + ".alphaCutoff", "must be >= 0 and finite, got " + std::to_string(m.alphaCutoff));
    }
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const GlbMesh& mesh = scene.meshes[m];
        const std::string path = "meshes[" + std::to_string(m) + "]";
        const std::size_t n = mesh.data.positions.size();
        if (n == 0 || mesh.data.indices.empty()) bad(path, "mesh '" + mesh.name + "' has no triangles");
        if (n > std::numeric_limits<std::uint32_t>::max()) bad(path, "too many vertices: " + std::to_string(n));
        if (!mesh.data.normals.empty() && mesh.data.normals.size() != n)
            bad(path + ".normals", std::to_string(mesh.data.normals.size()) + " normals for " +
                                       std::to_string(n) + " positions");
        if (!mesh.data.uvs.empty() && mesh.data.uvs.size() != n)
            bad(path + ".uvs", std::to_string(mesh.data.uvs.size()) + " uvs for " + std::to_string(n) +
                                   " positions");
        if (mesh.data.indices.size() % 3)
            bad(path + ".indices", std::to_string(mesh.data.indices.size()) + " indices is not a multiple of 3");
        for (std::size_t i = 0; i < mesh.data.indices.size(); ++i)
            if (mesh.data.indices[i] >= n)
                bad(path + ".indices[" + std::to_string(i) + "]",
                    "index " + std::to_string(mesh.data.indices[i]) + " >= vertex count " + std::to_string(n));
        if (!(mesh.positionGridM >= 0.f) || !std::isfinite(mesh.positionGridM))
            bad(path + ".positionGridM", "grid step must be >= 0 and finite, got " + std::to_string(mesh.positionGridM));
        if (mesh.material != -1 && !inRange(mesh.material, scene.materials.size()))
            bad(path + ".material", "material " + std::to_string(mesh.material) + " of " +
                                        std::to_string(scene.materials.size()));
    }
    std::vector<int> parent(scene.nodes.size(), -1);
    for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
        const GlbNode& node = scene.nodes[i];
        const std::string path = "nodes[" + std::to_string(i) + "]";
        if (node.mesh != -1 && !inRange(node.mesh, scene.meshes.size()))
            bad(path + ".mesh", "mesh " + std::to_string(node.mesh) + " of " + std::to_string(scene.meshes.size()));
        if (node.light != -1 && !inRange(node.light, scene.lights.size()))
            bad(path + ".light", "light " + std::to_string(node.light) + " of " + std::to_string(scene.lights.size()));
        if (node.camera != -1 && !inRange(node.camera, scene.cameras.size()))
            bad(path + ".camera",
                "camera " + std::to_string(node.camera) + " of " + std::to_string(scene.cameras.size()));
        for (std::size_t c = 0; c < node.children.size(); ++c) {
            const int child = node.children[c];
            const std::string cpath = path + ".children[" + std::to_string(c) + "]";
            if (!inRange(child, scene.nodes.size()))
                bad(cpath, "node " + std::to_string(child) + " of " + std::to_string(scene.nodes.size()));
            if (parent[child] != -1)
                bad(cpath, "node " + std::to_string(child) + " already has parent " + std::to_string(parent[child]));
            parent[child] = int(i);
        }
    }
    for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
        std::size_t steps = 0;
        for (int p = parent[i]; p != -1; p = parent[p])
            if (++steps > scene.nodes.size())
                bad("nodes[" + std::to_string(i) + "]", "node is its own ancestor");
    }
    for (std::size_t r = 0; r < scene.rootNodes.size(); ++r) {
        const int root = scene.rootNodes[r];
        const std::string path = "scenes[0].nodes[" + std::to_string(r) + "]";
        if (!inRange(root, scene.nodes.size()))
            bad(path, "node " + std::to_string(root) + " of " + std::to_string(scene.nodes.size()));
        if (parent[root] != -1) bad(path, "root node " + std::to_string(root) + " is a child of " + std::to_string(parent[root]));
    }
}

json accessor(int componentType, std::size_t count, const char* type) {
    return {{"componentType", componentType}, {"count", count}, {"type", type}};
}

// Per-attribute min/max of a vec3 array (glTF requires them for POSITION).
void setMinMax(json& acc, const glm::vec3& lo, const glm::vec3& hi) {
    acc["min"] = jsonVec(lo);
    acc["max"] = jsonVec(hi);
}

struct DracoPrimitive {
    int bufferView = -1;
    json attributeIds;  // glTF semantic -> Draco attribute unique id
    std::size_t pointCount = 0, indexCount = 0;
    glm::vec3 positionMin{0.f}, positionMax{0.f};
};

// Compresses one mesh and decodes it again: the accessors must describe what a
// decoder will produce (edgebreaker may reorder and split vertices, and
// quantisation moves the bounds), not what went in.
DracoPrimitive encodeDraco(const GlbMesh& glbMesh, const GlbWriteOptions& options, BinBuilder& bin,
                           const std::string& path) {
    const MeshData& data = glbMesh.data;
    const auto n = std::uint32_t(data.positions.size());
    draco::Mesh mesh;
    mesh.set_num_points(n);
    auto addAttribute = [&](draco::GeometryAttribute::Type type, int components, const float* values) {
        draco::GeometryAttribute ga;
        ga.Init(type, nullptr, std::int8_t(components), draco::DT_FLOAT32, false,
                std::int64_t(sizeof(float)) * components, 0);
        const int id = mesh.AddAttribute(ga, /*identity_mapping=*/true, n);
        draco::PointAttribute* att = mesh.attribute(id);
        for (std::uint32_t i = 0; i < n; ++i)
            att->SetAttributeValue(draco::AttributeValueIndex(i), values + std::size_t(i) * components);
        return att->unique_id();
    };
    DracoPrimitive out;
    out.attributeIds = json::object();
    const std::uint32_t positionId =
        addAttribute(draco::GeometryAttribute::POSITION, 3, &data.positions[0].x);
    out.attributeIds["POSITION"] = positionId;
    if (!data.normals.empty())
        out.attributeIds["NORMAL"] = addAttribute(draco::GeometryAttribute::NORMAL, 3, &data.normals[0].x);
    if (!data.uvs.empty())
        out.attributeIds["TEXCOORD_0"] = addAttribute(draco::GeometryAttribute::TEX_COORD, 2, &data.uvs[0].x);
    for (std::size_t t = 0; t + 2 < data.indices.size(); t += 3)
        mesh.AddFace({draco::PointIndex(data.indices[t]), draco::PointIndex(data.indices[t + 1]),
                      draco::PointIndex(data.indices[t + 2])});

    draco::Encoder encoder;
    encoder.SetSpeedOptions(options.dracoEncodeSpeed, options.dracoDecodeSpeed);
    if (glbMesh.positionGridM > 0.f) {
        // An origin on the grid and a range of (2^bits - 1) steps: then
        // Draco's step (range / (2^bits - 1)) is the grid step itself.
        const double step = glbMesh.positionGridM;
        glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
        for (const auto& p : data.positions) { lo = glm::min(lo, glm::dvec3(p)); hi = glm::max(hi, glm::dvec3(p)); }
        float origin[3];
        double stepsNeeded = 0;
        for (int a = 0; a < 3; ++a) {
            const double o = std::floor(lo[a] / step) * step;
            origin[a] = float(o);
            stepsNeeded = std::max(stepsNeeded, std::ceil((hi[a] - o) / step));
        }
        int bits = std::max(options.positionQuantizationBits, 1);
        while (bits <= 30 && double((1u << bits) - 1) < stepsNeeded) ++bits;
        if (bits > 30)
            bad(path + ".positionGridM", "grid step " + std::to_string(step) + " m needs more than 30 bits for " +
                                             std::to_string(stepsNeeded) + " steps");
        encoder.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, bits, 3, origin,
                                                 float(step * double((1u << bits) - 1)));
    } else {
        encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, options.positionQuantizationBits);
    }
    encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, options.normalQuantizationBits);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, options.texcoordQuantizationBits);
    draco::EncoderBuffer encoded;
    const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &encoded);
    if (!status.ok()) throw RuntimeFailure("GLB writer: " + path + ": Draco encoding failed: " + status.error_msg_string());

    draco::DecoderBuffer readBack;
    readBack.Init(encoded.data(), encoded.size());
    draco::Decoder decoder;
    auto decodedOr = decoder.DecodeMeshFromBuffer(&readBack);
    if (!decodedOr.ok())
        throw RuntimeFailure("GLB writer: " + path + ": Draco cannot decode its own output: " +
                             decodedOr.status().error_msg_string());
    const std::unique_ptr<draco::Mesh> decoded = std::move(decodedOr).value();
    const draco::PointAttribute* pos = decoded->GetAttributeByUniqueId(positionId);
    if (!pos || pos->num_components() != 3)
        throw RuntimeFailure("GLB writer: " + path + ": decoded Draco mesh lost its POSITION attribute");
    out.pointCount = decoded->num_points();
    out.indexCount = std::size_t(decoded->num_faces()) * 3;
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (draco::PointIndex p(0); p < decoded->num_points(); ++p) {
        glm::vec3 v;
        pos->ConvertValue<float>(pos->mapped_index(p), 3, &v.x);
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
    out.positionMin = lo;
    out.positionMax = hi;
    out.bufferView = bin.add(encoded.data(), encoded.size(), 0);
    return out;
}

void appendU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
}

}  // namespace

std::vector<std::uint8_t> writeGlb(const GlbScene& scene, const GlbWriteOptions& options) {
    validate(scene);

    json root;
    root["asset"] = {{"version", "2.0"}, {"generator", scene.generator}};
    BinBuilder bin;
    json accessors = json::array();
    auto addAccessor = [&](json acc) {
        accessors.push_back(std::move(acc));
        return int(accessors.size()) - 1;
    };

    if (!scene.images.empty()) {
        json images = json::array();
        for (const GlbImage& image : scene.images) {
            json im = {{"bufferView", bin.add(image.bytes.data(), image.bytes.size(), 0)}, {"mimeType", image.mimeType}};
            if (!image.name.empty()) im["name"] = image.name;
            images.push_back(std::move(im));
        }
        root["images"] = std::move(images);
    }
    if (!scene.textures.empty()) {
        // One sampler per distinct setting, in order of first use.
        json textures = json::array(), samplers = json::array();
        for (const GlbTexture& t : scene.textures) {
            const json sampler = {{"magFilter", t.magFilter}, {"minFilter", t.minFilter}, {"wrapS", t.wrapS}, {"wrapT", t.wrapT}};
            std::size_t s = 0;
            while (s < samplers.size() && samplers[s] != sampler) ++s;
            if (s == samplers.size()) samplers.push_back(sampler);
            textures.push_back({{"sampler", s}, {"source", t.image}});
        }
        root["samplers"] = std::move(samplers);
        root["textures"] = std::move(textures);
    }

    if (!scene.materials.empty()) {
        json materials = json::array();
        for (const GlbMaterial& m : scene.materials) {
            json mat;
            if (!m.name.empty()) mat["name"] = m.name;
            mat["pbrMetallicRoughness"] = {{"baseColorFactor", jsonVec(m.baseColorFactor)},
                                           {"metallicFactor", jsonNumber(m.metallicFactor)},
                                           {"roughnessFactor", jsonNumber(m.roughnessFactor)}};
            if (m.baseColorTexture >= 0) mat["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", m.baseColorTexture}};
            if (m.normalTexture >= 0) {
                mat["normalTexture"] = {{"index", m.normalTexture}};
                if (m.normalScale != 1.f) mat["normalTexture"]["scale"] = jsonNumber(m.normalScale);
            }
            if (m.emissiveFactor != glm::vec3(0.f)) mat["emissiveFactor"] = jsonVec(m.emissiveFactor);
            if (m.alphaMode == AlphaMode::Mask) {
                mat["alphaMode"] = "MASK";
                mat["alphaCutoff"] = jsonNumber(m.alphaCutoff);
            } else if (m.alphaMode == AlphaMode::Blend) {
                mat["alphaMode"] = "BLEND";
            }
            if (m.doubleSided) mat["doubleSided"] = true;
            materials.push_back(std::move(mat));
        }
        root["materials"] = std::move(materials);
    }

    if (!scene.meshes.empty()) {
        json meshes = json::array();
        for (std::size_t mi = 0; mi < scene.meshes.size(); ++mi) {
            const GlbMesh& mesh = scene.meshes[mi];
            const MeshData& d = mesh.data;
            json prim;
            prim["mode"] = kModeTriangles;
            if (mesh.material >= 0) prim["material"] = mesh.material;
            json attributes = json::object();
            if (options.draco) {
                const DracoPrimitive dp = encodeDraco(mesh, options, bin, "meshes[" + std::to_string(mi) + "]");
                json pos = accessor(kComponentFloat, dp.pointCount, "VEC3");
                setMinMax(pos, dp.positionMin, dp.positionMax);
                attributes["POSITION"] = addAccessor(std::move(pos));
                if (!d.normals.empty()) attributes["NORMAL"] = addAccessor(accessor(kComponentFloat, dp.pointCount, "VEC3"));
                if (!d.uvs.empty())
                    attributes["TEXCOORD_0"] = addAccessor(accessor(kComponentFloat, dp.pointCount, "VEC2"));
                prim["indices"] = addAccessor(accessor(kComponentUint, dp.indexCount, "SCALAR"));
                prim["extensions"][kDraco] = {{"bufferView", dp.bufferView}, {"attributes", dp.attributeIds}};
            } else {
                const std::size_t n = d.positions.size();
                glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
                for (const auto& p : d.positions) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
                json pos = accessor(kComponentFloat, n, "VEC3");
                pos["bufferView"] = bin.add(d.positions.data(), n * sizeof(glm::vec3), kTargetArrayBuffer);
                setMinMax(pos, lo, hi);
                attributes["POSITION"] = addAccessor(std::move(pos));
                if (!d.normals.empty()) {
                    json acc = accessor(kComponentFloat, n, "VEC3");
                    acc["bufferView"] = bin.add(d.normals.data(), n * sizeof(glm::vec3), kTargetArrayBuffer);
                    attributes["NORMAL"] = addAccessor(std::move(acc));
                }
                if (!d.uvs.empty()) {
                    json acc = accessor(kComponentFloat, n, "VEC2");
                    acc["bufferView"] = bin.add(d.uvs.data(), n * sizeof(glm::vec2), kTargetArrayBuffer);
                    attributes["TEXCOORD_0"] = addAccessor(std::move(acc));
                }
                json idx = accessor(kComponentUint, d.indices.size(), "SCALAR");
                idx["bufferView"] = bin.add(d.indices.data(), d.indices.size() * sizeof(std::uint32_t),
                                            kTargetElementArrayBuffer);
                prim["indices"] = addAccessor(std::move(idx));
            }
            prim["attributes"] = std::move(attributes);
            json m;
            if (!mesh.name.empty()) m["name"] = mesh.name;
            m["primitives"] = json::array({std::move(prim)});
            meshes.push_back(std::move(m));
        }
        root["meshes"] = std::move(meshes);
    }

    if (!scene.cameras.empty()) {
        json cameras = json::array();
        for (const GlbCamera& c : scene.cameras) {
            json persp = {{"yfov", jsonNumber(c.yfovRad)}, {"znear", jsonNumber(c.znear)}};
            if (c.zfar > 0.f) persp["zfar"] = jsonNumber(c.zfar);
            if (c.aspect > 0.f) persp["aspectRatio"] = jsonNumber(c.aspect);
            json cam = {{"type", "perspective"}, {"perspective", std::move(persp)}};
            if (!c.name.empty()) cam["name"] = c.name;
            cameras.push_back(std::move(cam));
        }
        root["cameras"] = std::move(cameras);
    }

    if (!scene.lights.empty()) {
        json lights = json::array();
        for (const GlbLight& l : scene.lights) {
            json light = {{"type", toString(l.type)},
                          {"color", jsonVec(l.color)},
                          {"intensity", jsonNumber(l.intensity)}};
            if (!l.name.empty()) light["name"] = l.name;
            if (l.range > 0.f && l.type != LightType::Directional) light["range"] = jsonNumber(l.range);
            if (l.type == LightType::Spot)
                light["spot"] = {{"innerConeAngle", jsonNumber(l.innerConeRad)},
                                 {"outerConeAngle", jsonNumber(l.outerConeRad)}};
            lights.push_back(std::move(light));
        }
        root["extensions"][kLights]["lights"] = std::move(lights);
    }

    if (!scene.nodes.empty()) {
        json nodes = json::array();
        for (const GlbNode& n : scene.nodes) {
            json node = json::object();
            if (!n.name.empty()) node["name"] = n.name;
            if (n.translation != glm::vec3(0.f)) node["translation"] = jsonVec(n.translation);
            if (n.rotation != glm::quat(1.f, 0.f, 0.f, 0.f))
                node["rotation"] = jsonVec(glm::vec4(n.rotation.x, n.rotation.y, n.rotation.z, n.rotation.w));
            if (n.scale != glm::vec3(1.f)) node["scale"] = jsonVec(n.scale);
            if (!n.children.empty()) node["children"] = n.children;
            if (n.mesh >= 0) node["mesh"] = n.mesh;
            if (n.camera >= 0) node["camera"] = n.camera;
            if (n.light >= 0) node["extensions"][kLights]["light"] = n.light;
            nodes.push_back(std::move(node));
        }
        root["nodes"] = std::move(nodes);
    }

    std::vector<int> roots = scene.rootNodes;
    if (roots.empty()) {
        std::vector<bool> isChild(scene.nodes.size(), false);
        for (const GlbNode& n : scene.nodes)
            for (int c : n.children) isChild[c] = true;
        for (std::size_t i = 0; i < scene.nodes.size(); ++i)
            if (!isChild[i]) roots.push_back(int(i));
    }
    root["scene"] = 0;
    root["scenes"] = json::array({json{{"nodes", roots}}});

    if (!accessors.empty()) root["accessors"] = std::move(accessors);
    if (!bin.views.empty()) root["bufferViews"] = std::move(bin.views);
    if (!bin.bytes.empty()) root["buffers"] = json::array({json{{"byteLength", bin.bytes.size()}}});

    std::vector<std::string> used, required;
    if (options.draco && !scene.meshes.empty()) {
        used.push_back(kDraco);
        required.push_back(kDraco);
    }
    if (!scene.lights.empty()) used.push_back(kLights);
    if (!used.empty()) root["extensionsUsed"] = used;
    if (!required.empty()) root["extensionsRequired"] = required;

    std::string text = root.dump();
    while (text.size() % 4) text.push_back(' ');
    std::vector<std::uint8_t>& binBytes = bin.bytes;
    while (binBytes.size() % 4) binBytes.push_back(0);

    const std::size_t total = 12 + 8 + text.size() + (binBytes.empty() ? 0 : 8 + binBytes.size());
    if (total > std::numeric_limits<std::uint32_t>::max())
        throw RuntimeFailure("GLB writer: output of " + std::to_string(total) + " bytes exceeds GLB's 4 GiB limit");
    std::vector<std::uint8_t> out;
    out.reserve(total);
    appendU32(out, kGlbMagic);
    appendU32(out, kGlbVersion);
    appendU32(out, std::uint32_t(total));
    appendU32(out, std::uint32_t(text.size()));
    appendU32(out, kChunkJson);
    out.insert(out.end(), text.begin(), text.end());
    if (!binBytes.empty()) {
        appendU32(out, std::uint32_t(binBytes.size()));
        appendU32(out, kChunkBin);
        out.insert(out.end(), binBytes.begin(), binBytes.end());
    }
    return out;
}

}  // namespace vpl
