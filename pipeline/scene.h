#pragma once
// The scene model every layer shares. io/ fills it from glTF (or the
// procedural generators), gpu/ draws it, pipeline/ evaluates it over time.
// Units follow glTF: metres (scene units), radians, candela for point and spot
// lights, lux for directional lights, linear baseColor albedo.
#include "pipeline/environment.h"
#include "pipeline/volume.h"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace vpl {

struct Bounds {
    glm::vec3 min{std::numeric_limits<float>::max()};
    glm::vec3 max{-std::numeric_limits<float>::max()};
    bool empty() const { return min.x > max.x; }
    void extend(const glm::vec3& p) { min = glm::min(min, p); max = glm::max(max, p); }
    void extend(const Bounds& b) { if (!b.empty()) { extend(b.min); extend(b.max); } }
    glm::vec3 center() const { return empty() ? glm::vec3(0) : (min + max) * 0.5f; }
    glm::vec3 size() const { return empty() ? glm::vec3(0) : max - min; }
    float radius() const { return empty() ? 0.f : glm::length(max - min) * 0.5f; }
};

// Decoded 8-bit RGBA pixels; colour space is decided by the material slot that uses it.
struct Texture {
    std::string name;    // image name or URI, for messages
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba8;  // width*height*4
    // glTF sampler values (GL enums as glTF stores them).
    int wrapS = 10497;   // REPEAT
    int wrapT = 10497;
    int minFilter = 9987;  // LINEAR_MIPMAP_LINEAR
    int magFilter = 9729;  // LINEAR
};

struct TextureRef {
    int texture = -1;   // index into Scene::textures, -1 = none
    int texCoord = 0;   // 0 or 1 (after KHR_texture_transform's texCoord override)
    // KHR_texture_transform as uv' = uvFromTexCoord * vec3(uv, 1).
    glm::mat3 uvFromTexCoord{1.f};
    float scale = 1.f;  // normalTexture.scale
    bool valid() const { return texture >= 0; }
};

enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
    std::string name;
    glm::vec4 baseColorFactor{1.f};   // linear
    TextureRef baseColorTexture;      // sRGB-encoded
    glm::vec3 emissiveFactor{0.f};    // linear, already multiplied by KHR_materials_emissive_strength
    TextureRef emissiveTexture;       // sRGB-encoded
    TextureRef normalTexture;         // linear, tangent space
    bool unlit = false;               // KHR_materials_unlit: shown as base colour, reflects nothing
    bool doubleSided = false;
    AlphaMode alphaMode = AlphaMode::Opaque;
    float alphaCutoff = 0.5f;
    // The ground's as a shadow catcher (pipeline/ground.h): lit, shadowed and
    // bouncing like any surface, but seen only through what the scene does to it.
    bool shadowCatcher = false;
};

// A morph target: displacements of its primitive's vertices (each array empty
// or one per vertex), in the space of Primitive::bindPositions.
struct MorphTarget {
    std::vector<glm::vec3> positions, normals, tangents;
    bool operator==(const MorphTarget&) const = default;
};

// One triangle list in world space at the rest pose (node transforms are baked
// at load time; animations move it rigidly from there: pipeline/motion.h).
// Attribute arrays are either empty or positions.size() long.
struct Primitive {
    std::string name;      // "mesh 'Name' primitive 0" for messages
    int mesh = -1;         // glTF mesh index
    int node = -1;         // glTF node that instanced it
    int material = -1;     // -1 = glTF default material
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;   // unit length, generated when absent
    std::vector<glm::vec4> tangents;  // xyz unit, w = handedness; generated when a normal map needs them
    std::vector<glm::vec2> uv0;
    std::vector<glm::vec2> uv1;
    // COLOR_0, linear RGBA (alpha 1 where the file gives RGB), multiplied into the
    // base colour wherever albedo is read; empty: white.
    std::vector<glm::vec4> colors;
    std::vector<std::uint32_t> indices;  // triangle list
    Bounds bounds;
    // A deformed primitive (deforms(): skinned, or with morph targets) keeps the
    // shape its deformation starts from in bindPositions, bindNormals and
    // bindTangents (pipeline/motion.h deformVertices): in mesh space for a
    // skinned one, at its rest placement in world space for an unskinned one
    // (the node transform baked in, as positions are). positions, normals and
    // tangents above are it deformed at the rest pose.
    // A skinned primitive (skin >= 0, an index into Scene::skins) has per vertex
    // `influences` (4 or 8) joints, as indices into the skin's joints, with
    // their weights (JOINTS_n, WEIGHTS_n).
    int skin = -1;
    std::vector<glm::vec3> bindPositions, bindNormals;
    std::vector<glm::vec4> bindTangents;
    int influences = 0;
    std::vector<std::uint16_t> jointIndices;  // positions.size() x influences
    std::vector<float> jointWeights;          // positions.size() x influences
    // Morph targets (added to the bind shape before skinning, glTF's order),
    // and their weights at rest: the node's `weights`, else the mesh's, else 0.
    std::vector<MorphTarget> morphTargets;
    std::vector<float> morphWeights;  // one per target

    bool deforms() const { return skin >= 0 || !morphTargets.empty(); }
};

// A glTF skin: its joints (node indices) and their inverse bind matrices.
struct Skin {
    std::string name;
    std::vector<int> joints;
    std::vector<glm::mat4> inverseBind;  // one per joint; identity where the file gives none
};

enum class LightType { Point, Spot, Directional };

struct Light {
    std::string name;
    LightType type = LightType::Point;
    glm::vec3 color{1.f};      // linear
    float intensity = 1.f;     // cd (point, spot) or lx (directional)
    float range = 0.f;         // 0 = infinite
    float innerConeRad = 0.f;  // spot only, half angles as in glTF
    float outerConeRad = 0.7853981633974483f;
    int node = -1;             // glTF node carrying it, -1 = none (config light)
};

struct Camera {
    std::string name;
    bool perspective = true;
    float yfovRad = 0.8f;
    float aspect = 0.f;   // 0 = use the output's aspect
    float znear = 0.01f;
    float zfar = 0.f;     // 0 = infinite
    float xmag = 1.f, ymag = 1.f;  // orthographic half extents
    int node = -1;
};

struct Node {
    std::string name;
    int parent = -1;
    std::vector<int> children;
    glm::vec3 translation{0.f};
    glm::quat rotation{1.f, 0.f, 0.f, 0.f};  // w, x, y, z
    glm::vec3 scale{1.f};
    glm::mat4 matrix{1.f};
    bool hasMatrix = false;
    int mesh = -1, camera = -1, light = -1;
    int skin = -1;  // glTF skin index (its meshes are deformed: pipeline/motion.h)
};

// Interpolation shared by glTF animation samplers and config keyframe paths.
enum class Interpolation { Step, Linear, CatmullRom, CubicSpline };

struct AnimationSampler {
    Interpolation interpolation = Interpolation::Linear;
    std::vector<float> timesSec;
    // One vec4 per key (vec3 paths use xyz; rotations are x,y,z,w as in glTF).
    // CUBICSPLINE stores in-tangent, value, out-tangent per key (3 per key).
    std::vector<glm::vec4> values;
    // A morph-weights sampler's values instead: per key (3 per key for
    // CUBICSPLINE, as above) `weightCount` weights, one per morph target.
    std::vector<float> weights;
    std::size_t weightCount = 0;
};

enum class AnimationPath { Translation, Rotation, Scale };

struct AnimationChannel {
    int sampler = -1;
    int node = -1;
    AnimationPath path = AnimationPath::Translation;
};

// A channel of morph-target weights: its sampler's `weights` drive the morph
// targets of the node's mesh (pipeline/motion.h).
struct MorphChannel {
    int sampler = -1;
    int node = -1;
};

struct Animation {
    std::string name;
    std::vector<AnimationSampler> samplers;
    std::vector<AnimationChannel> channels;  // translation, rotation, scale
    std::vector<MorphChannel> morphChannels;
    float durationSec = 0.f;
};

struct Scene {
    std::string sourcePath;  // file it came from, or "generated:NAME"
    // Every file the loader read, canonical and absolute, each once: the scene
    // file (none when loaded from memory), then the buffers and images its URIs
    // name, then the config's .vdb volume files (io/formats/scene_source). Data URIs and
    // GLB chunks are inside the scene file.
    std::vector<std::string> sourceFiles;
    std::vector<Node> nodes;
    std::vector<int> rootNodes;  // nodes of the displayed glTF scene
    std::vector<Primitive> primitives;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Light> lights;
    std::vector<Camera> cameras;
    std::vector<Animation> animations;
    std::vector<Skin> skins;
    // Participating media from the config's `volumes:` (pipeline/volume.h);
    // empty for a scene without volumes, which then runs no volume code.
    std::vector<Volume> volumes;
    // The environment light from the config's `environment:` (pipeline/environment.h);
    // null without one. Shared: a scene posed for a frame keeps the same image.
    std::shared_ptr<const Environment> environment;
    std::vector<std::string> extensionsUsed;
    std::vector<std::string> extensionsRequired;
    std::vector<std::string> warnings;  // things skipped or repaired while loading
    int meshCount = 0;                  // glTF meshes (primitives are per instance)
    Bounds bounds;                      // world bounds of all primitives
    // The bounds of what is shown, which the automatic camera frames and the
    // studio rig lights: all but an added ground (pipeline/ground.h); empty: `bounds`.
    Bounds subjectBounds;
    const Bounds& subject() const { return subjectBounds.empty() ? bounds : subjectBounds; }

    std::size_t triangleCount() const;
};

}  // namespace vpl
