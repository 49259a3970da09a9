// Surface inputs shared by the G-buffer and RSM passes: the material uniforms
// the renderer sets per primitive (render_resources.cpp bindMaterial,
// indirect_passes.cpp renderRsm), the base-colour lookup and the shading
// normal. Expects vUv0 / vUv1 and vColor (COLOR_0) inputs in the including shader.
uniform vec4 uBaseColorFactor;
uniform int uVertexColors;  // the primitive has COLOR_0 (vColor); else vColor is not read
uniform int uUnlit;
uniform int uAlphaMask;
uniform float uAlphaCutoff;

// Texture slots: enabled flag, which UV set, KHR_texture_transform matrix.
uniform sampler2D uBaseColorTex;
uniform int uHasBaseColorTex;
uniform int uBaseColorUvSet;
uniform mat3 uBaseColorUvXform;

vec2 uvFor(int set, mat3 xform) {
    vec2 uv = set == 1 ? vUv1 : vUv0;
    return (xform * vec3(uv, 1.0)).xy;
}

// Base colour (factor times texture times vertex colour); discards alpha-masked fragments.
vec4 materialBaseColor() {
    vec4 base = uVertexColors != 0 ? uBaseColorFactor * vColor : uBaseColorFactor;
    if (uHasBaseColorTex != 0) base *= texture(uBaseColorTex, uvFor(uBaseColorUvSet, uBaseColorUvXform));
    if (uAlphaMask != 0 && base.a < uAlphaCutoff) discard;
    return base;
}

// Diffuse albedo: unlit materials reflect nothing.
vec3 materialAlbedo(vec4 base) { return uUnlit != 0 ? vec3(0.0) : clamp(base.rgb, 0.0, 1.0); }

// Unit normal from the interpolated vertex normal, or, where that is zero,
// missing or not finite, the triangle's own normal (from the derivatives of
// its position, so call this in uniform control flow). The sign is left to
// the caller, which turns it to face the camera or the light.
vec3 surfaceNormal(vec3 interpolated, vec3 position) {
    vec3 face = cross(dFdx(position), dFdy(position));
    float len2 = dot(interpolated, interpolated);
    if (len2 > 0.0 && !isinf(len2) && !isnan(len2)) return normalize(interpolated);
    float faceLen2 = dot(face, face);
    return faceLen2 > 0.0 && !isinf(faceLen2) ? face * inversesqrt(faceLen2) : vec3(0.0, 1.0, 0.0);
}
