#pragma once
// A scene description (meshes, materials, a node tree, punctual lights, a
// perspective camera) written as GLB bytes: binary glTF 2.0, each mesh one
// triangle primitive, compressed with KHR_draco_mesh_compression by default.
//
// Output is deterministic: the same description and options give the same
// bytes (JSON keys are sorted, Draco's encoder is deterministic).
#include "pipeline/procedural.h"
#include "pipeline/scene.h"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vpl {

// An image stored in the GLB's binary chunk, its bytes as they are (a PNG or a JPEG).
struct GlbImage {
    std::string name;
    std::string mimeType = "image/png";  // "image/png" or "image/jpeg"
    std::vector<std::uint8_t> bytes;
};

// A texture: an image and how it is sampled (glTF's sampler enums). The
// defaults repeat and filter trilinearly, as glTF viewers do without a sampler.
struct GlbTexture {
    int image = -1;        // index into GlbScene::images
    int wrapS = 10497;     // REPEAT; 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT
    int wrapT = 10497;
    int magFilter = 9729;  // LINEAR
    int minFilter = 9987;  // LINEAR_MIPMAP_LINEAR
};

// Metallic-roughness material; the defaults are a matte dielectric (metallic 0,
// roughness 1), the Lambert-like surface VPLs assume. Texture indices point
// into GlbScene::textures (-1: none) and read TEXCOORD_0.
struct GlbMaterial {
    std::string name;
    glm::vec4 baseColorFactor{1.f};  // linear albedo, alpha
    int baseColorTexture = -1;       // sRGB colour, alpha in A
    float metallicFactor = 0.f;
    float roughnessFactor = 1.f;
    int normalTexture = -1;          // tangent space, linear
    float normalScale = 1.f;
    glm::vec3 emissiveFactor{0.f};
    AlphaMode alphaMode = AlphaMode::Opaque;
    float alphaCutoff = 0.5f;        // Mask only
    bool doubleSided = false;
};

// One glTF mesh with a single TRIANGLES primitive. normals and uvs may be empty
// (then not written); otherwise they must match positions in length.
struct GlbMesh {
    std::string name;
    MeshData data;
    int material = -1;  // index into GlbScene::materials, -1 = glTF default material
    // Draco only. 0: Draco's own grid, 2^bits steps across the mesh's largest
    // extent, so that e.g. y = 3 in a 4 m wide room comes back as 2.99994 and
    // pieces meant to meet leave hairline cracks. > 0: positions are quantised
    // on multiples of this step (metres) from an origin that is itself a
    // multiple, so coordinates on that grid come back exact to float rounding
    // in every mesh that uses the same step (more bits are used where needed).
    float positionGridM = 0.f;
};

// A KHR_lights_punctual light (glTF units: candela for point/spot, lux for directional).
struct GlbLight {
    std::string name;
    LightType type = LightType::Point;
    glm::vec3 color{1.f};
    float intensity = 1.f;
    float range = 0.f;  // 0 = infinite (not written)
    float innerConeRad = 0.f;
    float outerConeRad = 0.7853981633974483f;
};

// A perspective camera; glTF cameras look down their node's -Z with +Y up.
struct GlbCamera {
    std::string name;
    float yfovRad = 0.8f;
    float aspect = 0.f;  // 0 = not written (the viewer's aspect)
    float znear = 0.01f;
    float zfar = 0.f;    // 0 = infinite (not written)
};

struct GlbNode {
    std::string name;
    glm::vec3 translation{0.f};
    glm::quat rotation{1.f, 0.f, 0.f, 0.f};  // w, x, y, z (written x, y, z, w)
    glm::vec3 scale{1.f};
    std::vector<int> children;
    int mesh = -1, light = -1, camera = -1;
};

struct GlbScene {
    std::string generator = "vplpool";  // asset.generator
    std::vector<GlbImage> images;
    std::vector<GlbTexture> textures;
    std::vector<GlbMaterial> materials;
    std::vector<GlbMesh> meshes;
    std::vector<GlbLight> lights;
    std::vector<GlbCamera> cameras;
    std::vector<GlbNode> nodes;
    // Nodes of the single glTF scene; empty = every node that is nobody's child.
    std::vector<int> rootNodes;
};

struct GlbWriteOptions {
    // false: plain accessors and bufferViews (float32 attributes, uint32
    // indices), bit-exact with the input; true: KHR_draco_mesh_compression,
    // listed in extensionsUsed and extensionsRequired.
    bool draco = true;
    int positionQuantizationBits = 14;
    int normalQuantizationBits = 10;
    int texcoordQuantizationBits = 12;
    int dracoEncodeSpeed = 5;  // 0 (best compression) .. 10 (fastest); 5 = edgebreaker
    int dracoDecodeSpeed = 5;
};

// The GLB bytes of `scene`. Throws InputError (file "GLB writer", jsonPath of
// the offending element, e.g. "meshes[2].indices") for an inconsistent
// description: an index out of range (a mesh's material, a material's texture,
// a texture's image), an image without bytes, attribute arrays of different lengths,
// an empty mesh, a node listed as a child twice or its own ancestor. Throws
// RuntimeFailure if Draco fails to encode or to read back its own output.
std::vector<std::uint8_t> writeGlb(const GlbScene& scene, const GlbWriteOptions& options = {});

}  // namespace vpl
