// The geometry pass of the scene builder (io/formats/gltf/scene_builder.cpp):
// every mesh primitive read once in its mesh's space (attributes, Draco, index
// lists, normals and tangents made where missing), then baked into world space
// at each node that draws it: by the node's transform at rest, at each
// EXT_mesh_gpu_instancing instance, or through its skin's joints; morph
// targets go with it, placed likewise, and its weights at rest are applied.
#include "io/formats/gltf/internal.h"

#include "pipeline/geometry.h"
#include "pipeline/mikktspace.h"
#include "pipeline/motion.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>

namespace vpl::gltf {

namespace {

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
    std::vector<glm::vec4> colors;
    std::vector<std::uint32_t> indices;
    int influences = 0;  // JOINTS_n / WEIGHTS_n sets read, times 4
    std::vector<std::uint16_t> jointIndices;
    std::vector<float> jointWeights;
    std::string jointsPath;  // where JOINTS_0 is, for messages
    std::vector<MorphTarget> targets;  // displacements in mesh space
};

class GeometryBuilder : BuilderPass {
public:
    GeometryBuilder(const std::string& file, const Prepared& prep, tinygltf::Model& model,
                    const std::vector<glm::mat4>& world, const std::vector<int>& order, Scene& scene)
        : BuilderPass(file, model, scene), prep_(prep), world_(world), order_(order) {}

    int generatedNormals() const { return generatedNormals_; }

    // The types an attribute's accessor may have (`type`: the accessor's, which picks COLOR_0's VEC3 or VEC4).
    static const TypeRule& ruleFor(const std::string& name, bool quantization, int type) {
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
        static const TypeRule colour3{TINYGLTF_TYPE_VEC3, true, {UB, US}, {}};
        static const TypeRule colour4{TINYGLTF_TYPE_VEC4, true, {UB, US}, {}};
        if (name == "COLOR_0") return type == TINYGLTF_TYPE_VEC3 ? colour3 : colour4;
        static const TypeRule joints{TINYGLTF_TYPE_VEC4, false, {}, {UB, US}};
        static const TypeRule weights{TINYGLTF_TYPE_VEC4, true, {UB, US}, {}};
        if (name.rfind("JOINTS_", 0) == 0) return joints;
        if (name.rfind("WEIGHTS_", 0) == 0) return weights;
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
            checkRule(it->second, ruleFor(name, prep_.quantization, model_.accessors[std::size_t(it->second)].type),
                      path + ".attributes." + name);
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
        if (auto v = attribute("COLOR_0", where)) {
            const std::size_t comps = model_.accessors[std::size_t(prim.attributes.at("COLOR_0"))].type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
            sameCount("COLOR_0", v->size() / comps);
            out.colors.assign(n, glm::vec4(1.f));
            bool repaired = false;
            for (std::size_t i = 0; i < n; ++i)
                for (std::size_t c = 0; c < comps; ++c) {
                    const float x = (*v)[comps * i + c];
                    // Linear, in [0, 1] (normalised integers are; floats are clamped as base colour is).
                    if (std::isfinite(x)) out.colors[i][int(c)] = std::clamp(x, 0.f, 1.f);
                    else repaired = true;
                }
            if (repaired) warn(path + ": COLOR_0 holds non-finite values; replaced by 1");
        }
        // JOINTS_n and WEIGHTS_n in pairs, the sets side by side (4 influences per set).
        std::vector<std::vector<float>> jointSets, weightSets;
        for (int set = 0; set < 2; ++set) {
            const std::string jn = "JOINTS_" + std::to_string(set), wn = "WEIGHTS_" + std::to_string(set);
            if (!prim.attributes.count(jn) || !prim.attributes.count(wn)) break;
            std::string jw, ww;
            jointSets.push_back(*attribute(jn, jw));
            weightSets.push_back(*attribute(wn, ww));
            sameCount(jn, jointSets.back().size() / 4);
            sameCount(wn, weightSets.back().size() / 4);
            if (set == 0) out.jointsPath = path + ".attributes." + jn;
        }
        out.influences = int(jointSets.size()) * 4;
        if (out.influences > 0) {
            const std::size_t k = std::size_t(out.influences);
            out.jointIndices.resize(n * k);
            out.jointWeights.resize(n * k);
            for (std::size_t set = 0; set < jointSets.size(); ++set)
                for (std::size_t v = 0; v < n; ++v)
                    for (std::size_t c = 0; c < 4; ++c) {
                        out.jointIndices[v * k + set * 4 + c] = std::uint16_t(jointSets[set][v * 4 + c]);
                        const float x = weightSets[set][v * 4 + c];
                        out.jointWeights[v * k + set * 4 + c] = std::isfinite(x) && x > 0.f ? x : 0.f;
                    }
        }
        readTargets(prim, path, n, bool(draco), out);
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
            // MikkTSpace, as glTF asks: the frame the normal map was baked in.
            MikkTSpaceResult frame = mikkTSpaceTangents(out.positions, out.normals, uv, out.indices);
            appendSplitVertices(out, frame.sourceVertex);
            out.indices = std::move(frame.indices);
            out.tangents = std::move(frame.tangents);
        } else if (!out.tangents.empty()) {
            for (std::size_t i = 0; i < n; ++i) out.tangents[i] = orthonormalizeTangent(out.normals[i], out.tangents[i]);
        }
        out.valid = true;
        return out;
    }

    // The primitive's morph targets (POSITION, NORMAL and TANGENT displacements),
    // `n` vertices each, into out.targets. A Draco primitive's targets are
    // dropped with a warning: the decoded vertices' order is Draco's, not the
    // targets' accessors'.
    void readTargets(const tinygltf::Primitive& prim, const std::string& path, std::size_t n, bool draco,
                     LocalPrimitive& out) {
        if (prim.targets.empty()) return;
        if (draco) {
            warn(path + ": morph targets on a Draco-compressed primitive are not drawn (Draco reorders its "
                        "vertices); drawn with its base shape");
            return;
        }
        constexpr int B = TINYGLTF_COMPONENT_TYPE_BYTE, S = TINYGLTF_COMPONENT_TYPE_SHORT;
        // KHR_mesh_quantization allows (normalised) bytes and shorts for displacements.
        static const TypeRule delta{TINYGLTF_TYPE_VEC3, true, {}, {}};
        static const TypeRule qPosition{TINYGLTF_TYPE_VEC3, true, {B, S}, {B, S}};
        static const TypeRule qDirection{TINYGLTF_TYPE_VEC3, true, {B, S}, {}};
        for (std::size_t t = 0; t < prim.targets.size(); ++t) {
            MorphTarget target;
            for (const auto& [name, accessor] : prim.targets[t]) {
                const std::string use = path + ".targets[" + std::to_string(t) + "]." + name;
                std::vector<glm::vec3>* into = name == "POSITION" ? &target.positions
                                               : name == "NORMAL" ? &target.normals
                                               : name == "TANGENT" ? &target.tangents
                                                                   : nullptr;
                if (!into) {
                    if (undrawnTargetAttribute_.empty()) undrawnTargetAttribute_ = use;
                    continue;
                }
                checkRule(accessor, !prep_.quantization ? delta : name == "POSITION" ? qPosition : qDirection, use);
                const std::vector<float> v = readFloats(accessor);
                if (v.size() / 3 != n)
                    failAt(use, "has " + std::to_string(v.size() / 3) + " elements but POSITION has " + std::to_string(n));
                into->resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    (*into)[i] = glm::vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
                    if (!isFinite((*into)[i])) failAt(use, "displacement " + std::to_string(i) + " is not finite");
                }
            }
            out.targets.push_back(std::move(target));
        }
    }

    // The weights at rest of `nodeIndex`'s morph targets (`count` per primitive):
    // the node's, else its mesh's, else zeros; refused when they do not match.
    std::vector<float> restWeights(int nodeIndex, std::size_t count) {
        const auto& node = model_.nodes[std::size_t(nodeIndex)];
        const auto& mesh = model_.meshes[std::size_t(node.mesh)];
        const bool own = !node.weights.empty();
        const std::vector<double>& given = own ? node.weights : mesh.weights;
        if (given.empty()) return std::vector<float>(count, 0.f);
        const std::string where = own ? "nodes[" + std::to_string(nodeIndex) + "].weights"
                                      : "meshes[" + std::to_string(node.mesh) + "].weights";
        if (given.size() != count)
            failAt(where, "has " + std::to_string(given.size()) + " weights for " + std::to_string(count) +
                              " morph targets (they must agree)");
        std::vector<float> out;
        for (std::size_t i = 0; i < given.size(); ++i) {
            if (!std::isfinite(given[i])) failAt(where, "weight " + std::to_string(i) + " is not finite");
            out.push_back(float(given[i]));
        }
        return out;
    }

    // The vertices MikkTSpace split (sourceVertex past the primitive's own:
    // copies of those vertices) appended to every per-vertex array.
    static void appendSplitVertices(LocalPrimitive& out, const std::vector<std::uint32_t>& sourceVertex) {
        const std::size_t n = out.positions.size();
        const auto append = [&](auto& values, std::size_t perVertex) {
            if (values.size() != n * perVertex) return;
            for (std::size_t v = n; v < sourceVertex.size(); ++v)
                for (std::size_t k = 0; k < perVertex; ++k) values.push_back(values[sourceVertex[v] * perVertex + k]);
        };
        append(out.positions, 1);
        append(out.normals, 1);
        append(out.uv0, 1);
        append(out.uv1, 1);
        append(out.colors, 1);
        append(out.jointIndices, std::size_t(out.influences));
        append(out.jointWeights, std::size_t(out.influences));
        for (MorphTarget& t : out.targets) {
            append(t.positions, 1);
            append(t.normals, 1);
            append(t.tangents, 1);
        }
    }

    // EXT_mesh_gpu_instancing: the node's instances, each a transform in the
    // node's space (translation, rotation, scale, as a node's own); one identity
    // transform for a node without the extension.
    std::vector<glm::mat4> instancesOf(int nodeIndex) {
        const auto& node = model_.nodes[std::size_t(nodeIndex)];
        const auto ext = node.extensions.find("EXT_mesh_gpu_instancing");
        if (ext == node.extensions.end()) return {glm::mat4(1.f)};
        const std::string path = "nodes[" + std::to_string(nodeIndex) + "].extensions.EXT_mesh_gpu_instancing";
        constexpr int B = TINYGLTF_COMPONENT_TYPE_BYTE, S = TINYGLTF_COMPONENT_TYPE_SHORT;
        static const TypeRule vec3{TINYGLTF_TYPE_VEC3, true, {}, {}};
        static const TypeRule rotation{TINYGLTF_TYPE_VEC4, true, {B, S}, {}};
        const tinygltf::Value& attributes = ext->second.Get("attributes");
        std::optional<std::size_t> count;
        std::map<std::string, std::vector<float>> values;
        for (const char* name : {"TRANSLATION", "ROTATION", "SCALE"}) {
            if (!attributes.Has(name)) continue;
            const int accessor = attributes.Get(name).GetNumberAsInt();
            const std::string use = path + ".attributes." + name;
            checkRule(accessor, std::string(name) == "ROTATION" ? rotation : vec3, use);
            const std::size_t n = model_.accessors[std::size_t(accessor)].count;
            if (count && n != *count)
                failAt(use, "has " + std::to_string(n) + " instances where the other attributes have " +
                                std::to_string(*count) + " (they must agree)");
            count = n;
            values[name] = readFloats(accessor);
        }
        if (!count) {
            warn(path + " gives no TRANSLATION, ROTATION or SCALE: the mesh is drawn once, at the node");
            return {glm::mat4(1.f)};
        }
        if (*count > kMaxPrimitives)
            failAt(path, std::to_string(*count) + " instances: at most " + std::to_string(kMaxPrimitives) +
                             " primitives are drawn in all");
        std::vector<glm::mat4> out(*count);
        for (std::size_t i = 0; i < *count; ++i) {
            glm::vec3 t(0.f), s(1.f);
            glm::quat r(1.f, 0.f, 0.f, 0.f);
            if (const auto it = values.find("TRANSLATION"); it != values.end())
                t = glm::vec3(it->second[3 * i], it->second[3 * i + 1], it->second[3 * i + 2]);
            if (const auto it = values.find("SCALE"); it != values.end())
                s = glm::vec3(it->second[3 * i], it->second[3 * i + 1], it->second[3 * i + 2]);
            if (const auto it = values.find("ROTATION"); it != values.end()) {
                const glm::vec4 q(it->second[4 * i], it->second[4 * i + 1], it->second[4 * i + 2], it->second[4 * i + 3]);
                const float len = glm::length(q);
                if (!(len > 1e-12f) || !std::isfinite(len))
                    failAt(path + ".attributes.ROTATION", "instance " + std::to_string(i) + " is not a rotation");
                r = glm::quat(q.w / len, q.x / len, q.y / len, q.z / len);
            }
            out[i] = glm::translate(glm::mat4(1.f), t) * glm::mat4_cast(r) * glm::scale(glm::mat4(1.f), s);
        }
        return out;
    }

    void buildGeometry() {
        std::map<std::pair<int, int>, LocalPrimitive> cache;
        std::size_t bakedTriangles = 0;
        for (int nodeIndex : order_) {
            const Node& node = scene_.nodes[std::size_t(nodeIndex)];
            if (node.mesh < 0) continue;
            // A skin places its mesh (its node's transform and instances do not: glTF).
            const std::vector<glm::mat4> instances =
                node.skin >= 0 ? std::vector<glm::mat4>{glm::mat4(1.f)} : instancesOf(nodeIndex);
            for (std::size_t instance = 0; instance < instances.size(); ++instance)
                bakeNode(nodeIndex, world_[std::size_t(nodeIndex)] * instances[instance], instances.size() > 1 ? int(instance) : -1,
                         cache, bakedTriangles);
        }
        if (!undrawnTargetAttribute_.empty())
            warn(undrawnTargetAttribute_ + ": morph targets of attributes other than POSITION, NORMAL and TANGENT "
                                           "are not drawn (the base values are)");
        if (unskinned_ > 0)
            warn(unskinnedWhere_ + (unskinned_ > 1 ? " and " + std::to_string(unskinned_ - 1) + " more" : "") +
                 ": on a skinned node but without JOINTS_0 and WEIGHTS_0: drawn unskinned, at the node");
    }

    // The node's primitive `p` (its mesh-space `local`) skinned: its skin's vertices,
    // joints and weights, placed at the rest pose (pipeline/motion.h deformVertices).
    Primitive skinnedPrimitive(int nodeIndex, const LocalPrimitive& local) {
        const int skin = scene_.nodes[std::size_t(nodeIndex)].skin;
        const std::size_t joints = scene_.skins[std::size_t(skin)].joints.size();
        for (std::size_t i = 0; i < local.jointIndices.size(); ++i)
            if (local.jointIndices[i] >= joints && local.jointWeights[i] > 0.f)
                failAt(local.jointsPath, "vertex " + std::to_string(i / std::size_t(local.influences)) + " names joint " +
                                             std::to_string(local.jointIndices[i]) + "; skins[" + std::to_string(skin) +
                                             "] has " + std::to_string(joints));
        if (restSkins_.empty()) restSkins_ = skinMatrices(scene_, 0.f, true);
        Primitive prim;
        prim.skin = skin;
        prim.bindPositions = local.positions;
        prim.bindNormals = local.normals;
        prim.bindTangents = local.tangents;
        prim.influences = local.influences;
        prim.jointIndices = local.jointIndices;
        prim.jointWeights = local.jointWeights;
        prim.morphTargets = local.targets;
        prim.morphWeights = restWeights(nodeIndex, local.targets.size());
        deformVertices(prim, {}, restSkins_[std::size_t(skin)], prim.positions, prim.normals, prim.tangents);
        for (const auto& v : prim.positions) {
            if (!isFinite(v)) failAt("skins[" + std::to_string(skin) + "]", "its joints at rest make a vertex non-finite");
            prim.bounds.extend(v);
        }
        prim.indices = local.indices;
        prim.uv0 = local.uv0;
        prim.uv1 = local.uv1;
        prim.colors = local.colors;
        return prim;
    }

    // The most triangles the scene's meshes may bake into world space, instances
    // counted (some 6 GB of vertex data), and the most primitives (each a draw
    // call with buffers of its own): beyond either a file is refused, not swapped to death.
    static constexpr std::size_t kMaxBakedTriangles = std::size_t(100) << 20;
    static constexpr std::size_t kMaxPrimitives = std::size_t(1) << 20;

    // The node's mesh baked into world space by `world` (its instance's, `instance` >= 0, under EXT_mesh_gpu_instancing).
    void bakeNode(int nodeIndex, const glm::mat4& world, int instance, std::map<std::pair<int, int>, LocalPrimitive>& cache,
                  std::size_t& bakedTriangles) {
        const Node& node = scene_.nodes[std::size_t(nodeIndex)];
        const auto& mesh = model_.meshes[std::size_t(node.mesh)];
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
            bakedTriangles += local.indices.size() / 3;
            if (bakedTriangles > kMaxBakedTriangles || scene_.primitives.size() >= kMaxPrimitives)
                failAt("nodes[" + std::to_string(nodeIndex) + "]",
                       "the scene's meshes, drawn at every node and instance, exceed " +
                           std::to_string(kMaxBakedTriangles) + " triangles or " + std::to_string(kMaxPrimitives) +
                           " primitives");

            const bool skinned = node.skin >= 0 && local.influences > 0;
            if (node.skin >= 0 && !skinned && unskinned_++ == 0) unskinnedWhere_ = path;
            Primitive prim = skinned ? skinnedPrimitive(nodeIndex, local) : Primitive();
            prim.name = "mesh " + (mesh.name.empty() ? std::to_string(node.mesh) : inQuotes(mesh.name)) +
                        " primitive " + std::to_string(p) + (instance >= 0 ? " instance " + std::to_string(instance) : "");
            prim.mesh = node.mesh;
            prim.node = nodeIndex;
            prim.material = mesh.primitives[p].material;
            if (skinned) {
                scene_.bounds.extend(prim.bounds);
                scene_.primitives.push_back(std::move(prim));
                continue;
            }
            const std::size_t n = local.positions.size();
            prim.positions.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                glm::vec3 w = glm::vec3(world * glm::vec4(local.positions[i], 1.f));
                if (!isFinite(w))
                    failAt("nodes[" + std::to_string(nodeIndex) + "]" + (instance >= 0 ? ".extensions.EXT_mesh_gpu_instancing" : ""),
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
            prim.colors = local.colors;
            if (!local.targets.empty()) placeTargets(nodeIndex, local, linear, normalsOk ? normalMatrix : glm::mat3(0.f), prim);
            scene_.bounds.extend(prim.bounds);
            scene_.primitives.push_back(std::move(prim));
        }
    }

    // An unskinned primitive's morph targets placed in world space with it: its
    // baked shape becomes the bind shape (Primitive::bindPositions), each
    // displacement goes through the node's linear part (`normalMatrix` for
    // normals, scaled as the baked normal was when it was normalised; zero when
    // the normals were regenerated: their displacements are dropped), and the
    // shape is deformed by the weights at rest.
    void placeTargets(int nodeIndex, const LocalPrimitive& local, const glm::mat3& linear, const glm::mat3& normalMatrix,
                      Primitive& prim) {
        const std::size_t n = prim.positions.size();
        prim.bindPositions = prim.positions;
        prim.bindNormals = prim.normals;
        prim.bindTangents = prim.tangents;
        for (const MorphTarget& t : local.targets) {
            MorphTarget& w = prim.morphTargets.emplace_back();
            for (const auto& d : t.positions) w.positions.push_back(linear * d);
            if (!t.normals.empty() && normalMatrix != glm::mat3(0.f)) {
                w.normals.resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    const float len = glm::length(normalMatrix * local.normals[i]);
                    w.normals[i] = len > 0.f && std::isfinite(len) ? normalMatrix * t.normals[i] / len : glm::vec3(0.f);
                }
            }
            if (!t.tangents.empty() && !prim.tangents.empty() && !local.tangents.empty()) {
                w.tangents.resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    const float len = glm::length(linear * glm::vec3(local.tangents[i]));
                    w.tangents[i] = len > 0.f && std::isfinite(len) ? linear * t.tangents[i] / len : glm::vec3(0.f);
                }
            }
        }
        prim.morphWeights = restWeights(nodeIndex, local.targets.size());
        deformVertices(prim, {}, {}, prim.positions, prim.normals, prim.tangents);
        prim.bounds = Bounds();
        for (std::size_t i = 0; i < n; ++i) {
            if (!isFinite(prim.positions[i]))
                failAt("nodes[" + std::to_string(nodeIndex) + "]", "its morph weights at rest make vertex " +
                                                                    std::to_string(i) + " non-finite");
            prim.bounds.extend(prim.positions[i]);
        }
    }

private:
    const Prepared& prep_;
    const std::vector<glm::mat4>& world_;
    const std::vector<int>& order_;
    int generatedNormals_ = 0;
    std::string undrawnTargetAttribute_;  // the first morph target of an attribute not drawn (TEXCOORD_n, COLOR_n)
    std::vector<std::vector<glm::mat4>> restSkins_;  // every skin's matrices at rest, once a skinned primitive needs them
    int unskinned_ = 0;           // primitives of skinned nodes without JOINTS_0 and WEIGHTS_0
    std::string unskinnedWhere_;  // the first of them
};

}  // namespace

GeometryBuilt buildGeometry(const std::string& file, const Prepared& prep, tinygltf::Model& model,
                            const std::vector<glm::mat4>& world, const std::vector<int>& order, Scene& scene) {
    GeometryBuilder builder(file, prep, model, world, order, scene);
    builder.buildGeometry();
    return {builder.generatedNormals()};
}

}  // namespace vpl::gltf
