#include "common.glsl"
// Adds one punctual light's single scattering in the volume along each
// camera ray, up to the visible surface (or the far plane): midpoint points in
// steps of uVolumeStep (at least uVolumeMinScatterSteps of them), at each the light's attenuation as direct_light.frag
// computes it, one shadow-map tap for geometric visibility, the marched
// transmittance toward the light (the volume's self-shadow), the HG phase and
// the transmittance back to the camera. Accumulated additively per light.
in vec2 vUv;
out vec4 outScatter;

#include "volume.glsl"

uniform sampler2D uGPosition;
uniform mat4 uWorldFromClip;   // render space from the camera's clip space
uniform vec3 uCameraPos;

#include "light.glsl"

uniform int uShadowKind;
uniform sampler2DShadow uShadow2D;
uniform mat4 uShadowClipFromWorld;
uniform samplerCube uShadowCube;
uniform float uShadowTexelAtUnitDist;
uniform int uShadowOrtho;
uniform int uVolumeMinScatterSteps;

// dist: to the light (unused for orthographic maps, as a directional light's are).
float pointVisibility(vec3 x, vec3 toLight, float dist) {
    if (uShadowKind == SHADOW_NONE) return 1.0;
    float texel = uShadowOrtho != 0 ? uShadowTexelAtUnitDist : uShadowTexelAtUnitDist * dist;
    vec3 q = x + toLight * texel * 1.5;  // a point in the medium has no normal: offset toward the light only
    if (uShadowKind == SHADOW_2D) {
        vec4 c = uShadowClipFromWorld * vec4(q, 1.0);
        vec3 tc = c.xyz / c.w * 0.5 + 0.5;
        if (c.w <= 0.0 || any(lessThan(tc.xy, vec2(0.0))) || any(greaterThan(tc.xy, vec2(1.0)))) return 1.0;
        return texture(uShadow2D, vec3(tc.xy, tc.z));
    }
    vec3 fromLight = q - uLightPos;
    return length(fromLight) <= texture(uShadowCube, fromLight).r ? 1.0 : 0.0;
}

void main() {
    vec4 a = uWorldFromClip * vec4(vUv * 2.0 - 1.0, -1.0, 1.0);
    vec4 b = uWorldFromClip * vec4(vUv * 2.0 - 1.0, 1.0, 1.0);
    vec3 near = a.xyz / a.w, far = b.xyz / b.w;
    vec3 dir = normalize(far - near);
    vec4 pos = texture(uGPosition, vUv);
    float tEnd = pos.w != 0.0 ? length(pos.xyz - near) : length(far - near);
    float t0, t1;
    if (uVolumeOn == 0 || uVolumeSigmaS <= 0.0 || !volumeClip(near, dir, 0.0, tEnd, t0, t1)) discard;
    // At least uVolumeMinScatterSteps: the light's 1/d^2 varies within one voxel of a
    // coarse grid (a constant box is one voxel) when the light is near or inside it.
    int steps = clamp(int(ceil((t1 - t0) / uVolumeStep)), uVolumeMinScatterSteps, uVolumeMaxSteps);
    float dt = (t1 - t0) / float(steps);
    float viewDepth = 0.0;  // optical depth from t0 to the current point
    vec3 sum = vec3(0.0);
    for (int i = 0; i < steps; ++i) {
        vec3 x = near + dir * (t0 + (float(i) + 0.5) * dt);
        float density = volumeDensityAt(x);
        float viewT = exp(-uVolumeSigmaT * (viewDepth + 0.5 * density * dt));
        viewDepth += density * dt;
        if (density <= 0.0) continue;
        vec3 toLight;
        float dist;
        float atten = lightAt(x, toLight, dist);
        if (atten <= 0.0) continue;
        float vis = pointVisibility(x, toLight, dist);
        if (vis <= 0.0) continue;
        float lightT = volumeTransmittance(x, toLight, dist);
        sum += uLightRadiantColor * (atten * vis * lightT * uVolumeSigmaS * density *
                                     hgPhase(dot(toLight, dir), uVolumeG) * viewT * dt);
    }
    outScatter = vec4(finiteOrZero(sum), 0.0);
}
