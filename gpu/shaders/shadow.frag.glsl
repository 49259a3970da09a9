// Depth maps need no colour; cube maps store the distance to the light. With
// ALPHA_MASKED (shadow_masked.frag.glsl, drawn for alpha-masked primitives
// only) the mask's holes cast no shadow.
in vec3 vWorldPos;
#ifdef ALPHA_MASKED
in vec2 vUv0;
in vec2 vUv1;
in vec4 vColor;
#include "material.glsl"
#endif
uniform vec3 uLightPos;
uniform int uWriteDistance;
layout(location = 0) out float outDistance;
void main() {
#ifdef ALPHA_MASKED
    materialBaseColor();  // discards the mask's holes
#endif
    outDistance = uWriteDistance != 0 ? length(vWorldPos - uLightPos) : 0.0;
}
