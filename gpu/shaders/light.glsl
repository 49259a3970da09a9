// One punctual light as setLightUniforms (gpu/direct_passes.cpp) sets it, in
// glTF's units: candela for point and spot lights, lux for directional ones.
uniform int uLightType;
uniform vec3 uLightPos;
uniform vec3 uLightDir;           // unit, where the light points
uniform vec3 uLightRadiantColor;  // colour * intensity
uniform float uLightRange;        // 0 = infinite
uniform float uSpotScale;         // glTF cone falloff: clamp(cd * scale + offset)^2
uniform float uSpotOffset;

// `atten` times glTF's range window and spot cone at distance dist, toLight
// the unit direction from the point toward the light.
float lightFalloff(float atten, float dist, vec3 toLight) {
    if (uLightRange > 0.0) {
        float r = dist / uLightRange;
        atten *= clamp(1.0 - r * r * r * r, 0.0, 1.0);
    }
    if (uLightType == LIGHT_SPOT) {
        float s = clamp(dot(uLightDir, -toLight) * uSpotScale + uSpotOffset, 0.0, 1.0);
        atten *= s * s;
    }
    return atten;
}

// The light at x per unit of uLightRadiantColor (1/d^2 and the falloffs; 1
// for a directional light), the unit direction toward it and its distance
// (3.0e38 for a directional light: beyond anything a ray marches).
float lightAt(vec3 x, out vec3 toLight, out float dist) {
    if (uLightType == LIGHT_DIRECTIONAL) {
        toLight = -uLightDir;
        dist = 3.0e38;
        return 1.0;
    }
    vec3 l = uLightPos - x;
    dist = max(length(l), 1e-6);
    toLight = l / dist;
    return lightFalloff(1.0 / (dist * dist), dist, toLight);
}
