layout(location = 0) in vec3 aPosition;
uniform mat4 uClipFromWorld;
out vec3 vWorldPos;
void main() {
    vWorldPos = aPosition;
    gl_Position = uClipFromWorld * vec4(aPosition, 1.0);
}
