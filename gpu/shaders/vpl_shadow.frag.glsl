// VPL shadow maps store the distance to the VPL over the scene's diameter, so
// a receiver compares its own distance the same way (vpl_gather). An
// alpha-masked caster's holes cast no shadow, as in shadow.frag.glsl.
in vec3 vWorldPos;
in vec2 vUv0;
in vec2 vUv1;
#include "material.glsl"
uniform vec3 uVplPos;  // set per VPL (indirect_passes.cpp renderVplShadow)
uniform float uFar;
void main() {
    if (uAlphaMask != 0) materialBaseColor();  // discards the mask's holes
    gl_FragDepth = clamp(length(vWorldPos - uVplPos) / uFar, 0.0, 1.0);
}
