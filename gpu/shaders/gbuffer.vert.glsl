// Geometry is already in world space (baked at load time).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aTangent;
layout(location = 3) in vec2 aUv0;
layout(location = 4) in vec2 aUv1;

uniform mat4 uClipFromWorld;

out vec3 vWorldPos;
out vec3 vNormal;
out vec4 vTangent;
out vec2 vUv0;
out vec2 vUv1;

void main() {
    vWorldPos = aPosition;
    vNormal = aNormal;
    vTangent = aTangent;
    vUv0 = aUv0;
    vUv1 = aUv1;
    gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
}
