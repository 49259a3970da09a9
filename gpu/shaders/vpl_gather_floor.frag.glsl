#include "common.glsl"
// The gather's floor, for vplpool-bench alone (Renderer::useGatherFloorForBench):
// per pixel, every VPL's position and flux read and N.L / d^2 added, no
// visibility, no clamp, no interleaving: the least any gather over the same
// VPL buffer does, read the same way (one uniform-block chunk per draw). Not an
// image anyone should use.
in vec2 vUv;
out vec4 outRadiance;
layout(std140, binding = VPL_UNIFORM_BINDING) uniform VplChunk { GpuVpl vpls[VPLS_PER_CHUNK]; };
uniform int uVplCount;
uniform int uVplBase;  // set per chunk, as for the gather; the floor sums every VPL alike
uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
void main() {
    vec4 pos = texture(uGPosition, vUv);
    if (pos.w == 0.0) discard;
    vec3 n = texture(uGNormal, vUv).xyz;
    vec3 e = vec3(0.0);
    for (int i = 0; i < uVplCount; ++i) {
        vec3 d = vpls[i].positionLayer.xyz - pos.xyz;
        float d2 = dot(d, d);
        e += vpls[i].flux.rgb * (max(dot(n, d), 0.0) / max(d2 * sqrt(d2), 1e-12));
    }
    outRadiance = vec4(e, 0.0);
}
