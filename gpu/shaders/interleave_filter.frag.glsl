#include "common.glsl"
#include "vpl_common.glsl"
// Interleaved sampling's geometry-aware filter (the discontinuity buffer of
// Wald et al. 2002): each pixel averages k^2 * E of the window around it,
// where every VPL subset has weight 1 (odd k: the k x k pixels centred on it;
// even k: (k+1) x (k+1), the outer rows and columns at half weight, which
// repeat the same subsets; a k x k window there would sit half a pixel off
// centre and shift the image by it), over the neighbours on its own
// surface only (normals within uMinNormalCos, neighbour within
// uPlaneTolerance of the view distance from the pixel's tangent plane), so no
// indirect light crosses a depth or normal discontinuity. Adds albedo/pi
// times the mean to the reflected-light buffer (blended additively).
in vec2 vUv;
out vec4 outRadiance;
uniform sampler2D uInterleaved;  // rgb: k^2 * E of the pixel's subset; a = 1 where gathered
uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
uniform sampler2D uGAlbedo;
uniform bool uDeinterleaved;     // uInterleaved in the de-interleaved layout (per-pixel gathering)
uniform vec3 uEye;               // camera position, render space
uniform float uPlaneTolerance;
uniform float uMinNormalCos;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 pos = texelFetch(uGPosition, p, 0);
    if (pos.w == 0.0) discard;
    vec3 albedo = texelFetch(uGAlbedo, p, 0).rgb;
    if (albedo == vec3(0.0)) discard;
    vec3 n = texelFetch(uGNormal, p, 0).xyz;
    float tolerance = uPlaneTolerance * distance(pos.xyz, uEye);
    // The window is centred on the pixel and moved inside the image at its
    // borders: any k consecutive columns (rows) hold every residue mod k.
    int reach = uInterleave / 2;
    int span = 2 * reach + 1;
    bool even = uInterleave % 2 == 0;
    ivec2 size = textureSize(uInterleaved, 0);
    ivec2 lo = clamp(p - ivec2(reach), ivec2(0), max(size - ivec2(span), ivec2(0)));
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (int dy = 0; dy < span; ++dy)
        for (int dx = 0; dx < span; ++dx) {
            ivec2 q = lo + ivec2(dx, dy);
            ivec2 at = uDeinterleaved ? ivec2(deinterleavedOf(q.x, size.x), deinterleavedOf(q.y, size.y)) : q;
            vec4 e = texelFetch(uInterleaved, at, 0);
            if (e.a == 0.0) continue;
            vec3 nq = texelFetch(uGNormal, q, 0).xyz;
            vec3 posq = texelFetch(uGPosition, q, 0).xyz;
            if (q != p && (dot(n, nq) < uMinNormalCos || abs(dot(n, posq - pos.xyz)) > tolerance)) continue;
            float w = (even && (dx == 0 || dx == span - 1) ? 0.5 : 1.0) *
                      (even && (dy == 0 || dy == span - 1) ? 0.5 : 1.0);
            sum += w * e.rgb;
            weight += w;
        }
    outRadiance = vec4(finiteOrZero(albedo / PI * sum / max(weight, 0.25)), 0.0);
}
