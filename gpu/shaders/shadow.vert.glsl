layout(location = 0) in vec3 aPosition;
layout(location = 3) in vec2 aUv0;
layout(location = 4) in vec2 aUv1;
uniform mat4 uClipFromWorld;
out vec3 vWorldPos;
out vec2 vUv0;  // for alpha-masked casters (materialBaseColor in material.glsl)
out vec2 vUv1;
void main() {
    vWorldPos = aPosition;
    vUv0 = aUv0;
    vUv1 = aUv1;
    gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
}
