// The scene's volume (one on the GPU) as pipeline/volume.h defines it: a
// dense R32F 3D texture over grid space [0,n]^3, trilinear between voxel
// centres (GL_LINEAR, CLAMP_TO_EDGE), 0 outside the box; transmittance by the
// midpoint rule in steps of uVolumeStep (half the finest voxel), closed form
// for a constant grid. Positions and directions are in render space.
// Included only where uVolumeOn is set by the C++ side; with it 0 nothing here runs.
uniform int uVolumeOn;
uniform sampler3D uVolumeDensity;
uniform mat4 uVolumeGridFromRender;
uniform vec3 uVolumeDims;         // nx, ny, nz
uniform float uVolumeSigmaS;      // per unit density
uniform float uVolumeSigmaT;
uniform float uVolumeG;
uniform int uVolumeConstant;      // every voxel is uVolumeDensity0
uniform float uVolumeDensity0;
uniform float uVolumeStep;        // render-space march step
uniform int uVolumeMaxSteps;      // per march (bounded cost per pixel)

// [t0, t1] within [tmin, tmax] where p + t dir is inside the grid's box.
bool volumeClip(vec3 p, vec3 dir, float tmin, float tmax, out float t0, out float t1) {
    vec3 o = (uVolumeGridFromRender * vec4(p, 1.0)).xyz;
    vec3 d = mat3(uVolumeGridFromRender) * dir;
    t0 = tmin;
    t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < 0.0 || o[a] > uVolumeDims[a]) return false;
            continue;
        }
        float ta = -o[a] / d[a], tb = (uVolumeDims[a] - o[a]) / d[a];
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
    }
    return t0 < t1;
}

float volumeDensityAt(vec3 p) {
    vec3 g = (uVolumeGridFromRender * vec4(p, 1.0)).xyz;
    if (any(lessThan(g, vec3(0.0))) || any(greaterThan(g, uVolumeDims))) return 0.0;
    return uVolumeConstant != 0 ? uVolumeDensity0 : texture(uVolumeDensity, g / uVolumeDims).r;
}

float volumeTransmittance(vec3 p, vec3 dir, float tmax) {
    float t0, t1;
    if (uVolumeOn == 0 || uVolumeSigmaT <= 0.0 || !volumeClip(p, dir, 0.0, tmax, t0, t1)) return 1.0;
    float len = t1 - t0;
    if (uVolumeConstant != 0) return exp(-uVolumeSigmaT * uVolumeDensity0 * len);
    int steps = clamp(int(ceil(len / uVolumeStep)), 1, uVolumeMaxSteps);
    float dt = len / float(steps);
    float depth = 0.0;
    for (int i = 0; i < steps; ++i) depth += volumeDensityAt(p + dir * (t0 + (float(i) + 0.5) * dt));
    return exp(-uVolumeSigmaT * depth * dt);
}

float hgPhase(float cosTheta, float g) {
    float denom = 1.0 + g * g - 2.0 * g * clamp(cosTheta, -1.0, 1.0);
    return (1.0 - g * g) / (4.0 * PI * denom * sqrt(denom));
}
