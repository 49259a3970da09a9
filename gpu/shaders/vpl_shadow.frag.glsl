// VPL shadow maps store the distance to the VPL over the scene's diameter, so
// a receiver compares its own distance the same way (vpl_gather).
in vec3 vWorldPos;
uniform vec3 uVplPos;  // set per VPL (indirect_passes.cpp renderVplShadow)
uniform float uFar;
void main() {
    gl_FragDepth = clamp(length(vWorldPos - uVplPos) / uFar, 0.0, 1.0);
}
