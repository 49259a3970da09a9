#include "common.glsl"
// Reflective shadow map: per texel the surface the light sees, its normal
// (facing the light) and the flux it reflects. For point and spot lights the
// flux of a texel is rho * I(w) * solid angle of the texel, since the
// cos/d^2 of the irradiance and the d^2/cos of the texel's surface area cancel.
// For directional lights it is rho * E * (texel area across the beam).
in vec3 vWorldPos;
in vec3 vNormal;
in vec4 vTangent;
in vec2 vUv0;
in vec2 vUv1;
in vec4 vColor;

layout(location = 0) out vec4 outPosition;  // xyz world, w = 1
layout(location = 1) out vec4 outNormal;
layout(location = 2) out vec4 outFlux;      // rgb flux; w = 1 / the texel's area on the surface

#include "material.glsl"
#include "volume.glsl"

#include "light.glsl"
uniform vec3 uViewAxis;           // this layer's forward axis (perspective views)
uniform float uTexelArea;         // perspective: texel area on the plane at distance 1; ortho: world area

void main() {
    vec3 n = surfaceNormal(vNormal, vWorldPos);  // before any discard: it takes derivatives
    vec3 albedo = materialAlbedo(materialBaseColor());
    vec3 flux;
    float inverseArea;  // flux * inverseArea is the radiant exitance (the near-field pass reads it)
    if (uLightType == LIGHT_DIRECTIONAL) {
        if (dot(n, uLightDir) > 0.0) n = -n;
        flux = albedo * uLightRadiantColor * uTexelArea;
        inverseArea = -dot(n, uLightDir) / uTexelArea;
    } else {
        vec3 v = vWorldPos - uLightPos;
        float d = max(length(v), 1e-6);
        vec3 w = v / d;
        if (dot(n, w) > 0.0) n = -n;
        float cosAxis = max(dot(w, uViewAxis), 1e-4);
        float solidAngle = uTexelArea * cosAxis * cosAxis * cosAxis;
        flux = albedo * uLightRadiantColor * (lightFalloff(1.0, d, -w) * solidAngle);
        inverseArea = -dot(n, w) / (solidAngle * d * d);
    }
    // The volume between the light and the texel: what it lets through is what the surface reflects.
    if (uVolumeOn != 0) {
        bool directional = uLightType == LIGHT_DIRECTIONAL;
        vec3 toLight = directional ? -uLightDir : normalize(uLightPos - vWorldPos);
        float dist = directional ? 3.0e38 : length(uLightPos - vWorldPos);
        flux *= volumeTransmittance(vWorldPos, toLight, dist);
    }
    outPosition = vec4(vWorldPos, 1.0);
    outNormal = vec4(n, 0.0);
    outFlux = vec4(finiteOrZero(flux), isinf(inverseArea) || isnan(inverseArea) ? 0.0 : inverseArea);
}
