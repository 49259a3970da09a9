// VPL shadow maps store the distance to the VPL over the scene's diameter, so
// a receiver compares its own distance the same way (vpl_gather). With
// ALPHA_MASKED (vpl_shadow_masked.frag.glsl) the mask's holes cast no shadow.
in vec3 vWorldPos;
#ifdef ALPHA_MASKED
in vec2 vUv0;
in vec2 vUv1;
in vec4 vColor;
#include "material.glsl"
#endif
uniform vec3 uVplPos;  // set per VPL (indirect_passes.cpp renderVplShadow)
uniform float uFar;
void main() {
#ifdef ALPHA_MASKED
    materialBaseColor();  // discards the mask's holes
#endif
    gl_FragDepth = clamp(length(vWorldPos - uVplPos) / uFar, 0.0, 1.0);
}
