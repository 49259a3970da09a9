// Depth maps need no colour; cube maps store the distance to the light.
in vec3 vWorldPos;
uniform vec3 uLightPos;
uniform int uWriteDistance;
layout(location = 0) out float outDistance;
void main() {
    outDistance = uWriteDistance != 0 ? length(vWorldPos - uLightPos) : 0.0;
}
