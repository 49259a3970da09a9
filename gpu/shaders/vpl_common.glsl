// The VPLs are GpuVpl (host_device_shared.h, via common.glsl); the gathers
// (vpl_gather.frag.glsl, vpl_tiled.comp.glsl) read them a uniform-block chunk
// per pass and declare the block themselves.
uniform int uVplCount;        // VPLs this pass reads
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

// The de-interleaved layout (Segovia et al. 2006) per-pixel gathering writes
// its k^2 * E in: the pixels of each subset side by side, as k x k
// sub-images, so neighbouring invocations gather the same VPLs (coherent
// loads). Per axis of `size` pixels, residue r's pixels start at
// r * (size / k) + min(r, size % k): the first size % k residues hold one more.
int deinterleavedStart(int r, int size) {
    return r * (size / uInterleave) + min(r, size % uInterleave);
}
int deinterleavedOf(int pixel, int size) {
    return deinterleavedStart(pixel % uInterleave, size) + pixel / uInterleave;
}
int pixelOfDeinterleaved(int u, int size) {
    int q = size / uInterleave, m = size % uInterleave;
    int wide = m * (q + 1);
    int r = u < wide ? u / (q + 1) : m + (u - wide) / max(q, 1);
    return (u - deinterleavedStart(r, size)) * uInterleave + r;
}

// Visibility of receiver x (unit normal nx, facing the VPL) from a shadowed
// VPL; toX = x - VPL position, distX its length, cosR the cosine at x.
float vplVisibility(GpuVpl v, vec3 toX, float distX, float cosR, vec3 nx) {
    int layer = int(v.positionLayer.w);
    if (layer < 0) return 1.0;
    // World size of a shadow-map texel at the receiver (a face spans 90 degrees).
    float footprint = distX * 2.0 / float(uVplFaceSize);
    // Normal offset, more at grazing angles, so the receiver's own surface does
    // not shadow it within a bilinear footprint; the bias along the ray then
    // stays small, and so does the light leaking past occluders close to the
    // receiver (walls thinner than the bias, contact edges).
    vec3 d = toX + nx * (footprint * (0.5 + sqrt(1.0 - cosR * cosR)));
    float dist = length(d);
    vec3 l = vec3(dot(d, v.tangent.xyz), dot(d, v.bitangent.xyz), dot(d, v.normal.xyz));
    vec3 a = abs(l);
    // The atlas's faces (3 x 2 tiles) in the VPL's local frame (x = tangent,
    // y = bitangent, z = normal), rendered with glm::lookAt's side, up and
    // forward axes (renderer_impl.h's kCubeTargets and kCubeUps; the face
    // behind the VPL, -z, is never rendered). Written out per face, they are
    // signed axes, so the projection is a swizzle: (side, up, forward) . l.
    //   face 0 (+x): (-z, -y, +x)   face 1 (-x): (+z, -y, -x)   face 2 (+y): (+x, +z, +y)
    //   face 3 (-y): (+x, -z, -y)   face 4 (+z): (+x, -y, +z)
    vec3 proj;
    vec2 tile;
    if (a.z >= a.x && a.z >= a.y) {
        proj = vec3(l.x, -l.y, l.z);
        tile = vec2(1.0, 1.0);
    } else if (a.x >= a.y) {
        float sx = l.x > 0.0 ? 1.0 : -1.0;
        proj = vec3(-sx * l.z, -l.y, sx * l.x);
        tile = vec2(l.x > 0.0 ? 0.0 : 1.0, 0.0);
    } else {
        float sy = l.y > 0.0 ? 1.0 : -1.0;
        proj = vec3(l.x, sy * l.z, sy * l.y);
        tile = l.y > 0.0 ? vec2(2.0, 0.0) : vec2(0.0, 1.0);
    }
    vec2 ndc = proj.xy / proj.z;
    float texel = 1.0 / float(uVplFaceSize);
    vec2 inTile = clamp(ndc * 0.5 + 0.5, vec2(texel), vec2(1.0 - texel));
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
    float distX = sqrt(d2);
    float cosR = min(cosX / max(distX, 1e-30), 1.0);
    return v.flux.rgb * (g / PI) * vplVisibility(v, d, distX, cosR, nx);
}
