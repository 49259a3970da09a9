#include "common.glsl"
#include "vpl_common.glsl"
// Per-pixel gathering: every pixel loops over every VPL. Adds albedo/pi * E
// to the reflected-light buffer (blended additively after direct light).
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
    for (int i = 0; i < uVplCount; ++i) e += vplIrradiance(vpls[i], pos.xyz, n);
    outRadiance = vec4(finiteOrZero(albedo / PI * e), 0.0);
}
