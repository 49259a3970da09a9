// Shadow-map casters: world position; with ALPHA_MASKED (shadow_masked.vert.glsl)
// also the UVs and vertex colour the alpha mask is looked up with. Opaque casters use the plain
// program: a fragment shader that may discard costs llvmpipe its early depth test.
layout(location = 0) in vec3 aPosition;
uniform mat4 uClipFromWorld;
#include "motion.glsl"
out vec3 vWorldPos;
#ifdef ALPHA_MASKED
layout(location = 3) in vec2 aUv0;
layout(location = 4) in vec2 aUv1;
layout(location = 5) in vec4 aColor;  // COLOR_0 where the primitive has it (scene_gpu.h kColorAttribute)
out vec2 vUv0;
out vec2 vUv1;
out vec4 vColor;
#endif
void main() {
    vWorldPos = movedPosition(aPosition);
#ifdef ALPHA_MASKED
    vUv0 = aUv0;
    vUv1 = aUv1;
    vColor = aColor;
#endif
    gl_Position = uClipFromWorld * vec4(vWorldPos, 1.0);
}
