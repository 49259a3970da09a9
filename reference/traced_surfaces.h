#pragma once
// The scene's surfaces as the reference tracer reads them (internal to
// reference/): textures decoded to linear floats and sampled as the GPU's
// samplers do, each Embree geometry's primitive, material and textures with
// its base colour as material.glsl computes it, and the Embree filters that
// let rays through alpha-masked holes and (but for camera rays) BLEND surfaces.
#include "pipeline/scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace vpl::ref {

// glTF sampler wrap modes (GL enums).
constexpr int kRepeat = 10497, kClampToEdge = 33071, kMirroredRepeat = 33648;
constexpr int kNearest = 9728;

// A texture decoded to linear floats: colour textures through the sRGB curve
// (GL_SRGB8_ALPHA8 decodes before filtering, so this filters the same
// values), data textures (normal maps) as value / 255. Alpha is never decoded.
struct FloatTexture {
    int width = 0, height = 0;
    int wrapS = kRepeat, wrapT = kRepeat;
    bool nearest = false;
    std::vector<glm::vec4> texels;

    static int wrap(int i, int n, int mode) {
        if (mode == kClampToEdge) return std::clamp(i, 0, n - 1);
        if (mode == kMirroredRepeat) {
            const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
            return m < n ? m : 2 * n - 1 - m;
        }
        return ((i % n) + n) % n;
    }
    glm::vec4 texel(int x, int y) const {
        return texels[std::size_t(wrap(y, height, wrapT)) * width + wrap(x, width, wrapS)];
    }
    // Level 0 only: no mip maps (the GPU's trilinear minification is a
    // pre-filter; the reference's jittered pixel samples average instead).
    glm::vec4 sample(glm::vec2 uv) const {
        if (texels.empty()) return glm::vec4(0.f);
        if (!std::isfinite(uv.x)) uv.x = 0.f;
        if (!std::isfinite(uv.y)) uv.y = 0.f;
        // Keep the coordinates small so the integer conversions below cannot overflow.
        uv = glm::clamp(uv, glm::vec2(-1e6f), glm::vec2(1e6f));
        const float x = uv.x * float(width), y = uv.y * float(height);
        if (nearest) return texel(int(std::floor(x)), int(std::floor(y)));
        const float fx = x - 0.5f, fy = y - 0.5f;
        const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
        const float tx = fx - float(x0), ty = fy - float(y0);
        const glm::vec4 a = glm::mix(texel(x0, y0), texel(x0 + 1, y0), tx);
        const glm::vec4 b = glm::mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), tx);
        return glm::mix(a, b, ty);
    }
};

// `tex` decoded (`srgb`: through the sRGB curve; alpha never).
FloatTexture decodeTexture(const Texture& tex, bool srgb);

struct Geometry {
    const Primitive* primitive = nullptr;
    const Material* material = nullptr;
    int primitiveIndex = -1;
    std::vector<std::uint32_t> indices;  // triangles with in-range indices, as given to Embree
    const FloatTexture* baseColor = nullptr;
    const FloatTexture* emissive = nullptr;
    const FloatTexture* normalMap = nullptr;

    glm::vec2 uvAt(const TextureRef& ref, unsigned tri, float u, float v) const {
        const auto& set = ref.texCoord == 1 ? primitive->uv1 : primitive->uv0;
        if (set.empty()) return (ref.uvFromTexCoord * glm::vec3(0.f, 0.f, 1.f));
        const std::uint32_t* i = &indices[std::size_t(tri) * 3];
        const glm::vec2 uv = set[i[0]] * (1.f - u - v) + set[i[1]] * u + set[i[2]] * v;
        return glm::vec2(ref.uvFromTexCoord * glm::vec3(uv, 1.f));
    }
    // Factor times texture times COLOR_0, as material.glsl has it.
    glm::vec4 baseColorAt(unsigned tri, float u, float v) const {
        glm::vec4 base = material->baseColorFactor;
        if (baseColor) base *= baseColor->sample(uvAt(material->baseColorTexture, tri, u, v));
        if (!primitive->colors.empty()) {
            const std::uint32_t* i = &indices[std::size_t(tri) * 3];
            // From the first corner, so a colour the three corners share is that colour exactly.
            const glm::vec4 c0 = primitive->colors[i[0]];
            base *= c0 + (primitive->colors[i[1]] - c0) * u + (primitive->colors[i[2]] - c0) * v;
        }
        return base;
    }
};

// What a ray may hit: only camera rays see alphaMode BLEND surfaces (the blend
// layer, gpu/gbuffer.h); bounce and shadow rays pass through them, as the GPU's
// light passes do not draw them. Rays through intersect filters start with this context.
struct RayContext {
    RTCIntersectContext embree;  // first: Embree hands the filters a pointer to it
    bool seeBlend = false;
};

// Alpha mask: a hit whose base colour alpha is below the cut-off is no hit,
// for camera, bounce and shadow rays alike (the geometry's user data is its Geometry).
void alphaMaskFilter(const RTCFilterFunctionNArguments* args);
// BLEND: no hit unless the RayContext sees blend; no shadow ever.
void blendIntersectFilter(const RTCFilterFunctionNArguments* args);
void blendOccludedFilter(const RTCFilterFunctionNArguments* args);

}  // namespace vpl::ref
