// KHR_draco_mesh_compression: a primitive's Draco data decoded with draco::draco, checked against its accessors.
// (tinygltf's own Draco path is not compiled: io/formats/third_party.cpp.)
#include "io/formats/gltf/internal.h"

#include <draco/compression/decode.h>

#include <algorithm>
#include <memory>

namespace vpl::gltf {

DracoDecoded decodeDracoPrimitive(const AccessorReader& accessors, const tinygltf::Model& model,
                                  const std::string& file, int m, int p, const DracoPrimitive& d) {
    const auto& prim = model.meshes[std::size_t(m)].primitives[std::size_t(p)];
    const std::string path = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) +
                             "].extensions.KHR_draco_mesh_compression";
    const auto& view = model.bufferViews[std::size_t(d.bufferView)];
    const std::uint8_t* bytes = accessors.viewBytes(d.bufferView, 0, view.byteLength, path + ".bufferView");
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(bytes), view.byteLength);
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok()) fail(file, path, "corrupt Draco data: " + type.status().error_msg_string());
    if (type.value() != draco::TRIANGULAR_MESH) fail(file, path, "the Draco data is not a triangle mesh");
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok()) fail(file, path, "corrupt Draco data: " + decoded.status().error_msg_string());
    const std::unique_ptr<draco::Mesh>& mesh = decoded.value();
    if (!mesh) fail(file, path, "corrupt Draco data: no mesh decoded");

    DracoDecoded out;
    out.points = mesh->num_points();
    for (const auto& [name, id] : d.attributeIds) {
        bool used = name == "POSITION" || name == "NORMAL" || name == "TANGENT" || name == "TEXCOORD_0" ||
                    name == "TEXCOORD_1" || name == "COLOR_0" || name == "JOINTS_0" || name == "JOINTS_1" ||
                    name == "WEIGHTS_0" || name == "WEIGHTS_1";
        if (!used) continue;
        const std::string ap = path + ".attributes." + name;
        const draco::PointAttribute* attr = mesh->GetAttributeByUniqueId(std::uint32_t(id));
        if (!attr) fail(file, ap, "Draco attribute id " + std::to_string(id) + " is not in the Draco data");
        int acc = prim.attributes.at(name);
        const auto& a = model.accessors[std::size_t(acc)];
        int comps = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
        if (attr->num_components() != comps)
            fail(file, ap, "Draco attribute has " + std::to_string(int(attr->num_components())) +
                           " components but accessors[" + std::to_string(acc) + "] is " + typeName(a.type));
        if (a.count != out.points)
            fail(file, ap, "Draco data decodes to " + std::to_string(out.points) + " vertices but accessors[" +
                           std::to_string(acc) + "].count is " + std::to_string(a.count));
        std::vector<float> values(out.points * std::size_t(comps));
        for (draco::PointIndex i(0); i < mesh->num_points(); ++i) {
            if (!attr->ConvertValue<float>(attr->mapped_index(i), std::int8_t(comps),
                                           values.data() + std::size_t(i.value()) * std::size_t(comps)))
                fail(file, ap, "Draco attribute value " + std::to_string(i.value()) + " cannot be converted");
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
    if (d.indicesAccessor >= 0 && model.accessors[std::size_t(d.indicesAccessor)].count != out.indices.size())
        fail(file, path, "Draco data decodes to " + std::to_string(out.indices.size()) + " indices but accessors[" +
                         std::to_string(d.indicesAccessor) + "].count is " +
                         std::to_string(model.accessors[std::size_t(d.indicesAccessor)].count));
    return out;
}

}  // namespace vpl::gltf
