#include "common.glsl"
// Final image: reflected light + emission, background where there is no
// geometry; writes linear radiance (for EXR) and the tone-mapped sRGB image.
in vec2 vUv;
layout(location = 0) out vec4 outLinear;
layout(location = 1) out vec4 outDisplay;

uniform sampler2D uReflected;
uniform sampler2D uGPosition;
uniform sampler2D uGEmission;
uniform sampler2D uGAlbedo;  // w = 2 on a shadow catcher (pipeline/ground.h)
uniform vec3 uBackground;
uniform bool uTransparent;  // render.background: transparent: alpha is the coverage, the background 0
uniform float uExposure;   // 2^EV
uniform int uToneMap;      // TONE_MAP_ACES (fitted), TONE_MAP_REINHARD, TONE_MAP_CLAMP, TONE_MAP_PBR_NEUTRAL

#include "volume.glsl"
uniform sampler2D uVolumeScatter;  // in-scattered light (volume_scatter.frag), when uVolumeOn
// The blend layer (gpu/gbuffer.h), when uBlendOn: its surfaces (position w: 1
// where one is; normal w: its coverage), their reflected light and emission.
uniform int uBlendOn;
uniform sampler2D uBlendPosition;
uniform sampler2D uBlendNormal;
uniform sampler2D uBlendReflected;
uniform sampler2D uBlendEmission;
uniform mat4 uWorldFromClip;       // render space from clip space, when uVolumeOn
// render.background: environment (gpu/environment_background.cpp): the
// environment's texels, nearest, in pipeline/environment.h's mapping.
uniform int uEnvironmentOn;
uniform sampler2D uEnvironment;
uniform mat3 uEnvFromWorld;
uniform mat4 uCameraWorldFromClip;

// The environment seen along this pixel's view ray (Environment::uvOf).
vec3 environmentBehind() {
    const float kPi = 3.14159265358979;
    vec4 a = uCameraWorldFromClip * vec4(vUv * 2.0 - 1.0, -1.0, 1.0);
    vec4 b = uCameraWorldFromClip * vec4(vUv * 2.0 - 1.0, 1.0, 1.0);
    vec3 d = normalize(uEnvFromWorld * (b.xyz / b.w - a.xyz / a.w));
    float u = 0.5 + atan(d.x, -d.z) / (2.0 * kPi);
    u -= floor(u);
    float v = min(acos(clamp(d.y, -1.0, 1.0)) / kPi, 0.99999994);
    return textureLod(uEnvironment, vec2(u, v), 0.0).rgb;
}

vec3 acesFitted(vec3 x) {
    // Narkowicz 2015 fit of the ACES RRT+ODT.
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// Khronos PBR Neutral (KhronosGroup/ToneMapping, PBR_Neutral/README.md), as
// pipeline/display.cpp's pbrNeutral, operation for operation.
vec3 pbrNeutral(vec3 c) {
    const float startCompression = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(c.r, min(c.g, c.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    c -= offset;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < startCompression) return c;
    const float d = 1.0 - startCompression;
    float newPeak = 1.0 - d * d / (peak + d - startCompression);
    c *= newPeak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - newPeak) + 1.0);
    return mix(c, vec3(newPeak), g);
}

vec3 srgbEncode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec3 radiance;
    // Coverage: 1 on a surface, 0 on the background, a shadow catcher's alpha
    // on one; a volume or the blend layer in front covers the background by what they hide of it.
    float alpha = 1.0;
    if (texture(uGPosition, vUv).w == 0.0) {
        radiance = uEnvironmentOn != 0 ? environmentBehind() : uBackground;
        alpha = 0.0;
    } else if (texture(uGAlbedo, vUv).w == 2.0) {
        // A shadow catcher: what the scene does to it (pipeline/ground.cpp's
        // shadowCatcherPixel, operation for operation) over what lies behind.
        // The reflected light's alpha holds its unshadowed direct light's luminance.
        vec4 lit = texture(uReflected, vUv);
        vec3 colour = vec3(0.0);
        alpha = 0.0;
        if (lit.a > 0.0) {
            float r = dot(lit.rgb, LUMINANCE) / lit.a;
            if (r <= 1.0) alpha = clamp(1.0 - r, 0.0, 1.0);
            else colour = lit.rgb * (1.0 - 1.0 / r);
        }
        radiance = colour + (1.0 - alpha) * (uEnvironmentOn != 0 ? environmentBehind() : uBackground);
    } else {
        // An unlit surface (emission w = 1, gbuffer.frag) shows its base colour at any
        // exposure: its radiance is the colour over the exposure the display applies.
        vec4 emission = texture(uGEmission, vUv);
        radiance = texture(uReflected, vUv).rgb + (emission.w != 0.0 ? emission.rgb / uExposure : emission.rgb);
    }
    if (uVolumeOn != 0) {
        // What lies behind the volume is seen through it; then what it scatters toward the camera.
        vec4 a = uWorldFromClip * vec4(vUv * 2.0 - 1.0, -1.0, 1.0);
        vec4 b = uWorldFromClip * vec4(vUv * 2.0 - 1.0, 1.0, 1.0);
        vec3 near = a.xyz / a.w, far = b.xyz / b.w;
        vec4 pos = texture(uGPosition, vUv);
        float tEnd = pos.w != 0.0 ? length(pos.xyz - near) : length(far - near);
        float through = volumeTransmittance(near, normalize(far - near), tEnd);
        radiance = radiance * through + texture(uVolumeScatter, vUv).rgb;
        alpha = 1.0 - (1.0 - alpha) * through;
    }
    if (uBlendOn != 0 && texture(uBlendPosition, vUv).w != 0.0) {
        // Over what lies behind (the volume included), by the layer's coverage.
        float coverage = texture(uBlendNormal, vUv).w;
        vec4 emission = texture(uBlendEmission, vUv);
        vec3 layer = texture(uBlendReflected, vUv).rgb + (emission.w != 0.0 ? emission.rgb / uExposure : emission.rgb);
        radiance = mix(radiance, layer, coverage);
        alpha = mix(alpha, 1.0, coverage);
    }
    radiance = finiteOrZero(radiance);
    if (!uTransparent) alpha = 1.0;
    // Over a transparent background the radiance is premultiplied by the
    // coverage (the EXR's convention); the display is the covering colour
    // itself with the coverage as its alpha (the PNG's, straight).
    outLinear = vec4(radiance, alpha);
    if (uTransparent) radiance = alpha > 0.0 ? radiance / alpha : vec3(0.0);
    // Bounded before tone mapping: ACES squares x (x^2 overflows above 1.8e19,
    // then Inf/Inf is NaN) and is already 1 from x = 7.3 on; Reinhard is 1
    // to float precision long before 1e30.
    vec3 x = min(radiance * uExposure, vec3(uToneMap == TONE_MAP_ACES ? 64.0 : 1e30));
    vec3 mapped = uToneMap == TONE_MAP_ACES       ? acesFitted(x)
                : uToneMap == TONE_MAP_REINHARD   ? x / (1.0 + x)
                : uToneMap == TONE_MAP_PBR_NEUTRAL ? clamp(pbrNeutral(x), 0.0, 1.0)
                                                   : clamp(x, 0.0, 1.0);
    outDisplay = vec4(srgbEncode(mapped), alpha);
}
