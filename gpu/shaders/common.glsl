// Shared constants and helpers. Included by the entry-point files.
const float PI = 3.14159265358979;

// Light kinds, as gpu/renderer.cpp numbers them.
const int LIGHT_POINT = 0;
const int LIGHT_SPOT = 1;
const int LIGHT_DIRECTIONAL = 2;

// Shadow-map kinds.
const int SHADOW_NONE = 0;
const int SHADOW_2D = 1;    // perspective (spot) or orthographic (directional) depth map
const int SHADOW_CUBE = 2;  // distance cube map (point lights, spots too wide for one frustum)

// Replaces NaN and Inf by zero so a bad texel can never spread through the image.
vec3 finiteOrZero(vec3 v) {
    bvec3 bad = bvec3(isnan(v.x) || isinf(v.x), isnan(v.y) || isinf(v.y), isnan(v.z) || isinf(v.z));
    return mix(v, vec3(0.0), bad);
}
