// A mesh's motion from the rest pose its vertices were uploaded in
// (pipeline/motion.h), set per primitive by scene_gpu.cpp in render space;
// uMoved == 0: the primitive is at rest and its attributes are used as they are.
uniform int uMoved;
uniform mat4 uMotion;
uniform mat3 uMotionNormal;  // inverse transpose of uMotion's linear part

vec3 movedPosition(vec3 p) { return uMoved != 0 ? (uMotion * vec4(p, 1.0)).xyz : p; }
vec3 movedNormal(vec3 n) { return uMoved != 0 ? uMotionNormal * n : n; }
vec4 movedTangent(vec4 t) { return uMoved != 0 ? vec4(mat3(uMotion) * t.xyz, t.w) : t; }
