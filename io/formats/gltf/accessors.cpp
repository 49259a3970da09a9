// glTF accessors: component types, the rules each use allows, reading elements with every byte range checked.
#include "io/formats/gltf/internal.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace vpl::gltf {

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

std::uint64_t elementSize(const std::string& type, int componentType) {
    std::uint64_t cs = std::uint64_t(componentSize(componentType));
    if (type == "MAT2" && cs == 1) return 8;
    if (type == "MAT3" && cs == 1) return 12;
    if (type == "MAT3" && cs == 2) return 24;
    return cs * std::uint64_t(componentsOf(type));
}

namespace {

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

std::string describeRule(const TypeRule& r) {
    std::string s = std::string(typeName(r.tinyType)) + " of ";
    std::vector<std::string> parts;
    if (r.allowFloat) parts.push_back("FLOAT");
    for (int t : r.normalizedInts) parts.push_back(std::string("normalized ") + componentName(t));
    for (int t : r.plainInts) parts.push_back(componentName(t));
    for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? (i + 1 == parts.size() ? " or " : ", ") : "") + parts[i];
    return s;
}

}  // namespace

const std::uint8_t* AccessorReader::viewBytes(int view, std::uint64_t offset, std::uint64_t size, const std::string& path) const {
    if (view < 0 || std::size_t(view) >= model_.bufferViews.size()) failAt(path, "bufferView out of range");
    const auto& v = model_.bufferViews[std::size_t(view)];
    if (v.buffer < 0 || std::size_t(v.buffer) >= model_.buffers.size()) failAt(path, "buffer out of range");
    const auto& data = model_.buffers[std::size_t(v.buffer)].data;
    if (offset > v.byteLength || size > v.byteLength - offset || v.byteOffset > data.size() ||
        v.byteLength > data.size() - v.byteOffset)
        failAt(path, "data range exceeds its bufferView or buffer");
    return data.data() + v.byteOffset + offset;
}

void AccessorReader::checkRule(int accessor, const TypeRule& rule, const std::string& use) const {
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

std::vector<float> AccessorReader::readFloats(int accessor) const {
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

std::vector<std::uint32_t> AccessorReader::readIndices(int accessor, const std::string& use) const {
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

}  // namespace vpl::gltf
