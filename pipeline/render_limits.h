#pragma once
// The limits a render's settings must keep, each stated once (docs/config.md,
// docs/cli.md):
// - the VPL counts, checked by the YAML reader, the command-line overrides and
//   the bench alike (checkVplCounts);
// - what the GL device allows and the memory budget of the frame's buffers,
//   checked once a context exists and before the renderer allocates anything
//   (checkRenderFits).
// Each throws InputError at the setting's place: the config's line and key,
// the option, or the config file for a default.
#include "pipeline/config.h"

#include <cstdint>

namespace vpl {

inline constexpr int kMinVpls = 1, kMaxVpls = 4096;
inline constexpr int kMaxUnpooledVpls = 4096;
// render.interleave: k x k VPL subsets; beyond 8 the 64 subsets of a few
// hundred VPLs hold a handful each and the filter's window blurs 8 pixels.
inline constexpr int kMaxInterleave = 8;
// render.near_field_rays: rays per pixel for the light the clamp removes (0 = off).
inline constexpr int kMaxNearFieldRays = 64;

// In order:
// 1. vplCount is in kMinVpls..kMaxVpls, unpooledVpls in 0..kMaxUnpooledVpls;
// 2. an unpooledVpls that was set (unpooledVplsWhere names a place) is below
//    vplCount, in every mode;
// 3. in pooled mode the pool (vplCount - unpooledVpls) holds at least one VPL,
//    also when unpooledVpls is the default (then reported at vplCount's place).
void checkVplCounts(const RenderSettings& settings);

// Layers of the texture array of VPL shadow maps the renderer allocates: the
// pool's capacity in pooled mode, every VPL in allsm, none otherwise.
int vplShadowLayers(const RenderSettings& settings);

// What the GL device allows, read once the context exists. 0: not known, not checked.
struct DeviceLimits {
    int maxTextureSize = 0;         // GL_MAX_TEXTURE_SIZE
    int maxRenderbufferSize = 0;    // GL_MAX_RENDERBUFFER_SIZE
    int maxViewportWidth = 0, maxViewportHeight = 0;  // GL_MAX_VIEWPORT_DIMS
    int maxArrayTextureLayers = 0;  // GL_MAX_ARRAY_TEXTURE_LAYERS
};

// The buffers of one frame, per pixel: the G-buffer (position, normal, albedo,
// emission, depth; 52 bytes), the reflected-light, linear and display targets
// (36), their read-back copies and the PNG and EXR encoders' output. Measured:
// a render's peak resident memory grows by 125 bytes per pixel on llvmpipe
// (which keeps the GPU's buffers in host memory) from 1024x1024 to 2896x2896.
inline constexpr std::uint64_t kFrameBytesPerPixel = 128;
// At most this much for the frame's buffers: 2^25 pixels, so 8K UHD
// (7680x4320) and 8192x4096 fit and 8192x8192 does not.
inline constexpr std::uint64_t kFrameBudgetBytes = std::uint64_t(4) << 30;

// An environment's directional lights (render.environment_lights) each hold a
// shadow map (GL_DEPTH_COMPONENT32F: 4 bytes a texel) and, in the modes that
// bounce, a kept RSM (position, normal, flux: 44 bytes a texel, host memory):
// together within kEnvironmentMapsBudgetBytes.
inline constexpr std::uint64_t kShadowMapBytesPerTexel = 4, kRsmBytesPerTexel = 44;
inline constexpr std::uint64_t kEnvironmentMapsBudgetBytes = std::uint64_t(4) << 30;
std::uint64_t environmentMapsBytes(const Config& config);

// The resolution (width and height each at most the device's texture,
// renderbuffer and viewport size; the frame's buffers within kFrameBudgetBytes),
// the VPL shadow-map layers (vplShadowLayers at most maxArrayTextureLayers) and
// an environment's maps (environmentMapsBytes within kEnvironmentMapsBudgetBytes,
// reported at the config's `environment:`).
void checkRenderFits(const Config& config, const DeviceLimits& limits);

}  // namespace vpl
