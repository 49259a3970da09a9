#include "common.glsl"
// Writes the G-buffer: world position, shading normal, linear albedo, emission.
in vec3 vWorldPos;
in vec3 vNormal;
in vec4 vTangent;
in vec2 vUv0;
in vec2 vUv1;
in vec4 vColor;

layout(location = 0) out vec4 outPosition;  // xyz world, w = 1 where there is geometry
layout(location = 1) out vec4 outNormal;    // xyz unit shading normal facing the viewer; w: coverage (blend layer)
layout(location = 2) out vec4 outAlbedo;    // rgb linear diffuse albedo (0 for unlit); w: 1, 2 on a shadow catcher
layout(location = 3) out vec4 outEmission;  // rgb emitted radiance (unlit: the base colour)

#include "material.glsl"

uniform vec3 uCameraPos;
uniform vec3 uEmissiveFactor;
uniform sampler2D uEmissiveTex;
uniform int uHasEmissiveTex;
uniform int uEmissiveUvSet;
uniform mat3 uEmissiveUvXform;
uniform sampler2D uNormalTex;
uniform int uHasNormalTex;
uniform int uNormalUvSet;
uniform mat3 uNormalUvXform;
uniform float uNormalScale;
uniform int uBlendLayer;  // drawing the blend layer (gbuffer.h): w of the normal is the base colour's alpha
uniform int uShadowCatcher;  // Material::shadowCatcher (pipeline/ground.h)

void main() {
    vec3 n = surfaceNormal(vNormal, vWorldPos);  // before any discard: it takes derivatives
    vec4 base = materialBaseColor();
    if (uHasNormalTex != 0 && dot(vTangent.xyz, vTangent.xyz) > 0.0) {
        vec3 t = normalize(vTangent.xyz - n * dot(n, vTangent.xyz));
        vec3 b = cross(n, t) * (vTangent.w < 0.0 ? -1.0 : 1.0);
        vec3 m = texture(uNormalTex, uvFor(uNormalUvSet, uNormalUvXform)).xyz * 2.0 - 1.0;
        m.xy *= uNormalScale;
        vec3 mapped = t * m.x + b * m.y + n * m.z;
        if (dot(mapped, mapped) > 1e-12 && !any(isnan(mapped))) n = normalize(mapped);
    }
    // Shade the side the camera sees: scans are often open or single-sided.
    if (dot(n, uCameraPos - vWorldPos) < 0.0) n = -n;

    vec3 emission = uEmissiveFactor;
    if (uHasEmissiveTex != 0) emission *= texture(uEmissiveTex, uvFor(uEmissiveUvSet, uEmissiveUvXform)).rgb;

    outPosition = vec4(vWorldPos, 1.0);
    outNormal = vec4(n, uBlendLayer != 0 ? clamp(base.a, 0.0, 1.0) : 0.0);
    if (uUnlit != 0) {
        outAlbedo = vec4(0.0);
        outEmission = vec4(finiteOrZero(base.rgb), 1.0);
    } else {
        outAlbedo = vec4(materialAlbedo(base), uShadowCatcher != 0 ? 2.0 : 1.0);
        outEmission = vec4(finiteOrZero(emission), 0.0);
    }
}
