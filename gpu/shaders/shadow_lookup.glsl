// A light's shadow, as LightShadows::bind (gpu/light_shadows.h) binds its map:
// 2D depth on texture unit 3 or a distance cube map on unit 4. Needs light.glsl
// (uLightPos). The direct pass shades with it; the near-field pass tests the
// surfaces its rays reach.
uniform int uShadowKind;
uniform sampler2DShadow uShadow2D;
uniform mat4 uShadowClipFromWorld;
uniform samplerCube uShadowCube;
uniform float uShadowTexelAtUnitDist;  // world size of a texel one unit from the light (ortho: absolute)
uniform int uShadowOrtho;
uniform float uFilterRadius;  // texels

// A fixed Poisson disc; deterministic so identical configs give identical images.
const vec2 POISSON[12] = vec2[](vec2(-0.326, -0.406), vec2(-0.840, -0.074), vec2(-0.696, 0.457),
    vec2(-0.203, 0.621), vec2(0.962, -0.195), vec2(0.473, -0.480), vec2(0.519, 0.767),
    vec2(0.185, -0.893), vec2(0.507, 0.064), vec2(0.896, 0.412), vec2(-0.322, -0.933),
    vec2(-0.792, -0.598));

// dist: to the light (unused for orthographic maps, as a directional light's are).
float visibility(vec3 p, vec3 n, vec3 toLight, float dist) {
    if (uShadowKind == SHADOW_NONE) return 1.0;
    float texel = uShadowOrtho != 0 ? uShadowTexelAtUnitDist : uShadowTexelAtUnitDist * dist;
    // Normal offset against acne, larger at grazing angles.
    float cosTheta = clamp(dot(n, toLight), 0.0, 1.0);
    vec3 q = p + n * texel * (1.0 + 1.5 * sqrt(1.0 - cosTheta * cosTheta)) + toLight * texel * 0.5;
    if (uShadowKind == SHADOW_2D) {
        vec4 c = uShadowClipFromWorld * vec4(q, 1.0);
        vec3 ndc = c.xyz / c.w;
        vec3 tc = ndc * 0.5 + 0.5;
        if (c.w <= 0.0 || any(lessThan(tc.xy, vec2(0.0))) || any(greaterThan(tc.xy, vec2(1.0)))) return 1.0;
        vec2 texelUv = 1.0 / vec2(textureSize(uShadow2D, 0));
        float sum = 0.0;
        for (int i = 0; i < 12; ++i)
            sum += texture(uShadow2D, vec3(tc.xy + POISSON[i] * uFilterRadius * texelUv, tc.z));
        return sum / 12.0;
    }
    // Cube: compare distances along jittered directions around the light-to-point ray.
    vec3 fromLight = q - uLightPos;
    float d = length(fromLight);
    vec3 w = fromLight / d;
    vec3 a = abs(w.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 u = normalize(cross(w, a));
    vec3 v = cross(w, u);
    float spread = uFilterRadius * uShadowTexelAtUnitDist;
    float sum = 0.0;
    for (int i = 0; i < 12; ++i) {
        vec3 dir = w + (u * POISSON[i].x + v * POISSON[i].y) * spread;
        sum += d <= texture(uShadowCube, dir).r ? 1.0 : 0.0;
    }
    return sum / 12.0;
}

