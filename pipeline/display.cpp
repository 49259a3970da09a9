#include "pipeline/display.h"

#include <algorithm>
#include <cmath>

namespace vpl {

namespace {

// Khronos PBR Neutral (KhronosGroup/ToneMapping, PBR_Neutral/README.md): the
// Fresnel offset f (F90 = 0.04) comes off; below the compression start Ks =
// 0.8 - F90 the colour is kept as is, above it the peak channel is compressed
// to pn and the colour blends towards pn-grey as it saturates (Kd = 0.15).
// Written operation for operation as resolve.frag.glsl's, so both round alike.
glm::vec3 pbrNeutral(glm::vec3 c) {
    const float startCompression = 0.8f - 0.04f, desaturation = 0.15f;
    const float x = std::min(c.x, std::min(c.y, c.z));
    const float offset = x < 0.08f ? x - 6.25f * x * x : 0.04f;
    c -= offset;
    const float peak = std::max(c.x, std::max(c.y, c.z));
    if (peak < startCompression) return c;
    const float d = 1.f - startCompression;
    const float newPeak = 1.f - d * d / (peak + d - startCompression);
    c *= newPeak / peak;
    const float g = 1.f - 1.f / (desaturation * (peak - newPeak) + 1.f);
    return glm::mix(c, glm::vec3(newPeak), g);
}

// A coverage as display.h takes it: clamped to [0, 1], non-finite as 0.
float coverage(float a) { return std::isfinite(a) ? std::clamp(a, 0.f, 1.f) : 0.f; }

}  // namespace

glm::vec3 toneMap(const glm::vec3& exposed, ToneMap op) {
    // Bounded first, as resolve.frag.glsl does: ACES squares x, which
    // overflows above 1.8e19 (then Inf / Inf is NaN, and NaN clamps to 0);
    // ACES is already 1 from x = 7.3 on.
    const glm::vec3 x = glm::min(exposed, glm::vec3(op == ToneMap::Aces ? 64.f : 1e30f));
    glm::vec3 m;
    switch (op) {
        case ToneMap::Aces: m = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f); break;
        case ToneMap::Reinhard: m = x / (1.f + x); break;
        case ToneMap::Clamp: m = x; break;
        case ToneMap::PbrNeutral: m = pbrNeutral(x); break;
    }
    return glm::clamp(m, 0.f, 1.f);
}

float srgbEncode(float c) {
    c = std::clamp(c, 0.f, 1.f);
    return c < 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
}

float srgbDecode(float c) {
    c = std::clamp(c, 0.f, 1.f);
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

std::vector<float> straightRgb(const std::vector<float>& premultiplied, const std::vector<float>& alpha) {
    std::vector<float> out(premultiplied);
    for (std::size_t i = 0; i < alpha.size() && 3 * i + 2 < out.size(); ++i) {
        const float a = coverage(alpha[i]);
        for (int c = 0; c < 3; ++c) out[3 * i + c] = a > 0.f ? out[3 * i + c] / a : 0.f;
    }
    return out;
}

void putAlpha(std::vector<std::uint8_t>& rgba8, const std::vector<float>& alpha) {
    for (std::size_t i = 0; i < alpha.size() && 4 * i + 3 < rgba8.size(); ++i)
        rgba8[4 * i + 3] = std::uint8_t(std::lround(coverage(alpha[i]) * 255.f));
}

std::vector<std::uint8_t> displayRgba8(const std::vector<float>& linearRgb, float exposureEv, ToneMap op,
                                       const std::vector<float>& alpha) {
    if (!alpha.empty()) {
        std::vector<std::uint8_t> out = displayRgba8(straightRgb(linearRgb, alpha), exposureEv, op);
        putAlpha(out, alpha);
        return out;
    }
    const float exposure = std::exp2(exposureEv);
    const std::size_t n = linearRgb.size() / 3;
    std::vector<std::uint8_t> out(n * 4, 255);
    for (std::size_t i = 0; i < n; ++i) {
        glm::vec3 r(linearRgb[i * 3], linearRgb[i * 3 + 1], linearRgb[i * 3 + 2]);
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(r[c])) r[c] = 0.f;
        const glm::vec3 mapped = toneMap(r * exposure, op);
        // GL converts a float to UNORM8 by rounding c * 255 to the nearest integer.
        for (int c = 0; c < 3; ++c) out[i * 4 + c] = std::uint8_t(std::lround(srgbEncode(mapped[c]) * 255.f));
    }
    return out;
}

}  // namespace vpl
