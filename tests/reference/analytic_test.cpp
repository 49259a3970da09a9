// The reference renderer against closed-form answers on hand-built scenes
// (no GPU): a Lambertian plane of albedo rho under a punctual light reflects
// L = rho/pi * E, E = I cos(theta) / d^2 (candela) or lux * cos(theta), with
// the shaders' range window and spot falloff; one bounce between a floor and
// a wall equals a numerically integrated form factor. Scenes are a few
// triangles so that every expected value is known at every pixel.
#include "reference/reference_renderer.h"
#include "plane_view.h"
#include "test_util.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

using namespace vpl;
using vpltest::planePointAt;
using vpltest::topCamera;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kSize = 48;

Primitive quad(const std::string& name, const glm::vec3& corner, const glm::vec3& u, const glm::vec3& v, int material) {
    Primitive p;
    p.name = name;
    p.positions = {corner, corner + u, corner + u + v, corner + v};
    p.normals.assign(4, glm::normalize(glm::cross(u, v)));
    p.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    p.indices = {0, 1, 2, 0, 2, 3};
    p.material = material;
    for (auto& q : p.positions) p.bounds.extend(q);
    return p;
}

Material lambert(float rho) {
    Material m;
    m.baseColorFactor = glm::vec4(rho, rho, rho, 1.f);
    return m;
}

// A square plane y = 0, half size `half`, albedo rho (material 0).
Scene planeScene(float half, float rho) {
    Scene s;
    s.primitives.push_back(quad("plane", {-half, 0, half}, {2 * half, 0, 0}, {0, 0, -2 * half}, 0));
    s.materials.push_back(lambert(rho));
    s.bounds = s.primitives[0].bounds;
    s.bounds.extend(glm::vec3(0, 0.5f, 0));
    return s;
}

RenderSettings clampDisplay() {
    RenderSettings rs;
    rs.toneMap = ToneMap::Clamp;
    return rs;
}

ref::ReferenceSettings directOnly() {
    ref::ReferenceSettings s;
    s.bounces = 0;
    s.samplesPerPixel = 1;
    return s;
}

FrameLight light(LightType type, glm::vec3 position, glm::vec3 direction, float intensity) {
    FrameLight l;
    l.type = type;
    l.position = position;
    l.direction = glm::normalize(direction);
    l.intensity = intensity;
    return l;
}

float red(const ref::ReferenceImage& img, int x, int y) { return img.linearRgb[(std::size_t(y) * img.width + x) * 3]; }

// Largest relative error of the red channel over every pixel whose expected value exceeds `floor`.
template <class F>
double maxRelError(const ref::ReferenceImage& img, const FrameCamera& cam, F expected, float floor = 1e-6f) {
    double worst = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const float want = expected(planePointAt(cam, x, y, kSize));
            const float got = red(img, x, y);
            if (want > floor) worst = std::max(worst, double(std::abs(got - want) / want));
            else EXPECT_LT(got, 1e-6f) << x << "," << y;
        }
    return worst;
}

}  // namespace

TEST(ReferenceAnalytic, PointLightFollowsInverseSquareLaw) {
    const float rho = 0.5f, intensity = 10.f;
    const glm::vec3 pos(0.3f, 1.5f, -0.2f);
    const Scene scene = planeScene(4.f, rho);
    ref::ReferenceRenderer r(scene, clampDisplay(), directOnly(), kSize, kSize);
    FrameSetup f;
    f.camera = topCamera();
    f.lights.push_back(light(LightType::Point, pos, {0, -1, 0}, intensity));
    const auto img = r.render(f);
    // Exact but for float rounding.
    EXPECT_LT(maxRelError(img, f.camera, [&](glm::vec3 p) {
                  const glm::vec3 l = pos - p;
                  const float d2 = glm::dot(l, l);
                  return rho / kPi * intensity * (l.y / std::sqrt(d2)) / d2;
              }),
              1e-4);
    // The camera sees the plane where an independent ray-plane intersection says.
    const auto probe = r.probe(f);
    for (int y = 0; y < kSize; y += 7)
        for (int x = 0; x < kSize; x += 5) {
            const auto& p = probe[std::size_t(y) * kSize + x];
            EXPECT_EQ(p.primitive, 0);
            EXPECT_LT(glm::length(p.position - planePointAt(f.camera, x, y, kSize)), 1e-4f);
            EXPECT_NEAR(p.normal.y, 1.f, 1e-6f);
        }
}

TEST(ReferenceAnalytic, SpotConeAndRangeWindowAsTheShaders) {
    const float rho = 0.8f, intensity = 20.f, inner = glm::radians(15.f), outer = glm::radians(30.f), range = 1.6f;
    const glm::vec3 pos(0, 1.f, 0);
    const Scene scene = planeScene(4.f, rho);
    ref::ReferenceRenderer r(scene, clampDisplay(), directOnly(), kSize, kSize);
    FrameSetup f;
    f.camera = topCamera();
    FrameLight spot = light(LightType::Spot, pos, {0, -1, 0}, intensity);
    spot.innerConeRad = inner;
    spot.outerConeRad = outer;
    spot.range = range;
    f.lights.push_back(spot);
    const auto img = r.render(f);
    EXPECT_LT(maxRelError(img, f.camera, [&](glm::vec3 p) {
                  const glm::vec3 l = pos - p;
                  const float d = glm::length(l), cd = l.y / d;
                  // glTF's cone falloff, squared, as direct_light.frag.glsl applies it.
                  const float scale = 1.f / (std::cos(inner) - std::cos(outer));
                  const float s = std::clamp((cd - std::cos(outer)) * scale, 0.f, 1.f);
                  const float window = std::clamp(1.f - std::pow(d / range, 4.f), 0.f, 1.f);
                  return rho / kPi * intensity * s * s * window * cd / (d * d);
              }),
              1e-3);  // the cone's clamp magnifies float rounding near its edge
}

TEST(ReferenceAnalytic, DirectionalLightGivesUniformIlluminanceAndColour) {
    const float rho = 0.3f, lux = 5.f;
    const Scene scene = planeScene(4.f, rho);
    ref::ReferenceRenderer r(scene, clampDisplay(), directOnly(), kSize, kSize);
    FrameSetup f;
    f.camera = topCamera();
    const glm::vec3 dir = glm::normalize(glm::vec3(0.3f, -1.f, 0.2f));
    FrameLight sun = light(LightType::Directional, {}, dir, lux);
    sun.color = {1.f, 0.5f, 0.25f};
    f.lights.push_back(sun);
    const auto img = r.render(f);
    const float want = rho / kPi * lux * -dir.y;
    EXPECT_LT(maxRelError(img, f.camera, [&](glm::vec3) { return want; }), 1e-5);
    EXPECT_NEAR(img.linearRgb[1], want * 0.5f, want * 1e-5f);
    EXPECT_NEAR(img.linearRgb[2], want * 0.25f, want * 1e-5f);
}

TEST(ReferenceAnalytic, OccluderShadowsExactlyAndAlphaMaskLetsLightThrough) {
    for (const float alpha : {1.f, 0.3f}) {
        Scene scene = planeScene(4.f, 0.5f);
        // A 0.8 m square at y = 0.75 between the point light and the plane.
        Material blocker = lambert(0.5f);
        blocker.alphaMode = AlphaMode::Mask;
        blocker.alphaCutoff = 0.5f;
        blocker.baseColorFactor.w = alpha;
        scene.materials.push_back(blocker);
        scene.primitives.push_back(quad("blocker", {-0.4f, 0.75f, 0.4f}, {0.8f, 0, 0}, {0, 0, -0.8f}, 1));
        ref::ReferenceRenderer r(scene, clampDisplay(), directOnly(), kSize, kSize);
        FrameSetup f;
        f.camera = topCamera();
        const glm::vec3 pos(0, 1.5f, 0);
        f.lights.push_back(light(LightType::Point, pos, {0, -1, 0}, 10.f));
        const auto img = r.render(f);
        const auto probe = r.probe(f);
        int shadowed = 0, lit = 0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const glm::vec3 p = planePointAt(f.camera, x, y, kSize);
                const auto& pr = probe[std::size_t(y) * kSize + x];
                // Where the camera's ray crosses the opaque blocker, the camera sees the blocker.
                const glm::vec3 q = f.camera.position + (p - f.camera.position) * ((3.f - 0.75f) / 3.f);
                const float fromEdge = std::min(std::abs(std::abs(q.x) - 0.4f), std::abs(std::abs(q.z) - 0.4f));
                const bool seesBlocker = std::abs(q.x) < 0.4f && std::abs(q.z) < 0.4f;
                if (fromEdge < 0.02f && std::max(std::abs(q.x), std::abs(q.z)) < 0.42f) continue;
                if (alpha >= 0.5f && seesBlocker) {
                    EXPECT_EQ(pr.primitive, 1);
                    continue;
                }
                EXPECT_EQ(pr.primitive, 0) << x << "," << y;
                // Plane points whose ray to the light crosses the blocker's square are dark.
                const float t = (0.75f - p.y) / (pos.y - p.y);
                const glm::vec3 c = p + (pos - p) * t;
                const bool behind = std::abs(c.x) < 0.4f && std::abs(c.z) < 0.4f;
                const bool nearEdge = std::abs(std::abs(c.x) - 0.4f) < 0.02f || std::abs(std::abs(c.z) - 0.4f) < 0.02f;
                if (nearEdge) continue;
                const glm::vec3 l = pos - p;
                const float d2 = glm::dot(l, l);
                const float want = 0.5f / kPi * 10.f * (l.y / std::sqrt(d2)) / d2;
                if (behind && alpha >= 0.5f) {
                    EXPECT_EQ(red(img, x, y), 0.f) << x << "," << y;
                    ++shadowed;
                } else {
                    EXPECT_NEAR(red(img, x, y), want, want * 1e-4f) << x << "," << y << " alpha " << alpha;
                    ++lit;
                }
            }
        EXPECT_GT(lit, 100);
        if (alpha >= 0.5f) {
            EXPECT_GT(shadowed, 20);
        }
    }
}

TEST(ReferenceAnalytic, UnlitEmissionAndBackgroundAreShownAsGiven) {
    Scene scene = planeScene(1.f, 0.5f);  // 2 m square: the view's corners miss it
    scene.materials[0].unlit = true;
    scene.materials[0].baseColorFactor = {0.2f, 0.4f, 0.6f, 1.f};
    // A small emissive square next to it.
    Material glow = lambert(0.f);
    glow.emissiveFactor = {3.f, 2.f, 1.f};
    scene.materials.push_back(glow);
    scene.primitives.push_back(quad("glow", {1.05f, 0.f, 0.2f}, {0.3f, 0, 0}, {0, 0, -0.4f}, 1));
    RenderSettings display = clampDisplay();
    display.background = {0.05f, 0.1f, 0.15f};
    ref::ReferenceRenderer r(scene, display, directOnly(), kSize, kSize);
    FrameSetup f;
    f.camera = topCamera();
    f.lights.push_back(light(LightType::Point, {0, 1, 0}, {0, -1, 0}, 10.f));
    const auto img = r.render(f);
    auto px = [&](int x, int y) {
        const std::size_t i = (std::size_t(y) * kSize + x) * 3;
        return glm::vec3(img.linearRgb[i], img.linearRgb[i + 1], img.linearRgb[i + 2]);
    };
    // Unlit: the base colour, no reflected light even under a light.
    EXPECT_EQ(px(kSize / 2, kSize / 2), glm::vec3(0.2f, 0.4f, 0.6f));
    // Nothing there: the background.
    EXPECT_EQ(px(0, 0), glm::vec3(0.05f, 0.1f, 0.15f));
    // The emissive square (black albedo): its emission alone.
    const glm::mat4 clipFromWorld = f.camera.clipFromView * f.camera.viewFromWorld;
    const glm::vec4 c = clipFromWorld * glm::vec4(1.2f, 0.f, 0.f, 1.f);
    const int gx = int((c.x / c.w * 0.5f + 0.5f) * kSize), gy = int((0.5f - c.y / c.w * 0.5f) * kSize);
    EXPECT_EQ(px(gx, gy), glm::vec3(3.f, 2.f, 1.f));
    // The PNG is the clamp tone map of the same radiance, sRGB encoded.
    EXPECT_EQ(img.displayRgba8[(std::size_t(gy) * kSize + gx) * 4], 255);
}

TEST(ReferenceAnalytic, BaseColourTextureIsDecodedFromSrgbAndTransformed) {
    Scene scene = planeScene(4.f, 1.f);
    // 2x1 texels, sRGB 188 (linear 0.5) on the left and 255 on the right, nearest filtering.
    Texture tex;
    tex.name = "halves";
    tex.width = 2;
    tex.height = 1;
    tex.rgba8 = {188, 188, 188, 255, 255, 255, 255, 255};
    tex.magFilter = 9728;
    tex.minFilter = 9728;
    scene.textures.push_back(tex);
    scene.materials[0].baseColorTexture.texture = 0;
    // KHR_texture_transform: u' = 0.5 u + 0.5 shows only the right (white) half.
    scene.materials[0].baseColorTexture.uvFromTexCoord = glm::mat3(glm::vec3(0.5f, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0.5f, 0, 1));
    FrameSetup f;
    f.camera = topCamera();
    const float lux = 2.f;
    f.lights.push_back(light(LightType::Directional, {}, {0, -1, 0}, lux));
    {
        ref::ReferenceRenderer r(scene, clampDisplay(), directOnly(), kSize, kSize);
        const auto img = r.render(f);
        EXPECT_NEAR(red(img, 5, 20), 1.f / kPi * lux, 1e-5f);
        EXPECT_NEAR(red(img, 40, 20), 1.f / kPi * lux, 1e-5f);
    }
    scene.materials[0].baseColorTexture.uvFromTexCoord = glm::mat3(1.f);
    {
        ref::ReferenceRenderer r(scene, clampDisplay(), directOnly(), kSize, kSize);
        const auto img = r.render(f);
        // The plane's u runs along +x: the left half of the image is the left texel.
        const double decoded = std::pow((188.0 / 255.0 + 0.055) / 1.055, 2.4);  // IEC 61966-2-1
        EXPECT_NEAR(red(img, 5, 20), decoded / kPi * lux, 1e-5);
        EXPECT_NEAR(red(img, 40, 20), 1.f / kPi * lux, 1e-5f);
    }
}

TEST(ReferenceAnalytic, OrthographicCameraSeesAParallelGrid) {
    const Scene scene = planeScene(4.f, 0.5f);
    FrameSetup f;
    f.camera.position = {0, 3, 0};
    f.camera.perspective = false;
    f.camera.viewFromWorld = glm::lookAt(f.camera.position, glm::vec3(0), glm::vec3(0, 0, -1));
    f.camera.clipFromView = glm::ortho(-1.f, 1.f, -1.f, 1.f, 0.5f, 10.f);
    f.lights.push_back(light(LightType::Directional, {}, {0, -1, 0}, 1.f));
    ref::ReferenceRenderer r(scene, clampDisplay(), directOnly(), kSize, kSize);
    const auto probe = r.probe(f);
    for (int y = 0; y < kSize; y += 3)
        for (int x = 0; x < kSize; x += 3) {
            const glm::vec3 want(-1.f + (x + 0.5f) * 2.f / kSize, 0.f, -1.f + (y + 0.5f) * 2.f / kSize);
            EXPECT_LT(glm::length(probe[std::size_t(y) * kSize + x].position - want), 1e-5f) << x << "," << y;
        }
}

TEST(ReferenceAnalytic, OneBounceMatchesTheFormFactorIntegral) {
    // A 2 x 2 m floor (y = 0, x, z in [-1, 1], albedo 0.5) and a wall at z = -1
    // (facing +z, white but for albedo 0.8); a point light above the floor
    // facing away from nothing. Planes cannot see themselves, so the wall's
    // one-bounce light comes from the floor alone:
    //   L_ind(x) = rho_w / pi * integral over the floor of
    //              L_f(y) cos_x cos_y / |x - y|^2 dA,  L_f(y) = rho_f / pi * I cos / d^2,
    // which a fine midpoint rule gives to 1e-4. The light sits in front of the
    // wall (z > -1) so it does not light the wall's back.
    const float rhoF = 0.5f, rhoW = 0.8f, intensity = 4.f;
    const glm::vec3 lightPos(0.2f, 0.8f, -0.3f);
    Scene scene;
    scene.materials = {lambert(rhoF), lambert(rhoW)};
    scene.primitives.push_back(quad("floor", {-1, 0, 1}, {2, 0, 0}, {0, 0, -2}, 0));
    scene.primitives.push_back(quad("wall", {-1, 0, -1}, {2, 0, 0}, {0, 2, 0}, 1));
    for (const auto& p : scene.primitives) scene.bounds.extend(p.bounds);
    // The camera looks at the wall's middle from the front.
    FrameSetup f;
    f.camera.position = {0, 0.7f, 1.5f};
    f.camera.viewFromWorld = glm::lookAt(f.camera.position, glm::vec3(0, 0.7f, -1), glm::vec3(0, 1, 0));
    f.camera.clipFromView = glm::perspective(glm::radians(12.f), 1.f, 0.1f, 10.f);
    f.lights.push_back(light(LightType::Point, lightPos, {0, -1, 0}, intensity));
    constexpr int size = 8;
    ref::ReferenceSettings one;
    one.samplesPerPixel = 20000;
    one.bounces = 1;
    ref::ReferenceRenderer withBounce(scene, clampDisplay(), one, size, size);
    ref::ReferenceRenderer direct(scene, clampDisplay(), directOnly(), size, size);
    const auto a = withBounce.render(f), b = direct.render(f);
    const auto probe = direct.probe(f);

    double sumGot = 0, sumWant = 0;
    constexpr int n = 400;  // midpoint rule on the floor
    for (int i = 0; i < size * size; ++i) {
        ASSERT_EQ(probe[std::size_t(i)].primitive, 1);
        const glm::dvec3 x(probe[std::size_t(i)].position);
        double integral = 0;
        for (int iz = 0; iz < n; ++iz)
            for (int ix = 0; ix < n; ++ix) {
                const glm::dvec3 y(-1.0 + (ix + 0.5) * 2.0 / n, 0.0, -1.0 + (iz + 0.5) * 2.0 / n);
                const glm::dvec3 toLight = glm::dvec3(lightPos) - y;
                const double dl2 = glm::dot(toLight, toLight);
                const double lf = rhoF / kPi * intensity * (toLight.y / std::sqrt(dl2)) / dl2;
                const glm::dvec3 xy = y - x;
                const double r2 = glm::dot(xy, xy), r = std::sqrt(r2);
                const double cosX = xy.z / r;   // wall normal +z, toward the floor point
                const double cosY = -xy.y / r;  // floor normal +y, toward the wall point
                if (cosX > 0 && cosY > 0) integral += lf * cosX * cosY / r2 * (4.0 / (n * n));
            }
        sumWant += rhoW / kPi * integral;
        sumGot += double(a.linearRgb[std::size_t(i) * 3]) - double(b.linearRgb[std::size_t(i) * 3]);
    }
    // 64 pixels x 20000 paths: seeds 0..7 gave ratios 0.9980..1.0026 (mean
    // 1.0000, standard deviation 0.16%); 1% is six standard deviations.
    EXPECT_NEAR(sumGot / sumWant, 1.0, 0.01) << "indirect " << sumGot / 64 << " vs " << sumWant / 64;
}

TEST(ReferenceAnalytic, MoreBouncesAddLessAndLessLight) {
    // A closed box of albedo 0.5 lit by one point light: each bounce adds
    // roughly half the previous one's light.
    Scene scene;
    scene.materials = {lambert(0.5f)};
    const glm::vec3 lo(-1, 0, -1), hi(1, 2, 1);
    scene.primitives.push_back(quad("floor", {-1, 0, 1}, {2, 0, 0}, {0, 0, -2}, 0));
    scene.primitives.push_back(quad("ceiling", {-1, 2, -1}, {2, 0, 0}, {0, 0, 2}, 0));
    scene.primitives.push_back(quad("back", {-1, 0, -1}, {2, 0, 0}, {0, 2, 0}, 0));
    scene.primitives.push_back(quad("front", {1, 0, 1}, {-2, 0, 0}, {0, 2, 0}, 0));
    scene.primitives.push_back(quad("left", {-1, 0, 1}, {0, 0, -2}, {0, 2, 0}, 0));
    scene.primitives.push_back(quad("right", {1, 0, -1}, {0, 0, 2}, {0, 2, 0}, 0));
    for (const auto& p : scene.primitives) scene.bounds.extend(p.bounds);
    FrameSetup f;
    f.camera.position = {0, 1, 0.9f};
    f.camera.viewFromWorld = glm::lookAt(f.camera.position, glm::vec3(0, 0.8f, -1), glm::vec3(0, 1, 0));
    f.camera.clipFromView = glm::perspective(glm::radians(80.f), 1.f, 0.05f, 5.f);
    f.lights.push_back(light(LightType::Point, {0, 1.9f, 0}, {0, -1, 0}, 2.f));
    constexpr int size = 16;
    double mean[4] = {};
    for (int bounces = 0; bounces <= 3; ++bounces) {
        ref::ReferenceSettings s;
        s.samplesPerPixel = 256;
        s.bounces = bounces;
        ref::ReferenceRenderer r(scene, clampDisplay(), s, size, size);
        const auto img = r.render(f);
        for (float v : img.linearRgb) mean[bounces] += v / img.linearRgb.size();
    }
    const double add1 = mean[1] - mean[0], add2 = mean[2] - mean[1], add3 = mean[3] - mean[2];
    EXPECT_GT(add1, 0.1 * mean[0]);
    EXPECT_GT(add2, 0.0);
    EXPECT_GT(add3, 0.0);
    // Every bounce multiplies by albedo 0.5 times what the box's walls see of each other (< 1).
    EXPECT_LT(add2, 0.6 * add1);
    EXPECT_LT(add3, 0.6 * add2);
}

TEST(ReferenceAnalytic, PrimaryLightOnlyBouncesTheFirstLitLight) {
    // Two lights; with indirectFromAllLights = false the bounce carries the
    // first (lit) one only. The random directions are the same for the same
    // seed, so its indirect light equals the indirect light of a render with
    // only that light.
    Scene scene;
    scene.materials = {lambert(0.7f), lambert(0.6f)};
    scene.primitives.push_back(quad("floor", {-1, 0, 1}, {2, 0, 0}, {0, 0, -2}, 0));
    scene.primitives.push_back(quad("wall", {-1, 0, -1}, {2, 0, 0}, {0, 2, 0}, 1));
    for (const auto& p : scene.primitives) scene.bounds.extend(p.bounds);
    FrameSetup both;
    both.camera.position = {0, 0.7f, 1.5f};
    both.camera.viewFromWorld = glm::lookAt(both.camera.position, glm::vec3(0, 0.5f, -1), glm::vec3(0, 1, 0));
    both.camera.clipFromView = glm::perspective(glm::radians(60.f), 1.f, 0.1f, 10.f);
    FrameLight off = light(LightType::Point, {0, 1, 0}, {0, -1, 0}, 0.f);
    both.lights = {off, light(LightType::Point, {0.5f, 0.6f, 0.f}, {0, -1, 0}, 3.f),
                   light(LightType::Point, {-0.5f, 1.2f, -0.5f}, {0, -1, 0}, 5.f)};
    FrameSetup first = both;
    first.lights.pop_back();
    constexpr int size = 16;
    auto indirectOf = [&](const FrameSetup& f, bool all) {
        ref::ReferenceSettings s;
        s.samplesPerPixel = 8;
        s.indirectFromAllLights = all;
        ref::ReferenceRenderer withBounce(scene, clampDisplay(), s, size, size);
        ref::ReferenceRenderer direct(scene, clampDisplay(), directOnly(), size, size);
        const auto a = withBounce.render(f), b = direct.render(f);
        std::vector<float> d(a.linearRgb.size());
        for (std::size_t i = 0; i < d.size(); ++i) d[i] = a.linearRgb[i] - b.linearRgb[i];
        return d;
    };
    const auto primaryOnly = indirectOf(both, false), onlyFirst = indirectOf(first, true), all = indirectOf(both, true);
    double sumPrimary = 0, sumAll = 0;
    for (std::size_t i = 0; i < primaryOnly.size(); ++i) {
        EXPECT_NEAR(primaryOnly[i], onlyFirst[i], 1e-5f + 1e-4f * std::abs(onlyFirst[i])) << i;
        sumPrimary += primaryOnly[i];
        sumAll += all[i];
    }
    EXPECT_GT(sumAll, sumPrimary * 1.2);  // the second light's bounce is missing from the GPU's choice
}

TEST(ReferenceAnalytic, SameSeedSameImageWhateverTheThreadCount) {
    const Scene scene = planeScene(4.f, 0.5f);
    FrameSetup f;
    f.camera = topCamera();
    f.lights.push_back(light(LightType::Point, {0.3f, 1.5f, -0.2f}, {0, -1, 0}, 10.f));
    auto renderWith = [&](int threads, std::uint64_t seed, bool jitter) {
        ref::ReferenceSettings s;
        s.samplesPerPixel = 4;
        s.threads = threads;
        s.seed = seed;
        s.jitter = jitter;
        ref::ReferenceRenderer r(scene, clampDisplay(), s, kSize, kSize);
        return r.render(f).linearRgb;
    };
    EXPECT_EQ(renderWith(1, 7, true), renderWith(2, 7, true));
    EXPECT_EQ(renderWith(1, 7, true), renderWith(0, 7, true));
    EXPECT_NE(renderWith(2, 7, true), renderWith(2, 8, true));
}

TEST(ReferenceAnalytic, RefusesSettingsOutOfRange) {
    const Scene scene = planeScene(1.f, 0.5f);
    ref::ReferenceSettings s;
    s.samplesPerPixel = 0;
    EXPECT_THROW(ref::ReferenceRenderer(scene, clampDisplay(), s, 8, 8), InputError);
    s.samplesPerPixel = 1;
    s.bounces = -1;
    EXPECT_THROW(ref::ReferenceRenderer(scene, clampDisplay(), s, 8, 8), InputError);
}
