#include "common.glsl"
// Adds one punctual light's reflected radiance (Lambertian, glTF units:
// candela for point/spot, lux for directional) with filtered shadows.
in vec2 vUv;
out vec4 outRadiance;

#include "volume.glsl"

uniform sampler2D uGPosition;
uniform sampler2D uGNormal;
uniform sampler2D uGAlbedo;

#include "light.glsl"

#include "shadow_lookup.glsl"

void main() {
    vec4 pos = texture(uGPosition, vUv);
    if (pos.w == 0.0) discard;
    vec3 albedo = texture(uGAlbedo, vUv).rgb;
    vec3 n = texture(uGNormal, vUv).xyz;
    vec3 p = pos.xyz;

    vec3 toLight;
    float dist;
    float atten = lightAt(p, toLight, dist);
    float cosTheta = dot(n, toLight);
    if (cosTheta <= 0.0 || atten <= 0.0) discard;
    float vis = visibility(p, n, toLight, dist);
    if (uVolumeOn != 0) vis *= volumeTransmittance(p, toLight, dist);
    vec3 irradiance = uLightRadiantColor * (cosTheta * atten * vis);
    outRadiance = vec4(finiteOrZero(albedo / PI * irradiance), 0.0);
}
