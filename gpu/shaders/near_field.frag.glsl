#include "common.glsl"
#include "vpl_common.glsl"
// The near field: the indirect light the VPL gathers' clamp removes, traced
// (Kollig and Keller 2004's bias compensation, for one bounce). A VPL adds
// Phi/pi cos cos / max(d^2, c^2); the truth has 1/d^2, so what is missing at
// x is the light from surfaces y closer than c, weighted by 1 - d^2/c^2:
//   E_res(x) = integral over the hemisphere of L(y) cos(theta) (1 - d^2/c^2) [d < c] dw.
// Sampled with cosine-weighted rays no longer than c through the scene's BVH
// (pipeline/bvh.h, as texture buffers), E_res = pi/N sum L(y_i) (1 - d_i^2/c^2).
// L(y) is the light y reflects of one light (the pass runs once per light
// that is on, each over that light's RSM): its irradiance at y, shadowed by
// its shadow map, times the albedo the RSM holds there, over pi. Added like the gather's light: albedo/pi * E_res to the
// reflected-light buffer, or (interleaved) E_res into the buffer the
// interleaved filter averages, where it joins the same window's mean.
in vec2 vUv;
out vec4 outRadiance;
uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
uniform sampler2D uGAlbedo;
uniform samplerBuffer uBvhNodes;      // two texels a node: lo.xyz, first; hi.xyz, count (0: interior)
uniform samplerBuffer uBvhTriangles;  // three texels a triangle: v0, e1, e2
uniform sampler2DArray uRsmPosition;  // xyz render space, w = 1 where a surface is
uniform sampler2DArray uRsmNormal;    // facing the light
uniform sampler2DArray uRsmFlux;      // rgb flux, w = 1 / the texel's area on its surface (rsm.frag.glsl)
uniform mat4 uRsmClipFromWorld[6];
uniform int uRsmLayers;
uniform int uRays;         // N, per pixel
uniform float uClampDist;  // c
uniform float uEpsilon;    // ray offsets: a small fraction of the scene's radius
uniform uint uSeed;
uniform bool uDeinterleaved;  // interleaved, per-pixel layout: the fragment is a place of it (vpl_gather)

#include "light.glsl"
#include "shadow_lookup.glsl"

// Nearest hit within (0, tMax) along o + t d: its distance and its triangle's unit normal.
bool trace(vec3 o, vec3 d, float tMax, out float tHit, out vec3 nHit) {
    vec3 inv = 1.0 / d;
    int stack[BVH_MAX_DEPTH + 1];
    int top = 0;
    stack[top++] = 0;
    bool hit = false;
    float best = tMax;
    int bestTri = 0;
    while (top > 0) {
        int node = stack[--top];
        vec4 a = texelFetch(uBvhNodes, 2 * node);
        vec4 b = texelFetch(uBvhNodes, 2 * node + 1);
        vec3 t0 = (a.xyz - o) * inv, t1 = (b.xyz - o) * inv;
        vec3 lo = min(t0, t1), hi = max(t0, t1);
        float enter = max(max(lo.x, lo.y), max(lo.z, 0.0));
        float leave = min(min(hi.x, hi.y), min(hi.z, best));
        if (enter > leave) continue;
        int first = int(a.w), count = int(b.w);
        if (count == 0) {
            if (top + 2 > BVH_MAX_DEPTH + 1) continue;  // cannot happen: buildBvh keeps within the depth
            stack[top++] = first + 1;
            stack[top++] = first;
            continue;
        }
        for (int i = first; i < first + count; ++i) {
            vec3 v0 = texelFetch(uBvhTriangles, 3 * i).xyz;
            vec3 e1 = texelFetch(uBvhTriangles, 3 * i + 1).xyz;
            vec3 e2 = texelFetch(uBvhTriangles, 3 * i + 2).xyz;
            vec3 p = cross(d, e2);
            float det = dot(e1, p);
            if (det == 0.0) continue;
            float invDet = 1.0 / det;
            vec3 s = o - v0;
            float u = dot(s, p) * invDet;
            if (u < 0.0 || u > 1.0) continue;
            vec3 q = cross(s, e1);
            float v = dot(d, q) * invDet;
            if (v < 0.0 || u + v > 1.0) continue;
            float t = dot(e2, q) * invDet;
            if (t > 0.0 && t < best) {
                best = t;
                bestTri = i;
                hit = true;
            }
        }
    }
    if (!hit) return false;
    tHit = best;
    nHit = normalize(cross(texelFetch(uBvhTriangles, 3 * bestTri + 1).xyz, texelFetch(uBvhTriangles, 3 * bestTri + 2).xyz));
    return true;
}

// The albedo of the surface the RSM holds where y falls (the light's view: where
// y is lit, its own surface or a neighbour within a texel): the texel's radiant
// exitance over the irradiance the light gives it (the VPLs' flux includes
// what a volume takes on the way, and so does this albedo); 0 outside the RSM.
vec3 rsmAlbedoAt(vec3 y) {
    for (int layer = 0; layer < uRsmLayers; ++layer) {
        vec4 c = uRsmClipFromWorld[layer] * vec4(y, 1.0);
        if (c.w <= 0.0) continue;
        vec2 uv = c.xy / c.w * 0.5 + 0.5;
        if (any(lessThan(uv, vec2(0.0))) || any(greaterThanEqual(uv, vec2(1.0)))) continue;
        ivec3 size = textureSize(uRsmPosition, 0);
        ivec3 at = ivec3(ivec2(uv * vec2(size.xy)), layer);
        vec4 pos = texelFetch(uRsmPosition, at, 0);
        vec4 flux = texelFetch(uRsmFlux, at, 0);
        if (pos.w == 0.0 || flux.w <= 0.0) return vec3(0.0);
        vec3 toLight;
        float dist;
        float e = lightAt(pos.xyz, toLight, dist) * max(dot(texelFetch(uRsmNormal, at, 0).xyz, toLight), 0.0);
        vec3 irradiance = uLightRadiantColor * e;
        vec3 exitance = flux.rgb * flux.w;
        return clamp(vec3(irradiance.r > 0.0 ? exitance.r / irradiance.r : 0.0,
                          irradiance.g > 0.0 ? exitance.g / irradiance.g : 0.0,
                          irradiance.b > 0.0 ? exitance.b / irradiance.b : 0.0), 0.0, 1.0);
    }
    return vec3(0.0);
}

// The light's radiance reflected at y (triangle normal nHit) back along
// the ray's direction w: the light at y on the side the ray arrives at, shadowed
// by the light's own shadow map (finer than the RSM), times the RSM's albedo.
vec3 reflectedAt(vec3 y, vec3 w, vec3 nHit) {
    vec3 n = dot(nHit, w) > 0.0 ? -nHit : nHit;
    vec3 toLight;
    float dist;
    float atten = lightAt(y, toLight, dist);
    float cosY = dot(n, toLight);
    if (cosY <= 0.0 || atten <= 0.0) return vec3(0.0);
    float vis = visibility(y, n, toLight, dist);
    if (vis <= 0.0) return vec3(0.0);
    return rsmAlbedoAt(y) / PI * uLightRadiantColor * (atten * cosY * vis);
}

uint hash(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

float radicalInverse(uint i) {
    return float(bitfieldReverse(i)) * 2.3283064365386963e-10;
}

void main() {
    ivec2 size = textureSize(uGPosition, 0);
    ivec2 u = ivec2(gl_FragCoord.xy);
    ivec2 p = uDeinterleaved ? ivec2(pixelOfDeinterleaved(u.x, size.x), pixelOfDeinterleaved(u.y, size.y)) : u;
    vec4 pos = texelFetch(uGPosition, p, 0);
    if (pos.w == 0.0) discard;
    vec3 albedo = texelFetch(uGAlbedo, p, 0).rgb;
    if (albedo == vec3(0.0)) discard;
    vec3 ns = texelFetch(uGNormal, p, 0).xyz;
    // The triangle under the pixel, for its true normal: rays below its plane
    // (a normal map tilts the shading normal past it) would hit its own
    // surface, and reach no light the surface can receive.
    vec3 x = pos.xyz;
    vec3 ng = ns;
    float tProbe;
    vec3 nProbe;
    if (trace(x + ns * (4.0 * uEpsilon), -ns, 8.0 * uEpsilon, tProbe, nProbe)) {
        x = x + ns * (4.0 * uEpsilon) - ns * tProbe;
        ng = dot(nProbe, ns) < 0.0 ? -nProbe : nProbe;
    }
    vec3 o = x + ng * uEpsilon;
    vec3 t = normalize(abs(ns.x) < 0.9 ? cross(ns, vec3(1.0, 0.0, 0.0)) : cross(ns, vec3(0.0, 1.0, 0.0)));
    vec3 b = cross(ns, t);
    // A Hammersley set of N points, rotated per pixel (Cranley-Patterson):
    // the same pattern on every frame, so a still surface does not shimmer.
    uint h = hash(uint(p.x) * 0x9e3779b1u ^ hash(uint(p.y) ^ uSeed));
    vec2 shift = vec2(float(h & 0xffffu), float(h >> 16)) / 65536.0;
    float c2 = uClampDist * uClampDist;
    vec3 sum = vec3(0.0);
    for (int i = 0; i < uRays; ++i) {
        vec2 xi = fract(vec2((float(i) + 0.5) / float(uRays), radicalInverse(uint(i))) + shift);
        float r = sqrt(xi.x), phi = 2.0 * PI * xi.y;
        vec3 w = t * (r * cos(phi)) + b * (r * sin(phi)) + ns * sqrt(max(1.0 - xi.x, 0.0));
        if (dot(w, ng) <= 0.0) continue;
        float d;
        vec3 nHit;
        if (!trace(o, w, uClampDist, d, nHit)) continue;
        sum += reflectedAt(o + w * d, w, nHit) * (1.0 - d * d / c2);
    }
    vec3 e = sum * (PI / float(uRays));
    // Interleaved: E_res, which the filter multiplies by albedo/pi with the VPLs' light.
    outRadiance = uInterleave > 1 ? vec4(finiteOrZero(e), 0.0) : vec4(finiteOrZero(albedo / PI * e), 0.0);
}
