// EXT_meshopt_compression: bufferViews whose bytes are meshoptimizer's vertex
// or index codec (gltfpack -c / -cc), decoded with Debian's meshoptimizer
// (libmeshoptimizer-dev) into buffers of their own before any accessor reads
// them, so every later pass sees plain bufferViews. A build without the library
// refuses files that require the extension and draws a file that only uses it
// from its fallback data, with a warning (scene_builder.cpp).
#include "io/formats/gltf/internal.h"

#if VPLPOOL_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

namespace vpl::gltf {

namespace {

const Json* extensionOf(const Json& o) {
    const auto ext = o.find("extensions");
    if (ext == o.end() || !ext->is_object()) return nullptr;
    const auto m = ext->find("EXT_meshopt_compression");
    return m == ext->end() ? nullptr : &*m;
}

// A non-negative integer member, or nothing when absent; refused at its path otherwise.
std::optional<std::uint64_t> uintMember(const std::string& file, const Json& o, const char* key, const std::string& path,
                                        bool required) {
    const auto it = o.find(key);
    if (it == o.end()) {
        if (required) fail(file, path + "." + key, "is required");
        return std::nullopt;
    }
    if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<std::int64_t>() >= 0))
        fail(file, path + "." + key, "must be a non-negative integer");
    return it->get<std::uint64_t>();
}

std::string stringMember(const std::string& file, const Json& o, const char* key, const std::string& path,
                         const char* fallback) {
    const auto it = o.find(key);
    if (it == o.end()) {
        if (!fallback) fail(file, path + "." + key, "is required");
        return fallback;
    }
    if (!it->is_string()) fail(file, path + "." + key, "must be a string");
    return it->get<std::string>();
}

}  // namespace

bool meshoptDecoderBuilt() {
#if VPLPOOL_HAVE_MESHOPT
    return true;
#else
    return false;
#endif
}

bool isMeshoptFallbackBuffer(const Json& b) {
    const Json* ext = extensionOf(b);
    if (!ext || !ext->is_object()) return false;
    const auto f = ext->find("fallback");
    return f != ext->end() && f->is_boolean() && f->get<bool>();
}

std::optional<MeshoptView> checkMeshoptView(const std::string& file, const Json& view, int viewIndex,
                                            const std::string& path, std::uint64_t viewLength,
                                            const std::vector<std::uint64_t>& bufferSizes,
                                            const std::vector<char>& fallbackBuffers) {
    const Json* ext = extensionOf(view);
    if (!ext) return std::nullopt;
    MeshoptView m;
    m.view = viewIndex;
    m.path = path + ".extensions.EXT_meshopt_compression";
    if (!ext->is_object()) fail(file, m.path, "must be an object");
    const std::uint64_t buffer = *uintMember(file, *ext, "buffer", m.path, true);
    if (buffer >= bufferSizes.size())
        fail(file, m.path + ".buffer", "buffer index " + std::to_string(buffer) + " out of range (the file has " +
                                           std::to_string(bufferSizes.size()) + ")");
    if (buffer < fallbackBuffers.size() && fallbackBuffers[buffer])
        fail(file, m.path + ".buffer", "names buffers[" + std::to_string(buffer) +
                                           "], a fallback buffer that holds no data: the compressed bytes must be real");
    m.buffer = int(buffer);
    m.byteOffset = uintMember(file, *ext, "byteOffset", m.path, false).value_or(0);
    m.byteLength = *uintMember(file, *ext, "byteLength", m.path, true);
    m.byteStride = *uintMember(file, *ext, "byteStride", m.path, true);
    m.count = *uintMember(file, *ext, "count", m.path, true);
    const std::uint64_t size = bufferSizes[buffer];
    if (m.byteLength == 0 || m.byteOffset > size || m.byteLength > size - m.byteOffset)
        fail(file, m.path, "byteOffset " + std::to_string(m.byteOffset) + " + byteLength " +
                               std::to_string(m.byteLength) + " is not within buffers[" + std::to_string(buffer) +
                               "].byteLength " + std::to_string(size));
    const std::string mode = stringMember(file, *ext, "mode", m.path, nullptr);
    if (mode == "ATTRIBUTES") m.mode = MeshoptView::Mode::Attributes;
    else if (mode == "TRIANGLES") m.mode = MeshoptView::Mode::Triangles;
    else if (mode == "INDICES") m.mode = MeshoptView::Mode::Indices;
    else fail(file, m.path + ".mode", "unknown mode " + inQuotes(mode) + " (ATTRIBUTES, TRIANGLES or INDICES)");
    if (m.mode == MeshoptView::Mode::Attributes) {
        if (m.byteStride < 4 || m.byteStride > 256 || m.byteStride % 4 != 0)
            fail(file, m.path + ".byteStride", "must be a multiple of 4 in [4, 256] for ATTRIBUTES, got " +
                                                   std::to_string(m.byteStride));
    } else if (m.byteStride != 2 && m.byteStride != 4) {
        fail(file, m.path + ".byteStride", "must be 2 or 4 for " + mode + ", got " + std::to_string(m.byteStride));
    }
    if (m.mode == MeshoptView::Mode::Triangles && m.count % 3 != 0)
        fail(file, m.path + ".count", std::to_string(m.count) + " indices is not a multiple of 3 for TRIANGLES");
    if (m.count == 0 || m.count > viewLength / m.byteStride || m.count * m.byteStride != viewLength)
        fail(file, m.path, "count " + std::to_string(m.count) + " x byteStride " + std::to_string(m.byteStride) +
                               " must equal the bufferView's byteLength " + std::to_string(viewLength));
    const std::string filter = stringMember(file, *ext, "filter", m.path, "NONE");
    if (filter == "NONE") m.filter = MeshoptView::Filter::None;
    else if (filter == "OCTAHEDRAL") m.filter = MeshoptView::Filter::Octahedral;
    else if (filter == "QUATERNION") m.filter = MeshoptView::Filter::Quaternion;
    else if (filter == "EXPONENTIAL") m.filter = MeshoptView::Filter::Exponential;
    else fail(file, m.path + ".filter", "unknown filter " + inQuotes(filter) + " (NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL)");
    if (m.filter != MeshoptView::Filter::None && m.mode != MeshoptView::Mode::Attributes)
        fail(file, m.path + ".filter", filter + " applies to ATTRIBUTES only");
    if ((m.filter == MeshoptView::Filter::Octahedral && m.byteStride != 4 && m.byteStride != 8) ||
        (m.filter == MeshoptView::Filter::Quaternion && m.byteStride != 8))
        fail(file, m.path + ".byteStride", filter + " needs a byteStride of " +
                                               (m.filter == MeshoptView::Filter::Quaternion ? "8" : "4 or 8") +
                                               ", got " + std::to_string(m.byteStride));
    return m;
}

void decodeMeshoptViews(const std::string& file, const Prepared& prep, tinygltf::Model& model) {
#if VPLPOOL_HAVE_MESHOPT
    for (const MeshoptView& m : prep.meshopt) {
        const std::vector<unsigned char>& source = model.buffers.at(std::size_t(m.buffer)).data;
        if (m.byteOffset > source.size() || m.byteLength > source.size() - m.byteOffset)
            fail(file, m.path, "reaches past the " + std::to_string(source.size()) + " bytes its buffer holds");
        std::vector<unsigned char> decoded(std::size_t(m.count * m.byteStride));
        const unsigned char* in = source.data() + m.byteOffset;
        const std::size_t count = std::size_t(m.count), stride = std::size_t(m.byteStride), length = std::size_t(m.byteLength);
        const int rc = m.mode == MeshoptView::Mode::Attributes ? meshopt_decodeVertexBuffer(decoded.data(), count, stride, in, length)
                       : m.mode == MeshoptView::Mode::Triangles ? meshopt_decodeIndexBuffer(decoded.data(), count, stride, in, length)
                                                                : meshopt_decodeIndexSequence(decoded.data(), count, stride, in, length);
        if (rc != 0)
            fail(file, m.path, "its " + std::to_string(m.byteLength) + " bytes do not decode as " +
                                   std::to_string(m.count) + " elements of " + std::to_string(m.byteStride) +
                                   " bytes (meshoptimizer error " + std::to_string(rc) + ")");
        switch (m.filter) {
            case MeshoptView::Filter::None: break;
            case MeshoptView::Filter::Octahedral: meshopt_decodeFilterOct(decoded.data(), count, stride); break;
            case MeshoptView::Filter::Quaternion: meshopt_decodeFilterQuat(decoded.data(), count, stride); break;
            case MeshoptView::Filter::Exponential: meshopt_decodeFilterExp(decoded.data(), count, stride); break;
        }
        tinygltf::Buffer buffer;
        buffer.name = "bufferViews[" + std::to_string(m.view) + "] decoded";
        buffer.data = std::move(decoded);
        model.buffers.push_back(std::move(buffer));
        tinygltf::BufferView& view = model.bufferViews.at(std::size_t(m.view));
        view.buffer = int(model.buffers.size() - 1);
        view.byteOffset = 0;
        view.byteLength = std::size_t(m.count * m.byteStride);
    }
#else
    // Without the decoder the JSON check registers no view (their fallback data is read).
    (void)file, (void)prep, (void)model;
#endif
}

}  // namespace vpl::gltf
