// Shared constants and helpers. Included by the entry-point files.
// Light types, shadow kinds, tone maps and the VPL struct, as C++ has them:
#include "host_device_shared.h"
const float PI = 3.14159265358979;
const vec3 LUMINANCE = vec3(0.2126, 0.7152, 0.0722);  // Rec. 709, as pipeline/vpl.h's luminance

// Replaces NaN and Inf by zero so a bad texel can never spread through the image.
vec3 finiteOrZero(vec3 v) {
    bvec3 bad = bvec3(isnan(v.x) || isinf(v.x), isnan(v.y) || isinf(v.y), isnan(v.z) || isinf(v.z));
    return mix(v, vec3(0.0), bad);
}
