#include "reference/traced_surfaces.h"

#include "pipeline/display.h"

namespace vpl::ref {

FloatTexture decodeTexture(const Texture& tex, bool srgb) {
    FloatTexture t;
    if (tex.width <= 0 || tex.height <= 0 || tex.rgba8.size() != std::size_t(tex.width) * tex.height * 4) return t;
    t.width = tex.width;
    t.height = tex.height;
    t.wrapS = tex.wrapS;
    t.wrapT = tex.wrapT;
    t.nearest = tex.magFilter == kNearest;
    float lut[256];
    for (int i = 0; i < 256; ++i) lut[i] = srgb ? srgbDecode(float(i) / 255.f) : float(i) / 255.f;
    t.texels.resize(std::size_t(tex.width) * tex.height);
    for (std::size_t i = 0; i < t.texels.size(); ++i) {
        const std::uint8_t* p = &tex.rgba8[i * 4];
        t.texels[i] = glm::vec4(lut[p[0]], lut[p[1]], lut[p[2]], float(p[3]) / 255.f);
    }
    return t;
}

void alphaMaskFilter(const RTCFilterFunctionNArguments* args) {
    const auto* g = static_cast<const Geometry*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned tri = RTCHitN_primID(args->hit, args->N, i);
        const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
        if (g->baseColorAt(tri, u, v).w < g->material->alphaCutoff) args->valid[i] = 0;
    }
}

void blendIntersectFilter(const RTCFilterFunctionNArguments* args) {
    if (reinterpret_cast<const RayContext*>(args->context)->seeBlend) return;
    for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
}

void blendOccludedFilter(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
}

}  // namespace vpl::ref
