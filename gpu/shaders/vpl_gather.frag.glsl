#include "common.glsl"
#include "vpl_common.glsl"
// Per-pixel gathering: every pixel loops over every VPL (uInterleave = 1) and
// adds albedo/pi * E to the reflected-light buffer (blended additively after
// direct light); or over its interleaved subset (vpl_common.glsl) and writes
// k^2 * E for interleave_filter.frag.glsl to combine.
in vec2 vUv;
out vec4 outRadiance;
uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
uniform sampler2D uGAlbedo;
void main() {
    vec4 pos = texture(uGPosition, vUv);
    if (pos.w == 0.0) discard;
    vec3 albedo = texture(uGAlbedo, vUv).rgb;
    if (albedo == vec3(0.0)) discard;
    vec3 n = texture(uGNormal, vUv).xyz;
    vec3 e = vec3(0.0);
    int k2 = uInterleave * uInterleave;
    for (int i = interleavedSubset(ivec2(gl_FragCoord.xy)); i < uVplCount; i += k2)
        e += vplIrradiance(vpls[i], pos.xyz, n);
    outRadiance = uInterleave == 1 ? vec4(finiteOrZero(albedo / PI * e), 0.0)
                                   : vec4(finiteOrZero(float(k2) * e), 1.0);
}
