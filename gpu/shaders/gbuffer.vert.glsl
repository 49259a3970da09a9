// Geometry is in world space at rest (baked at load time), moved by its animation (motion.glsl).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aTangent;
layout(location = 3) in vec2 aUv0;
layout(location = 4) in vec2 aUv1;
layout(location = 5) in vec4 aColor;  // COLOR_0 where the primitive has it (scene_gpu.h kColorAttribute)

uniform mat4 uClipFromWorld;
#include "motion.glsl"

out vec3 vWorldPos;
out vec3 vNormal;
out vec4 vTangent;
out vec2 vUv0;
out vec2 vUv1;
out vec4 vColor;

void main() {
    vWorldPos = movedPosition(aPosition);
    vNormal = movedNormal(aNormal);
    vTangent = movedTangent(aTangent);
    vUv0 = aUv0;
    vUv1 = aUv1;
    vColor = aColor;
    gl_Position = uClipFromWorld * vec4(vWorldPos, 1.0);
}
