#pragma once
// What the glTF loader's files (io/formats/gltf_loader.cpp, io/formats/gltf/*.cpp) share; internal, not part of io/formats/gltf_loader.h.
// The checked container, what the JSON check learnt, and each pass's entry.
#include "io/formats/gltf/tinygltf.h"
#include "io/formats/uri_policy.h"

#include "pipeline/error.h"
#include "pipeline/scene.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vpl::gltf {

using Json = nlohmann::json;

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr double kPi = 3.14159265358979323846;

[[noreturn]] inline void fail(const std::string& file, const std::string& path, const std::string& message) {
    throw InputError(SourceLoc{file, 0, 0, path}, message);
}

inline std::string inQuotes(const std::string& s) { return "'" + s + "'"; }

inline std::uint32_t readU32(const std::uint8_t* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// ---------------------------------------------------------------------------
// Pass 1a: the container (io/formats/gltf/glb.cpp).

struct Container {
    std::string file;     // for messages
    std::string baseDir;  // where external URIs are resolved
    const UriPolicy* uriPolicy = nullptr;  // which files they may reach (io/formats/uri_policy.h)
    bool binary = false;
    std::string_view json;
    const std::uint8_t* bin = nullptr;  // GLB BIN chunk payload
    std::size_t binSize = 0;
    bool hasBin = false;
    bool jsonTrimmed = false;  // trailing NUL padding removed from the GLB JSON chunk
};

// Checks a GLB's header and chunks against the real size of `b`; the Container points into `b`.
Container parseGlb(const std::vector<std::uint8_t>& b, const std::string& file);

// A GLB with new JSON and the same BIN payload, laid out so tinygltf accepts it.
std::vector<std::uint8_t> buildGlb(const std::string& json, const Container& c);

// ---------------------------------------------------------------------------
// Pass 1b: the JSON, parsed and checked before tinygltf reads it (io/formats/gltf/json_check.cpp).

struct DracoPrimitive {
    int bufferView = -1;
    std::map<std::string, int> attributeIds;  // glTF attribute name -> Draco unique id
    int indicesAccessor = -1;                 // the primitive's "indices" (counts checked against it)
};

// A bufferView compressed by EXT_meshopt_compression: where its compressed
// bytes are and how they decode (io/formats/gltf/meshopt.cpp).
struct MeshoptView {
    enum class Mode { Attributes, Triangles, Indices };
    enum class Filter { None, Octahedral, Quaternion, Exponential };
    int view = -1;
    int buffer = -1;
    std::uint64_t byteOffset = 0, byteLength = 0, byteStride = 0, count = 0;
    Mode mode = Mode::Attributes;
    Filter filter = Filter::None;
    std::string path;  // "bufferViews[i].extensions.EXT_meshopt_compression", for messages
};

// What pass 1 learnt and later passes need.
struct Prepared {
    std::vector<std::vector<std::optional<DracoPrimitive>>> draco;  // [mesh][primitive]
    std::vector<MeshoptView> meshopt;                               // compressed bufferViews
    std::vector<char> fallbackBuffers;                              // per buffer: an EXT_meshopt_compression fallback (no data)
    std::vector<char> imageNeeded;                                  // images decoded to pixels
    std::vector<std::uint64_t> bufferSizes;                         // declared byteLength
    std::vector<std::string> filesRead;                             // buffer and image files, canonical, each once
    bool quantization = false;                                      // KHR_mesh_quantization in use
    bool hasDraco = false;
};

// The container's JSON, its nesting bounded; a syntax error names its line and column.
Json parseJson(const Container& c);

// The extensions a file may require: the ones the loader reads and the renderer draws.
const std::vector<std::string>& supportedRequiredExtensions();

// Checks every index, byte range, count and required extension against the real sizes of the data.
Prepared checkJson(const Container& c, const Json& doc);

// The JSON handed to tinygltf: Draco primitives lose their extension and their
// indices (the fallback accessors have no data), so tinygltf neither decodes
// Draco itself nor rejects the data-less index accessor; EXT_meshopt_compression's
// fallback buffers (no data, often no URI) become 4 bytes of a data URI.
std::string jsonForTinygltf(const Json& doc, const Prepared& prep);

// ---------------------------------------------------------------------------
// EXT_meshopt_compression (io/formats/gltf/meshopt.cpp).

// Whether this build decodes EXT_meshopt_compression (Debian's libmeshoptimizer-dev).
bool meshoptDecoderBuilt();
// Whether buffer `b` is marked as an EXT_meshopt_compression fallback (it may have no data).
bool isMeshoptFallbackBuffer(const Json& b);
// The extension of bufferView `view` (at `path`), checked: its source range
// within its buffer (not a fallback), mode, filter, stride and count against
// the view's byteLength. Nothing when the view has no such extension.
std::optional<MeshoptView> checkMeshoptView(const std::string& file, const Json& view, int viewIndex,
                                            const std::string& path, std::uint64_t viewLength,
                                            const std::vector<std::uint64_t>& bufferSizes,
                                            const std::vector<char>& fallbackBuffers);
// Decodes every compressed view into a buffer of its own and points the view at
// it (after tinygltf read the buffers); throws InputError at the view's
// extension for data that does not decode.
void decodeMeshoptViews(const std::string& file, const Prepared& prep, tinygltf::Model& model);

// ---------------------------------------------------------------------------
// Accessors (io/formats/gltf/accessors.cpp).

// Bytes per component (1, 2 or 4) of a TINYGLTF_COMPONENT_TYPE_*, 0 when unknown.
int componentSize(int componentType);
const char* componentName(int componentType);
// Components per element, 0 for an unknown type name.
int componentsOf(const std::string& type);
const char* typeName(int tinyType);
// Element size with the spec's column padding for byte/short matrices.
std::uint64_t elementSize(const std::string& type, int componentType);

// Which component types an accessor may use for a given role.
struct TypeRule {
    int tinyType;                       // TINYGLTF_TYPE_*
    bool allowFloat = true;
    std::vector<int> normalizedInts;    // integer types allowed with normalized = true
    std::vector<int> plainInts;         // integer types allowed with normalized = false
};

// Reads a tinygltf model's accessors, every byte range checked against the
// real buffers and every failure an InputError at its JSON path.
class AccessorReader {
public:
    AccessorReader(const std::string& file, const tinygltf::Model& model) : file_(file), model_(model) {}

    // Bytes [offset, offset+size) of a bufferView, checked against the real buffer.
    const std::uint8_t* viewBytes(int view, std::uint64_t offset, std::uint64_t size, const std::string& path) const;
    // Refuses (at `use`) an accessor whose type and component type `rule` does not allow.
    void checkRule(int accessor, const TypeRule& rule, const std::string& use) const;
    // Elements of an accessor as floats (normalized integers mapped to [0,1] or
    // [-1,1]), sparse substitution applied, zeros when there is no bufferView.
    std::vector<float> readFloats(int accessor) const;
    // A SCALAR accessor of unsigned integers, refused at `use` otherwise.
    std::vector<std::uint32_t> readIndices(int accessor, const std::string& use) const;

private:
    [[noreturn]] void failAt(const std::string& path, const std::string& message) const { fail(file_, path, message); }

    const std::string& file_;
    const tinygltf::Model& model_;
};

// ---------------------------------------------------------------------------
// Draco (io/formats/gltf/draco.cpp).

// One Draco-decoded primitive: attributes as floats, faces as indices.
struct DracoDecoded {
    std::size_t points = 0;
    std::map<std::string, std::vector<float>> attributes;
    std::vector<std::uint32_t> indices;
};

// Decodes meshes[m].primitives[p]'s KHR_draco_mesh_compression data and checks
// it against the primitive's accessors.
DracoDecoded decodeDracoPrimitive(const AccessorReader& accessors, const tinygltf::Model& model,
                                  const std::string& file, int m, int p, const DracoPrimitive& d);

// ---------------------------------------------------------------------------
// Pass 3: the tinygltf model becomes a Scene (io/formats/gltf/scene_builder.cpp).

void buildScene(const std::string& file, const Prepared& prep, tinygltf::Model& model, Scene& scene);

// What the scene builder's passes share: the file (for messages), the model,
// its accessor reader and the scene they fill, with the reads and messages each
// pass makes (io/formats/gltf/scene_builder.cpp, geometry_builder.cpp).
class BuilderPass {
protected:
    BuilderPass(const std::string& file, tinygltf::Model& model, Scene& scene)
        : file_(file), model_(model), scene_(scene), accessors_(file, model) {}

    [[noreturn]] void failAt(const std::string& path, const std::string& message) const { fail(file_, path, message); }
    void warn(const std::string& w) { scene_.warnings.push_back(w); }
    // Accessors (io/formats/gltf/accessors.cpp) and Draco data (io/formats/gltf/draco.cpp), read through the model's reader.
    void checkRule(int accessor, const TypeRule& rule, const std::string& use) const {
        accessors_.checkRule(accessor, rule, use);
    }
    std::vector<float> readFloats(int accessor) const { return accessors_.readFloats(accessor); }
    std::vector<std::uint32_t> readIndices(int accessor, const std::string& use) const {
        return accessors_.readIndices(accessor, use);
    }
    DracoDecoded decodeDraco(int m, int p, const DracoPrimitive& d) const {
        return decodeDracoPrimitive(accessors_, model_, file_, m, p, d);
    }

    const std::string& file_;
    tinygltf::Model& model_;
    Scene& scene_;
    AccessorReader accessors_;
};

// The scene builder's geometry pass (io/formats/gltf/geometry_builder.cpp): scene.primitives
// from the meshes of the nodes in `order` (reachable, by index) at their rest world
// transforms `world`, after the nodes, skins and materials are built.
struct GeometryBuilt {
    int generatedNormals = 0;  // primitives given smooth normals for want of NORMAL
};
GeometryBuilt buildGeometry(const std::string& file, const Prepared& prep, tinygltf::Model& model,
                            const std::vector<glm::mat4>& world, const std::vector<int>& order, Scene& scene);

}  // namespace vpl::gltf
