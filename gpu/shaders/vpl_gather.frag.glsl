#include "common.glsl"
#include "vpl_common.glsl"
// Per-pixel gathering: every pixel loops over every VPL (uInterleave = 1) and
// adds albedo/pi * E to the reflected-light buffer (blended additively after
// direct light); or over its interleaved subset (vpl_common.glsl) and writes
// k^2 * E, in the de-interleaved layout, for interleave_filter.frag.glsl.
in vec2 vUv;
out vec4 outRadiance;
uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
uniform sampler2D uGAlbedo;
void main() {
    // Interleaved, this fragment is a place of the de-interleaved layout: the pixel it shades is elsewhere.
    ivec2 size = textureSize(uGPosition, 0);
    ivec2 u = ivec2(gl_FragCoord.xy);
    ivec2 p = ivec2(pixelOfDeinterleaved(u.x, size.x), pixelOfDeinterleaved(u.y, size.y));
    vec4 pos = texelFetch(uGPosition, p, 0);
    if (pos.w == 0.0) discard;
    vec3 albedo = texelFetch(uGAlbedo, p, 0).rgb;
    if (albedo == vec3(0.0)) discard;
    vec3 n = texelFetch(uGNormal, p, 0).xyz;
    vec3 e = vec3(0.0);
    int k2 = uInterleave * uInterleave;
    for (int i = interleavedSubset(p); i < uVplCount; i += k2)
        e += vplIrradiance(vpls[i], pos.xyz, n);
    outRadiance = uInterleave == 1 ? vec4(finiteOrZero(albedo / PI * e), 0.0)
                                   : vec4(finiteOrZero(float(k2) * e), 1.0);
}
