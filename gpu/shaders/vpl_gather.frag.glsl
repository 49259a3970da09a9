#include "common.glsl"
#include "vpl_common.glsl"
// Per-pixel gathering: every pixel loops over every VPL (uInterleave = 1) and
// adds albedo/pi * E to the reflected-light buffer (blended additively after
// direct light); or over its interleaved subset (vpl_common.glsl) and adds
// k^2 * E, in the de-interleaved layout, for interleave_filter.frag.glsl.
// One draw per chunk of VPLS_PER_CHUNK VPLs (host_device_shared.h says why),
// the chunks summed by additive blending.
in vec2 vUv;
out vec4 outRadiance;
uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
uniform sampler2D uGAlbedo;
layout(std140, binding = VPL_UNIFORM_BINDING) uniform VplChunk { GpuVpl vpls[VPLS_PER_CHUNK]; };
uniform int uVplBase;  // the whole set's index of vpls[0]: the subsets count from the set's first VPL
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
    for (int i = (interleavedSubset(p) - uVplBase % k2 + k2) % k2; i < uVplCount; i += k2)
        e += vplIrradiance(vpls[i], pos.xyz, n);
    outRadiance = uInterleave == 1 ? vec4(finiteOrZero(albedo / PI * e), 0.0)
                                   : vec4(finiteOrZero(float(k2) * e), 1.0);
}
