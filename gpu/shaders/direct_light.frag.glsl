#include "common.glsl"
// Adds one punctual light's reflected radiance (Lambertian, glTF units:
// candela for point/spot, lux for directional) with filtered shadows; on a
// shadow catcher (G-buffer albedo w = 2, pipeline/ground.h) alpha adds the
// luminance of that radiance unshadowed, which the resolve pass compares.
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
    vec4 albedoCatcher = texture(uGAlbedo, vUv);
    vec3 albedo = albedoCatcher.rgb;
    vec3 n = texture(uGNormal, vUv).xyz;
    vec3 p = pos.xyz;

    vec3 toLight;
    float dist;
    float atten = lightAt(p, toLight, dist);
    float cosTheta = dot(n, toLight);
    if (cosTheta <= 0.0 || atten <= 0.0) discard;
    float through = uVolumeOn != 0 ? volumeTransmittance(p, toLight, dist) : 1.0;
    float vis = visibility(p, n, toLight, dist) * through;
    vec3 irradiance = uLightRadiantColor * (cosTheta * atten * vis);
    float catcher = 0.0;
    if (albedoCatcher.w == 2.0)
        catcher = dot(finiteOrZero(albedo / PI * uLightRadiantColor * (cosTheta * atten * through)), LUMINANCE);
    outRadiance = vec4(finiteOrZero(albedo / PI * irradiance), catcher);
}
