// What the renderer (C++, gpu/) and the shaders (GLSL, gpu/shaders/) must
// number and lay out alike, written once: the structs the renderer
// uploads and the constants for light types, shadow kinds, tone maps and
// buffer bindings. C++ includes it as "gpu/shaders/host_device_shared.h";
// shaders as "host_device_shared.h", embedded like every shader file. Values
// that pipeline/ owns (LightType, ToneMap) are taken from pipeline/ on the
// C++ side, and a static_assert there checks the GLSL literal agrees.
#ifndef VPL_HOST_DEVICE_SHARED_H
#define VPL_HOST_DEVICE_SHARED_H

#ifdef __cplusplus
// Angle brackets: the shader assembler expands only quoted includes.
#include <glm/glm.hpp>
#include <pipeline/bvh.h>
#include <pipeline/config.h>
#include <pipeline/scene.h>

#include <cstddef>

namespace vpl::gpu {
using vec4 = glm::vec4;
#define VPL_SHARED_INT(name, value) inline constexpr int name = value
// pipeline/'s enumerator is the truth; the GLSL side gets `glslValue`.
// (No # stringizing here: the GLSL preprocessor rejects it even where skipped.)
#define VPL_SHARED_ENUM(name, glslValue, enumerator) \
    inline constexpr int name = int(enumerator);      \
    static_assert(name == (glslValue), "host_device_shared.h: a GLSL value disagrees with pipeline/")
#else
#define VPL_SHARED_INT(name, value) const int name = value
#define VPL_SHARED_ENUM(name, glslValue, enumerator) const int name = glslValue
#endif

// Light kinds (uLightType), as pipeline/scene.h's LightType.
VPL_SHARED_ENUM(LIGHT_POINT, 0, vpl::LightType::Point);
VPL_SHARED_ENUM(LIGHT_SPOT, 1, vpl::LightType::Spot);
VPL_SHARED_ENUM(LIGHT_DIRECTIONAL, 2, vpl::LightType::Directional);

// Shadow-map kinds (uShadowKind).
VPL_SHARED_INT(SHADOW_NONE, 0);
VPL_SHARED_INT(SHADOW_2D, 1);    // perspective (spot) or orthographic (directional) depth map
VPL_SHARED_INT(SHADOW_CUBE, 2);  // distance cube map (point lights, spots too wide for one frustum)

// Tone maps (uToneMap), as pipeline/config.h's ToneMap.
VPL_SHARED_ENUM(TONE_MAP_ACES, 0, vpl::ToneMap::Aces);  // Narkowicz's fit
VPL_SHARED_ENUM(TONE_MAP_REINHARD, 1, vpl::ToneMap::Reinhard);
VPL_SHARED_ENUM(TONE_MAP_CLAMP, 2, vpl::ToneMap::Clamp);
VPL_SHARED_ENUM(TONE_MAP_PBR_NEUTRAL, 3, vpl::ToneMap::PbrNeutral);  // Khronos PBR Neutral

// The gathers read the VPL buffer as uniform blocks of VPLS_PER_CHUNK VPLs,
// one pass per chunk: llvmpipe loads a uniform block's element at a loop
// index as one vector gather, where a storage buffer's (or shared memory's)
// costs a branchy loop over the lanes per component (docs/benchmarks.md has
// the gain). 816 x 80 bytes = 65,280: under GL_MAX_UNIFORM_BLOCK_SIZE where it
// is 64 KiB, and a multiple of a 256-byte offset alignment; VplLighting checks
// both limits.
VPL_SHARED_INT(VPL_UNIFORM_BINDING, 0);
VPL_SHARED_INT(VPLS_PER_CHUNK, 816);

// The near-field shader walks pipeline/bvh.h's hierarchy with a fixed stack of
// one entry per level, which the build keeps the tree within.
VPL_SHARED_ENUM(BVH_MAX_DEPTH, 48, vpl::kBvhMaxDepth);

// One VPL as the gathers read it from their uniform block, std140 (std430 alike): five vec4s.
struct GpuVpl {
    vec4 positionLayer;  // xyz render space, w = shadow-map layer (-1: no visibility)
    vec4 normal;         // xyz
    vec4 flux;           // rgb
    vec4 tangent;        // xyz: the local frame the shadow-map faces were rendered in
    vec4 bitangent;
};

#ifdef __cplusplus
static_assert(sizeof(GpuVpl) == 80, "GpuVpl: std140 array stride of five vec4s");
static_assert(offsetof(GpuVpl, positionLayer) == 0 && offsetof(GpuVpl, normal) == 16 &&
                  offsetof(GpuVpl, flux) == 32 && offsetof(GpuVpl, tangent) == 48 &&
                  offsetof(GpuVpl, bitangent) == 64,
              "GpuVpl: std140 offsets of five vec4s");
}  // namespace vpl::gpu
#endif
#undef VPL_SHARED_INT
#undef VPL_SHARED_ENUM
#endif
