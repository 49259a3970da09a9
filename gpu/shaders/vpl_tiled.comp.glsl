#include "common.glsl"
#include "vpl_common.glsl"
// Region (tiled) gathering: one 16x16 work group per screen tile. The group
// finds its tile's world-space bounds, marks in shared memory the VPLs whose
// hemisphere reaches the tile, and shades those, in VPL order: the sum is the
// same on every run and every GPU (an atomic counter would order the marked
// VPLs by thread timing). One dispatch per chunk of VPLS_PER_CHUNK VPLs, read
// as a uniform block (host_device_shared.h says why), each adding to what the
// chunks before it left. Interleaved (uInterleave > 1, vpl_common.glsl): each
// pixel shades its subset and adds k^2 * E into uInterleaved for the filter.
layout(std140, binding = VPL_UNIFORM_BINDING) uniform VplChunk { GpuVpl vpls[VPLS_PER_CHUNK]; };
uniform int uVplBase;  // the whole set's index of vpls[0]: 0 in the first chunk's dispatch
layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba32f, binding = 0) uniform image2D uReflected;
layout(rgba32f, binding = 1) uniform image2D uInterleaved;
uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
uniform sampler2D uGAlbedo;
uniform ivec2 uSize;

shared uint sMin[3];
shared uint sMax[3];
shared uint sKeep[256];

// Order-preserving float <-> uint mapping so atomicMin/Max work on floats.
uint orderedBits(float f) {
    uint u = floatBitsToUint(f);
    return (u & 0x80000000u) != 0u ? ~u : u | 0x80000000u;
}
float fromOrdered(uint u) {
    return uintBitsToFloat((u & 0x80000000u) != 0u ? u & 0x7fffffffu : ~u);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    uint local = gl_LocalInvocationIndex;
    if (local < 3u) {
        sMin[local] = 0xffffffffu;
        sMax[local] = 0u;
    }
    barrier();
    bool inside = p.x < uSize.x && p.y < uSize.y;
    vec4 pos = inside ? texelFetch(uGPosition, p, 0) : vec4(0.0);
    vec3 albedo = inside ? texelFetch(uGAlbedo, p, 0).rgb : vec3(0.0);
    bool shade = pos.w != 0.0 && albedo != vec3(0.0);
    if (shade) {
        for (int c = 0; c < 3; ++c) {
            atomicMin(sMin[c], orderedBits(pos[c]));
            atomicMax(sMax[c], orderedBits(pos[c]));
        }
    }
    barrier();
    vec3 lo = vec3(fromOrdered(sMin[0]), fromOrdered(sMin[1]), fromOrdered(sMin[2]));
    vec3 hi = vec3(fromOrdered(sMax[0]), fromOrdered(sMax[1]), fromOrdered(sMax[2]));
    bool empty = sMin[0] == 0xffffffffu;
    vec3 n = shade ? texelFetch(uGNormal, p, 0).xyz : vec3(0.0);
    vec3 e = vec3(0.0);
    int k2 = uInterleave * uInterleave;
    int subset = interleavedSubset(p);
    for (int base = 0; base < uVplCount && !empty; base += 256) {
        int i = base + int(local);
        bool keep = false;
        if (i < uVplCount) {
            GpuVpl v = vpls[i];
            // The VPL lights only its front half-space: keep it if any corner of
            // the tile's bounds lies in front of its plane.
            vec3 far = mix(lo, hi, step(vec3(0.0), v.normal.xyz));
            keep = dot(v.normal.xyz, far - v.positionLayer.xyz) > 0.0;
        }
        sKeep[local] = keep ? 1u : 0u;
        barrier();
        int marked = min(256, uVplCount - base);
        // The first marked VPL of this pixel's subset, counted in the whole set.
        int first = ((subset - (uVplBase + base) % k2) + k2) % k2;
        if (shade)
            for (int k = first; k < marked; k += k2)
                if (sKeep[k] != 0u) e += vplIrradiance(vpls[base + k], pos.xyz, n);
        barrier();
    }
    if (uInterleave > 1) {
        if (inside) {
            vec4 gathered = shade ? vec4(finiteOrZero(float(k2) * e), 1.0) : vec4(0.0);
            imageStore(uInterleaved, p, uVplBase == 0 ? gathered : imageLoad(uInterleaved, p) + gathered);
        }
    } else if (shade) {
        vec4 prev = imageLoad(uReflected, p);
        imageStore(uReflected, p, prev + vec4(finiteOrZero(albedo / PI * e), 0.0));
    }
}
