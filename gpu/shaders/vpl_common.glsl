// VPLs as the renderer uploads them (GpuVpl: host_device_shared.h, via common.glsl).
layout(std430, binding = VPL_BUFFER_BINDING) readonly buffer Vpls { GpuVpl vpls[]; };

uniform int uVplCount;
uniform float uClampDistSq;   // geometry term 1/d^2 stops growing below this distance^2
uniform sampler2DArrayShadow uVplShadow;
uniform float uVplShadowFar;
uniform int uVplFaceSize;
// Interleaved sampling (Keller & Heidrich 2001): VPL i belongs to subset
// i mod k^2, and pixel (x, y) gathers subset (x mod k) + k (y mod k) only,
// scaled by k^2; every k x k window holds each subset once, so the filter's
// mean over one is the whole set's estimate. k = 1: every pixel, every VPL.
uniform int uInterleave;
int interleavedSubset(ivec2 pixel) {
    return pixel.x % uInterleave + uInterleave * (pixel.y % uInterleave);
}

// Faces of a VPL's shadow atlas (3 x 2 tiles), in the VPL's local frame
// (x = tangent, y = bitangent, z = normal): forward, side and up axes as
// glm::lookAt builds them. The face behind the VPL (-z) is never rendered.
const vec3 FACE_FWD[5] = vec3[](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0), vec3(0, 0, 1));
const vec3 FACE_UP[5] = vec3[](vec3(0, -1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1), vec3(0, -1, 0));

// Visibility of receiver x (unit normal nx, facing the VPL) from a shadowed VPL.
float vplVisibility(GpuVpl v, vec3 x, vec3 nx) {
    int layer = int(v.positionLayer.w);
    if (layer < 0) return 1.0;
    vec3 toX = x - v.positionLayer.xyz;
    float distX = length(toX);
    // World size of a shadow-map texel at the receiver (a face spans 90 degrees).
    float footprint = distX * 2.0 / float(uVplFaceSize);
    // Normal offset, more at grazing angles, so the receiver's own surface does
    // not shadow it within a bilinear footprint; the bias along the ray then
    // stays small, and so does the light leaking past occluders close to the
    // receiver (walls thinner than the bias, contact edges).
    float cosR = clamp(-dot(nx, toX) / max(distX, 1e-30), 0.0, 1.0);
    vec3 d = toX + nx * (footprint * (0.5 + sqrt(1.0 - cosR * cosR)));
    float dist = length(d);
    vec3 l = vec3(dot(d, v.tangent.xyz), dot(d, v.bitangent.xyz), dot(d, v.normal.xyz));
    vec3 a = abs(l);
    int face = a.z >= a.x && a.z >= a.y ? 4 : (a.x >= a.y ? (l.x > 0.0 ? 0 : 1) : (l.y > 0.0 ? 2 : 3));
    vec3 f = FACE_FWD[face];
    vec3 s = normalize(cross(f, FACE_UP[face]));
    vec3 u = cross(s, f);
    float fwd = dot(l, f);
    vec2 ndc = vec2(dot(l, s), dot(l, u)) / fwd;
    float texel = 1.0 / float(uVplFaceSize);
    vec2 inTile = clamp(ndc * 0.5 + 0.5, vec2(texel), vec2(1.0 - texel));
    vec2 tile = vec2(face % 3, face / 3);
    vec2 uv = (tile + inTile) / vec2(3.0, 2.0);
    float bias = 0.5 * footprint + 1e-4 * uVplShadowFar;
    return texture(uVplShadow, vec4(uv, float(layer), (dist - bias) / uVplShadowFar));
}

// Irradiance at x (normal nx) from one VPL: Phi/pi * cos_p cos_x / max(d^2, clamp^2).
vec3 vplIrradiance(GpuVpl v, vec3 x, vec3 nx) {
    vec3 d = x - v.positionLayer.xyz;
    float d2 = dot(d, d);
    float cosP = dot(v.normal.xyz, d);
    float cosX = -dot(nx, d);
    if (cosP <= 0.0 || cosX <= 0.0) return vec3(0.0);
    float g = cosP * cosX / (d2 * max(d2, uClampDistSq));
    return v.flux.rgb * (g / PI) * vplVisibility(v, x, nx);
}
