// Depth maps need no colour; cube maps store the distance to the light.
// An alpha-masked caster's holes (uAlphaMask, set per primitive by
// drawShadowCasters) cast no shadow.
in vec3 vWorldPos;
in vec2 vUv0;
in vec2 vUv1;
#include "material.glsl"
uniform vec3 uLightPos;
uniform int uWriteDistance;
layout(location = 0) out float outDistance;
void main() {
    if (uAlphaMask != 0) materialBaseColor();  // discards the mask's holes
    outDistance = uWriteDistance != 0 ? length(vWorldPos - uLightPos) : 0.0;
}
