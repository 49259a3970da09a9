// VPL shadow maps store the distance to the VPL over the scene's diameter, so
// a receiver compares its own distance the same way (vpl_gather).
in vec3 vWorldPos;
uniform vec3 uLightPos;
uniform float uFar;
void main() {
    gl_FragDepth = clamp(length(vWorldPos - uLightPos) / uFar, 0.0, 1.0);
}
