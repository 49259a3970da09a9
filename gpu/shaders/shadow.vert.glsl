// Shadow-map casters: world position; with ALPHA_MASKED (shadow_masked.vert.glsl)
// also the UVs the alpha mask is looked up with. Opaque casters use the plain
// program: a fragment shader that may discard costs llvmpipe its early depth test.
layout(location = 0) in vec3 aPosition;
uniform mat4 uClipFromWorld;
out vec3 vWorldPos;
#ifdef ALPHA_MASKED
layout(location = 3) in vec2 aUv0;
layout(location = 4) in vec2 aUv1;
out vec2 vUv0;
out vec2 vUv1;
#endif
void main() {
    vWorldPos = aPosition;
#ifdef ALPHA_MASKED
    vUv0 = aUv0;
    vUv1 = aUv1;
#endif
    gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
}
