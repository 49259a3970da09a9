// The scene builder: the checked tinygltf model becomes a vpl::Scene (pass 3 of io/formats/gltf_loader.cpp).
// Nodes, skins, materials and textures, the geometry (io/formats/gltf/geometry_builder.cpp), lights,
// cameras, animations, and the warnings for what is drawn otherwise than the file describes.
#include "io/formats/gltf/internal.h"

#include "pipeline/geometry.h"
#include "pipeline/keyframes.h"
#include "pipeline/motion.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>

namespace vpl::gltf {

namespace {

class SceneBuilder : BuilderPass {
public:
    SceneBuilder(const std::string& file, const Prepared& prep, tinygltf::Model& model, Scene& scene)
        : BuilderPass(file, model, scene), prep_(prep) {}

    void build() {
        scene_.sourcePath = file_;
        scene_.meshCount = int(model_.meshes.size());
        scene_.extensionsUsed = model_.extensionsUsed;
        scene_.extensionsRequired = model_.extensionsRequired;
        buildNodes();
        buildSkins();
        buildMaterials();
        const GeometryBuilt geometry = buildGeometry(file_, prep_, model_, world_, order_, scene_);
        buildLightsAndCameras();
        buildAnimations();
        if (geometry.generatedNormals > 0)
            warn(std::to_string(geometry.generatedNormals) +
                 " primitive(s) have no NORMAL: area-weighted smooth normals were generated");
        warnNotDrawnAsAuthored();
    }

private:
    // What the file holds that is drawn otherwise than its author made it: one
    // warning per kind, naming where it first occurs and how many more, so that
    // no file renders unlike its author's picture without saying why.
    void warnNotDrawnAsAuthored() {
        std::vector<std::pair<std::string, std::vector<std::string>>> kinds;  // what, where (in file order)
        const auto seen = [&](const std::string& what, const std::string& where) {
            auto it = std::find_if(kinds.begin(), kinds.end(), [&](const auto& k) { return k.first == what; });
            if (it == kinds.end()) it = kinds.insert(kinds.end(), {what, {}});
            it->second.push_back(where);
        };
        // A material extension is drawn when a file may require it (unlit, emissive_strength).
        const auto& rendered = supportedRequiredExtensions();
        std::set<std::string> warnedExtensions;
        for (std::size_t i = 0; i < model_.materials.size(); ++i) {
            const auto& m = model_.materials[i];
            const std::string p = "materials[" + std::to_string(i) + "]";
            if (m.alphaMode == "BLEND")
                seen("alphaMode BLEND is drawn as a see-through layer: the nearest blended surface of each pixel "
                     "over what lies behind it, lit by direct light alone (no bounce on it); blended surfaces cast "
                     "no shadow and reflect no light onto the scene",
                     p);
            // glTF's metallicFactor is 1 where the file gives none; unlit and spec-gloss materials have no metal.
            if (m.pbrMetallicRoughness.metallicFactor > 0 && !m.extensions.count("KHR_materials_unlit") &&
                !m.extensions.count("KHR_materials_pbrSpecularGlossiness"))
                seen("metallic (metallicFactor > 0, glTF's default where none is given): drawn as a diffuse surface "
                     "of its base colour; vplpool renders diffuse reflection alone",
                     p + ".pbrMetallicRoughness.metallicFactor");
            for (const auto& [name, value] : m.extensions) warnedExtensions.insert(name);
            for (const auto& [name, value] : m.extensions)
                if (name == "KHR_materials_pbrSpecularGlossiness")
                    seen(name + " is drawn as its diffuse colour alone (diffuseFactor x diffuseTexture, the base "
                                "colour of a diffuse surface); specular and glossiness are not rendered",
                         p + ".extensions." + name);
                else if (std::find(rendered.begin(), rendered.end(), name) == rendered.end())
                    seen(name + " is not rendered: the material is drawn with its base colour alone",
                         p + ".extensions." + name);
        }
        // Extensions the file uses elsewhere than on its materials, and what becomes of them.
        for (const std::string& name : model_.extensionsUsed) {
            if (warnedExtensions.count(name) ||
                std::find(rendered.begin(), rendered.end(), name) != rendered.end())
                continue;
            // Metadata (rights, feature IDs, properties): nothing to draw.
            static const std::set<std::string> kMetadata = {"KHR_xmp_json_ld", "KHR_xmp", "EXT_mesh_features",
                                                            "EXT_structural_metadata", "EXT_instance_features"};
            if (kMetadata.count(name)) continue;
            if (name == "KHR_materials_variants")
                seen(name + ": its variants are not offered; every primitive is drawn with its default material",
                     "extensionsUsed");
            else if (name == "KHR_texture_basisu" || name == "EXT_texture_webp" || name == "EXT_texture_avif")
                seen(name + " images are not decoded: its textures are drawn with their fallback image, or "
                            "without a texture where the file gives none",
                     "extensionsUsed");
            else
                seen(name + " is not drawn: the scene is drawn without it", "extensionsUsed");
        }
        for (const auto& [what, where] : kinds)
            warn(where.front() + (where.size() > 1 ? " and " + std::to_string(where.size() - 1) + " more" : "") + ": " +
                 what);
    }


    // ---- nodes

    void buildNodes() {
        scene_.nodes.resize(model_.nodes.size());
        for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
            const auto& src = model_.nodes[i];
            Node& n = scene_.nodes[i];
            n.name = src.name;
            n.mesh = src.mesh;
            n.skin = src.skin;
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

    // KHR_materials_pbrSpecularGlossiness (older exporters): its diffuse colour is
    // what its diffuse lobe reflects, so it becomes the base colour (factor and
    // texture, sRGB as base colour is). The extension's published conversion to
    // metallic-roughness mixes the specular colour into the base colour of
    // metallic-looking materials; a renderer that draws diffuse reflection alone
    // shows the model most faithfully by its diffuse colour.
    void diffuseAsBaseColour(const tinygltf::Value& sg, const std::string& path, Material& m) {
        m.baseColorFactor = glm::vec4(1.f);
        if (sg.Has("diffuseFactor")) {
            const tinygltf::Value& f = sg.Get("diffuseFactor");
            for (int k = 0; k < 4; ++k) m.baseColorFactor[k] = float(f.Get(k).GetNumberAsDouble());
        }
        m.baseColorTexture = TextureRef{};
        if (!sg.Has("diffuseTexture")) return;
        const tinygltf::Value& t = sg.Get("diffuseTexture");
        tinygltf::ExtensionMap extensions;
        if (t.Has("extensions"))
            for (const std::string& key : t.Get("extensions").Keys()) extensions[key] = t.Get("extensions").Get(key);
        m.baseColorTexture = textureRef(t.Get("index").GetNumberAsInt(),
                                        t.Has("texCoord") ? t.Get("texCoord").GetNumberAsInt() : 0, extensions,
                                        path + ".diffuseTexture");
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
            if (auto it = src.extensions.find("KHR_materials_pbrSpecularGlossiness"); it != src.extensions.end())
                diffuseAsBaseColour(it->second, p + ".extensions.KHR_materials_pbrSpecularGlossiness", m);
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

    // ---- skins

    void buildSkins() {
        for (std::size_t i = 0; i < model_.skins.size(); ++i) {
            const auto& src = model_.skins[i];
            const std::string p = "skins[" + std::to_string(i) + "]";
            Skin skin;
            skin.name = src.name;
            skin.joints = src.joints;
            skin.inverseBind.assign(skin.joints.size(), glm::mat4(1.f));
            if (src.inverseBindMatrices >= 0) {
                static const TypeRule mat4{TINYGLTF_TYPE_MAT4, true, {}, {}};
                checkRule(src.inverseBindMatrices, mat4, p + ".inverseBindMatrices");
                const std::vector<float> m = readFloats(src.inverseBindMatrices);
                if (m.size() / 16 < skin.joints.size())
                    failAt(p + ".inverseBindMatrices", "holds " + std::to_string(m.size() / 16) + " matrices for " +
                                                           std::to_string(skin.joints.size()) + " joints");
                for (std::size_t j = 0; j < skin.joints.size(); ++j) {
                    for (int k = 0; k < 16; ++k) {
                        const float x = m[j * 16 + std::size_t(k)];
                        if (!std::isfinite(x))
                            failAt(p + ".inverseBindMatrices", "matrix " + std::to_string(j) + " is not finite");
                        glm::value_ptr(skin.inverseBind[j])[k] = x;
                    }
                }
            }
            scene_.skins.push_back(std::move(skin));
        }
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
            constexpr int kWeightsPath = 100;                       // samplerPath of a morph-weights sampler
            for (std::size_t c = 0; c < src.channels.size(); ++c) {
                const auto& ch = src.channels[c];
                std::string cp = p + ".channels[" + std::to_string(c) + "]";
                if (ch.target_node < 0) continue;  // no target: nothing to animate (the spec allows this)
                AnimationPath path;
                if (ch.target_path == "translation") path = AnimationPath::Translation;
                else if (ch.target_path == "rotation") path = AnimationPath::Rotation;
                else if (ch.target_path == "scale") path = AnimationPath::Scale;
                else if (ch.target_path == "weights") {
                    const std::size_t targets = morphTargetCount(ch.target_node);
                    if (targets == 0) {
                        warn(cp + " animates the morph weights of nodes[" + std::to_string(ch.target_node) +
                             "], whose mesh has no morph targets; channel ignored");
                        continue;
                    }
                    int& sp = samplerPath[std::size_t(ch.sampler)];
                    const std::string where = p + ".samplers[" + std::to_string(ch.sampler) + "]";
                    if (sp < 0) {
                        sp = kWeightsPath;
                        anim.samplers[std::size_t(ch.sampler)] =
                            readWeightsSampler(src.samplers[std::size_t(ch.sampler)], targets, where);
                    } else if (sp != kWeightsPath || anim.samplers[std::size_t(ch.sampler)].weightCount != targets) {
                        failAt(cp, "shares a sampler with a channel of another value type");
                    }
                    anim.morphChannels.push_back(MorphChannel{ch.sampler, ch.target_node});
                    continue;
                }
                else failAt(cp + ".target.path", "unknown animation path " + inQuotes(ch.target_path));
                if (scene_.nodes[std::size_t(ch.target_node)].hasMatrix) {
                    warn(cp + " animates nodes[" + std::to_string(ch.target_node) +
                         "], which has a matrix (glTF forbids this); channel ignored");
                    continue;
                }
                int& sp = samplerPath[std::size_t(ch.sampler)];
                if (sp == kWeightsPath) failAt(cp, "shares a sampler with a channel of another value type");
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
            for (const auto& s : anim.samplers)
                if (!s.timesSec.empty()) anim.durationSec = std::max(anim.durationSec, s.timesSec.back());
            scene_.animations.push_back(std::move(anim));
        }
        // Animations move their meshes (pipeline/motion.h), but for a node that is singular at
        // rest (its baked shape is a point) or skinned (the skin warning says so): say so once.
        const std::vector<bool> moved = primitivesMoved(scene_);
        int frozen = 0;
        std::string example;
        std::vector<char> seen(scene_.nodes.size(), 0);
        for (std::size_t i = 0; i < scene_.primitives.size(); ++i) {
            const int n = scene_.primitives[i].node;
            if (moved[i] || seen[std::size_t(n)] || scene_.nodes[std::size_t(n)].skin >= 0) continue;
            if (!animatedBelow(n, animatedNodes)) continue;
            seen[std::size_t(n)] = 1;
            ++frozen;
            if (example.empty()) example = "nodes[" + std::to_string(n) + "]";
        }
        if (frozen > 0)
            warn(example + (frozen > 1 ? " and " + std::to_string(frozen - 1) + " more" : "") +
                 ": animated, but its transform at rest is singular (scale 0), so its mesh was baked to a point: "
                 "drawn at rest, not moved");
        scene_.bounds.extend(boundsOverMotion(scene_));
    }

    // Whether `node` or one of its ancestors is the target of an animation channel.
    bool animatedBelow(int node, const std::set<int>& animated) const {
        std::size_t steps = 0;
        for (int n = node; n >= 0 && steps <= scene_.nodes.size(); n = scene_.nodes[std::size_t(n)].parent, ++steps)
            if (animated.count(n)) return true;
        return false;
    }

    // The morph targets of `node`'s mesh (its first primitive's: glTF asks every
    // primitive of a mesh for the same number), 0 without a mesh.
    std::size_t morphTargetCount(int node) const {
        const int mesh = model_.nodes[std::size_t(node)].mesh;
        if (mesh < 0 || model_.meshes[std::size_t(mesh)].primitives.empty()) return 0;
        return model_.meshes[std::size_t(mesh)].primitives[0].targets.size();
    }

    // A sampler of morph weights: `count` per key (3 x count for CUBICSPLINE).
    AnimationSampler readWeightsSampler(const tinygltf::AnimationSampler& src, std::size_t count, const std::string& p) {
        AnimationSampler s = readTimes(src, p);
        constexpr int B = TINYGLTF_COMPONENT_TYPE_BYTE, UB = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      S = TINYGLTF_COMPONENT_TYPE_SHORT, US = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        static const TypeRule weightRule{TINYGLTF_TYPE_SCALAR, true, {B, UB, S, US}, {}};
        checkRule(src.output, weightRule, p + ".output");
        s.weights = readFloats(src.output);
        s.weightCount = count;
        const std::size_t keys = s.timesSec.size();
        const std::size_t perKey = s.interpolation == Interpolation::CubicSpline ? 3 : 1;
        if (s.weights.size() != keys * perKey * count)
            failAt(p + ".output", std::to_string(s.weights.size()) + " weights for " + std::to_string(keys) + " keys of " +
                                      std::to_string(count) + " morph targets (needs " +
                                      std::to_string(keys * perKey * count) + ")");
        for (std::size_t i = 0; i < s.weights.size(); ++i)
            if (!std::isfinite(s.weights[i])) failAt(p + ".output", "weight " + std::to_string(i) + " is not finite");
        return s;
    }

    // A sampler's interpolation and key times (checked: finite, not negative, not decreasing).
    AnimationSampler readTimes(const tinygltf::AnimationSampler& src, const std::string& p) {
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
        return s;
    }

    AnimationSampler readSampler(const tinygltf::AnimationSampler& src, AnimationPath path, const std::string& p) {
        AnimationSampler s = readTimes(src, p);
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

    const Prepared& prep_;
    std::vector<glm::mat4> world_;
    std::vector<char> reachable_;
    std::vector<int> order_;  // reachable nodes, by index
    std::map<std::pair<int, int>, int> textureMap_;  // (glTF image, sampler) -> Scene::textures
    std::map<int, int> imageTexture_;  // glTF image -> first Scene::textures using its pixels
};

}  // namespace

void buildScene(const std::string& file, const Prepared& prep, tinygltf::Model& model, Scene& scene) {
    SceneBuilder(file, prep, model, scene).build();
}

}  // namespace vpl::gltf
