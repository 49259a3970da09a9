#include "reference/reference_renderer.h"

#include "reference/reference_lights.h"
#include "reference/traced_surfaces.h"

#include "pipeline/display.h"
#include "pipeline/error.h"
#include "pipeline/ground.h"
#include "pipeline/motion.h"
#include "pipeline/studio_rig.h"
#include "pipeline/volume.h"
#include "pipeline/vpl.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace vpl::ref {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kInf = std::numeric_limits<float>::infinity();

// Media: transmittance marched in steps of half the finest voxel (exact for
// constant grids); in-scattering over at least 32 and at most 4096 strata.
constexpr float kMarchStepVoxels = 0.5f;
constexpr int kMinStrata = 32, kMaxStrata = 4096;

// SplitMix64 (Steele, Lea, Flood 2014): one stream per pixel, seeded from the
// run's seed, the frame and the pixel index, so a pixel's samples do not
// depend on which thread renders it or in which order.
struct Rng {
    std::uint64_t state;
    static std::uint64_t mix(std::uint64_t z) {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    Rng(std::uint64_t seed, int frame, std::uint64_t pixel)
        : state(mix(mix(mix(seed + 0x9e3779b97f4a7c15ull) ^ std::uint64_t(std::uint32_t(frame))) ^ pixel)) {}
    std::uint64_t next() { return mix(state += 0x9e3779b97f4a7c15ull); }
    float uniform() { return float(next() >> 40) * 0x1p-24f; }  // [0, 1)
};

// Orthonormal basis around unit n (Duff et al. 2017, "Building an
// orthonormal basis, revisited").
void basisAround(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    const float sign = std::copysign(1.f, n.z);
    const float a = -1.f / (sign + n.z);
    const float c = n.x * n.y * a;
    t = glm::vec3(1.f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = glm::vec3(c, sign + n.y * n.y * a, -n.y);
}

glm::vec3 finiteOrZero(glm::vec3 v) {
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(v[c])) v[c] = 0.f;
    return v;
}

// The visible side of a surface point and what it reflects and emits.
struct Surface {
    glm::vec3 position{0.f};
    glm::vec3 geometricNormal{0.f};  // unit, on the viewer's side
    glm::vec3 normal{0.f};           // shading normal (normal map applied), on the viewer's side
    glm::vec3 albedo{0.f};           // linear diffuse albedo, 0 for unlit
    glm::vec3 emission{0.f};
    int primitive = -1;
    bool shadowCatcher = false;      // Material::shadowCatcher (pipeline/ground.h)
};

void recordEmbreeError(void* user, RTCError, const char* message) {
    auto* out = static_cast<std::string*>(user);
    if (out->empty()) *out = message ? message : "unknown Embree error";
}

}  // namespace

struct ReferenceRenderer::Impl {
    const Scene& scene;
    RenderSettings display;
    ReferenceSettings settings;
    int width, height;
    RTCDevice device = nullptr;
    RTCScene rtcScene = nullptr;
    std::string embreeError;
    std::vector<Geometry> geometries;     // by Embree geometry ID
    bool hasBlend = false;                // some geometry's material is alphaMode BLEND (the blend layer)
    std::vector<FloatTexture> srgbTextures, linearTextures;
    Material defaultMaterial;
    float offsetFloor = 1e-6f;            // smallest ray-origin offset, from the scene's size
    float sceneRadius = 1.f;  // the GPU's RenderSpace radius: the unit of the isolation settings
    // The importance sampling (pipeline/environment.h) of each environment a
    // frame can have (FrameSetup::environment): the scene's, the studio rig's.
    std::vector<std::pair<const Environment*, std::unique_ptr<EnvironmentSampler>>> envSamplers;

    // A frame's environment: its radiance, its sampling, and the turn from world directions.
    struct FrameEnvironment {
        const Environment* env = nullptr;
        const EnvironmentSampler* sampler = nullptr;  // null: the frame has no environment
        glm::mat3 fromWorld{1.f};
    };

    Impl(const Scene& s, const RenderSettings& d, const ReferenceSettings& rs, int w, int h)
        : scene(s), display(d), settings(rs), width(w), height(h) {
        for (const Environment* e : {scene.environment.get(), studioEnvironment().get()})
            if (e) envSamplers.emplace_back(e, std::make_unique<EnvironmentSampler>(*e));
    }

    const EnvironmentSampler* samplerOf(const Environment* e) const {
        for (const auto& [env, sampler] : envSamplers)
            if (env == e) return sampler.get();
        return nullptr;
    }

    ~Impl() {
        if (rtcScene) rtcReleaseScene(rtcScene);
        if (device) rtcReleaseDevice(device);
    }

    void check(const char* what) {
        if (!embreeError.empty() || rtcGetDeviceError(device) != RTC_ERROR_NONE)
            throw RuntimeFailure(std::string("Embree failed while ") + what + ": " +
                                 (embreeError.empty() ? "unknown error" : embreeError));
    }

    void build() {
        device = rtcNewDevice(nullptr);
        if (!device) throw RuntimeFailure("cannot create an Embree device (error " +
                                          std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
        rtcSetDeviceErrorFunction(device, recordEmbreeError, &embreeError);

        srgbTextures.resize(scene.textures.size());
        linearTextures.resize(scene.textures.size());
        for (const auto& m : scene.materials) {
            for (const TextureRef* r : {&m.baseColorTexture, &m.emissiveTexture})
                if (r->valid() && r->texture < int(scene.textures.size()) && srgbTextures[r->texture].texels.empty())
                    srgbTextures[r->texture] = decodeTexture(scene.textures[r->texture], true);
            const TextureRef& n = m.normalTexture;
            if (n.valid() && n.texture < int(scene.textures.size()) && linearTextures[n.texture].texels.empty())
                linearTextures[n.texture] = decodeTexture(scene.textures[n.texture], false);
        }
        auto texture = [](std::vector<FloatTexture>& set, const TextureRef& r) -> const FloatTexture* {
            return r.valid() && r.texture < int(set.size()) && !set[r.texture].texels.empty() ? &set[r.texture] : nullptr;
        };

        offsetFloor = std::max(scene.bounds.radius(), 1e-3f) * 1e-6f;
        const float r = scene.bounds.radius();
        sceneRadius = r > 0.f && std::isfinite(r) ? r : 1.f;
        rtcScene = rtcNewScene(device);
        rtcSetSceneFlags(rtcScene, RTC_SCENE_FLAG_ROBUST);  // watertight: no light through shared edges
        rtcSetSceneBuildQuality(rtcScene, RTC_BUILD_QUALITY_HIGH);
        // Pointers into `geometries` go to Embree, so it must not reallocate.
        geometries.reserve(scene.primitives.size());
        for (std::size_t pi = 0; pi < scene.primitives.size(); ++pi) {
            const Primitive& p = scene.primitives[pi];
            Geometry g;
            g.primitive = &p;
            g.primitiveIndex = int(pi);
            g.material = p.material >= 0 && p.material < int(scene.materials.size()) ? &scene.materials[p.material]
                                                                                     : &defaultMaterial;
            for (std::size_t t = 0; t + 2 < p.indices.size(); t += 3) {
                const std::uint32_t* i = &p.indices[t];
                if (i[0] < p.positions.size() && i[1] < p.positions.size() && i[2] < p.positions.size())
                    g.indices.insert(g.indices.end(), i, i + 3);
            }
            if (g.indices.empty() || p.positions.empty()) continue;
            g.baseColor = texture(srgbTextures, g.material->baseColorTexture);
            g.emissive = texture(srgbTextures, g.material->emissiveTexture);
            g.normalMap = texture(linearTextures, g.material->normalTexture);

            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), p.positions.size()));
            auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
                geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), g.indices.size() / 3));
            check("allocating geometry buffers");
            for (std::size_t v = 0; v < p.positions.size(); ++v)
                for (int c = 0; c < 3; ++c) vertices[v * 3 + c] = p.positions[v][c];
            std::copy(g.indices.begin(), g.indices.end(), indices);
            geometries.push_back(std::move(g));
            rtcSetGeometryUserData(geom, &geometries.back());
            if (geometries.back().material->alphaMode == AlphaMode::Mask) {
                rtcSetGeometryIntersectFilterFunction(geom, alphaMaskFilter);
                rtcSetGeometryOccludedFilterFunction(geom, alphaMaskFilter);
            } else if (geometries.back().material->alphaMode == AlphaMode::Blend) {
                hasBlend = true;
                rtcSetGeometryIntersectFilterFunction(geom, blendIntersectFilter);
                rtcSetGeometryOccludedFilterFunction(geom, blendOccludedFilter);
            }
            rtcCommitGeometry(geom);
            const unsigned id = rtcAttachGeometry(rtcScene, geom);
            rtcReleaseGeometry(geom);
            if (id != geometries.size() - 1) throw RuntimeFailure("Embree numbered geometries out of order");
        }
        rtcCommitScene(rtcScene);
        check("building the scene's BVH");
    }

    // Ray origins leave the surface by a distance that grows with the
    // coordinates' magnitude, so float rounding cannot put them back behind it.
    float offsetAt(const glm::vec3& p) const {
        const float m = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
        return std::max(m * 1e-5f, offsetFloor);
    }

    // Nearest hit along the ray in (tnear, tfar]; returns the Embree geometry ID or -1.
    // BLEND surfaces are hit only `seeBlend` (camera rays).
    int intersect(const glm::vec3& origin, const glm::vec3& dir, float tfar, unsigned& tri, float& u, float& v,
                  float& t, float tnear = 0.f, bool seeBlend = false) const {
        RayContext context;
        rtcInitIntersectContext(&context.embree);
        context.seeBlend = seeBlend;
        RTCIntersectContext& ctx = context.embree;
        RTCRayHit rh{};
        rh.ray.org_x = origin.x, rh.ray.org_y = origin.y, rh.ray.org_z = origin.z;
        rh.ray.dir_x = dir.x, rh.ray.dir_y = dir.y, rh.ray.dir_z = dir.z;
        rh.ray.tnear = tnear;
        rh.ray.tfar = tfar;
        rh.ray.mask = ~0u;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(rtcScene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1;
        tri = rh.hit.primID;
        u = rh.hit.u;
        v = rh.hit.v;
        t = rh.ray.tfar;
        return int(rh.hit.geomID);
    }

    // A camera ray's nearest hit, as the G-buffer draws it: the back faces of
    // single-sided materials are not seen (gpu/scene_gpu.h drawWithMaterials);
    // the ray goes on past them. Bounce and shadow rays see both sides, as the
    // light's passes draw them. BLEND surfaces are seen `seeBlend` (the blend
    // layer's hit), else passed through (the G-buffer's), from `tnear` on.
    int intersectFromCamera(const glm::vec3& origin, const glm::vec3& dir, float tfar, unsigned& tri, float& u,
                            float& v, float& t, bool seeBlend = false, float tnear = 0.f) const {
        for (int crossed = 0;; ++crossed) {
            const int id = intersect(origin, dir, tfar, tri, u, v, t, tnear, seeBlend);
            if (id < 0) return id;
            const Geometry& g = geometries[std::size_t(id)];
            if (g.material->doubleSided) return id;
            const Primitive& p = *g.primitive;
            const std::uint32_t* i = &g.indices[std::size_t(tri) * 3];
            const glm::vec3 a = p.positions[i[0]], b = p.positions[i[1]], c = p.positions[i[2]];
            // Counter-clockwise seen from the front: a front face's winding normal points back along the ray.
            if (glm::dot(glm::cross(b - a, c - a), dir) <= 0.f) return id;
            // A bounded number of back faces, so a pathological stack of them ends the ray.
            if (crossed == 255) return -1;
            tnear = std::nextafter(t, kInf);
        }
    }

    bool occluded(const glm::vec3& origin, const glm::vec3& dir, float tfar) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay ray{};
        ray.org_x = origin.x, ray.org_y = origin.y, ray.org_z = origin.z;
        ray.dir_x = dir.x, ray.dir_y = dir.y, ray.dir_z = dir.z;
        ray.tnear = 0.f;
        ray.tfar = tfar;
        ray.mask = ~0u;
        rtcOccluded1(rtcScene, &ctx, &ray);
        return ray.tfar == -kInf;
    }

    // The surface at a hit as gbuffer.frag.glsl builds it, seen from `viewer`
    // (the camera position for camera rays, as the shader flips by it; the
    // ray origin for bounce rays).
    Surface surfaceAt(int geomId, unsigned tri, float u, float v, const glm::vec3& viewer) const {
        const Geometry& g = geometries[std::size_t(geomId)];
        const Primitive& p = *g.primitive;
        const Material& m = *g.material;
        const std::uint32_t* i = &g.indices[std::size_t(tri) * 3];
        const float w = 1.f - u - v;
        Surface s;
        s.primitive = g.primitiveIndex;
        s.shadowCatcher = m.shadowCatcher;
        const glm::vec3 a = p.positions[i[0]], b = p.positions[i[1]], c = p.positions[i[2]];
        s.position = a * w + b * u + c * v;
        glm::vec3 ng = glm::cross(b - a, c - a);
        const float ngLen = glm::length(ng);
        ng = ngLen > 0.f && std::isfinite(ngLen) ? ng / ngLen : glm::vec3(0.f, 1.f, 0.f);

        glm::vec3 n = ng;
        if (p.normals.size() == p.positions.size()) {
            n = p.normals[i[0]] * w + p.normals[i[1]] * u + p.normals[i[2]] * v;
            n = glm::normalize(n);
            if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z)) n = glm::vec3(0.f, 1.f, 0.f);
        }
        if (g.normalMap && p.tangents.size() == p.positions.size()) {
            const glm::vec4 t4 = p.tangents[i[0]] * w + p.tangents[i[1]] * u + p.tangents[i[2]] * v;
            const glm::vec3 tv(t4);
            if (glm::dot(tv, tv) > 0.f) {
                const glm::vec3 t = glm::normalize(tv - n * glm::dot(n, tv));
                const glm::vec3 bt = glm::cross(n, t) * (t4.w < 0.f ? -1.f : 1.f);
                glm::vec3 mn = glm::vec3(g.normalMap->sample(g.uvAt(m.normalTexture, tri, u, v))) * 2.f - 1.f;
                mn.x *= m.normalTexture.scale;
                mn.y *= m.normalTexture.scale;
                const glm::vec3 mapped = t * mn.x + bt * mn.y + n * mn.z;
                if (glm::dot(mapped, mapped) > 1e-12f && std::isfinite(mapped.x) && std::isfinite(mapped.y) &&
                    std::isfinite(mapped.z))
                    n = glm::normalize(mapped);
            }
        }
        const glm::vec3 toViewer = viewer - s.position;
        if (glm::dot(n, toViewer) < 0.f) n = -n;
        if (glm::dot(ng, toViewer) < 0.f) ng = -ng;
        s.normal = n;
        s.geometricNormal = ng;

        const glm::vec4 base = g.baseColorAt(tri, u, v);
        if (m.unlit) {
            // Its base colour at any exposure, as the GPU's resolve has it.
            s.emission = finiteOrZero(glm::vec3(base) / std::exp2(display.exposureEv));
        } else {
            s.albedo = glm::clamp(glm::vec3(base), 0.f, 1.f);
            glm::vec3 e = m.emissiveFactor;
            if (g.emissive) e *= glm::vec3(g.emissive->sample(g.uvAt(m.emissiveTexture, tri, u, v)));
            s.emission = finiteOrZero(e);
        }
        return s;
    }

    // The media's transmittance along origin + t dir, t in [0, tfar]; 1 without volumes.
    float mediaTransmittance(const glm::vec3& origin, const glm::vec3& dir, float tfar) const {
        return scene.volumes.empty() ? 1.f : transmittance(scene.volumes, origin, dir, 0.f, tfar, kMarchStepVoxels);
    }

    // Irradiance-weighted reflected radiance albedo/pi * sum of E from the
    // lights in [first, last], as direct_light.frag.glsl computes it per
    // light, with a shadow ray in place of the shadow map.
    // `occlusion` false: as if nothing stood between the lights and `s` (a shadow
    // catcher's unshadowed light, pipeline/ground.h); the media still dim it.
    glm::vec3 directLight(const Surface& s, const std::vector<LightParams>& lights, std::size_t first,
                          std::size_t last, std::uint64_t& rays, std::uint32_t* litBy = nullptr,
                          bool occlusion = true) const {
        glm::vec3 e(0.f);
        if (!litBy && s.albedo == glm::vec3(0.f)) return e;  // unlit or black: reflects nothing
        for (std::size_t li = first; li <= last && li < lights.size(); ++li) {
            const LightParams& l = lights[li];
            if (!l.on) continue;
            glm::vec3 toLight;
            float dist;
            float atten = arrival(l, s.position, toLight, dist);
            const float cosTheta = glm::dot(s.normal, toLight);
            if (cosTheta <= 0.f || atten <= 0.f) continue;
            // Leave on the light's side of the geometric surface.
            const float eps = offsetAt(s.position);
            const glm::vec3 side = glm::dot(s.geometricNormal, toLight) >= 0.f ? s.geometricNormal : -s.geometricNormal;
            const glm::vec3 origin = s.position + side * eps;
            const float tfar = std::isinf(dist) ? kInf : dist - 2.f * eps;
            rays += occlusion;
            if (occlusion && tfar > 0.f && occluded(origin, toLight, tfar)) continue;
            if (litBy && li < 32) *litBy |= 1u << li;
            // The media between the surface and the light (their shadow).
            if (!litBy) atten *= mediaTransmittance(origin, toLight, tfar);
            e += l.radiantColor * (cosTheta * atten);
        }
        return finiteOrZero(s.albedo / kPi * e);
    }

    // A cosine-distributed direction about n.
    static glm::vec3 cosineDirection(const glm::vec3& n, Rng& rng) {
        glm::vec3 t, b;
        basisAround(n, t, b);
        const float u1 = rng.uniform(), u2 = rng.uniform();
        const float r = std::sqrt(u1), phi = 2.f * kPi * u2;
        return glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * std::sqrt(std::max(0.f, 1.f - u1)));
    }

    // The radiance the environment sends along world direction -toEnv, seen
    // unoccluded from `origin` in direction toEnv (through the media), or 0.
    glm::vec3 environmentArriving(const glm::vec3& origin, const glm::vec3& toEnv, const FrameEnvironment& e,
                                  std::uint64_t& rays, bool occlusion = true) const {
        rays += occlusion;
        if (occlusion && occluded(origin, toEnv, kInf)) return glm::vec3(0.f);
        return e.env->radiance(e.fromWorld * toEnv) * mediaTransmittance(origin, toEnv, kInf);
    }

    // The environment's light reflected at `s` (Lambertian): one direction drawn
    // from the environment's density and one from the cosine lobe, each with a
    // shadow ray, combined by the balance heuristic (multiple importance
    // sampling: unbiased, and good both for a small sun and a broad sky).
    // `occlusion` false: unshadowed, as directLight's.
    glm::vec3 environmentLight(const Surface& s, const FrameEnvironment& e, Rng& rng, std::uint64_t& rays,
                               bool occlusion = true) const {
        if (!e.sampler || s.albedo == glm::vec3(0.f)) return glm::vec3(0.f);
        const glm::mat3 worldFromEnv = glm::transpose(e.fromWorld);
        const float eps = offsetAt(s.position);
        const auto originToward = [&](const glm::vec3& d) {
            return s.position + (glm::dot(s.geometricNormal, d) >= 0.f ? s.geometricNormal : -s.geometricNormal) * eps;
        };
        glm::vec3 sum(0.f);
        {  // from the environment's density
            float pdfLight = 0.f;
            const float u1 = rng.uniform(), u2 = rng.uniform();
            const glm::vec3 d = glm::normalize(worldFromEnv * e.sampler->sample(u1, u2, pdfLight));
            const float c = glm::dot(s.normal, d);
            if (c > 0.f && pdfLight > 0.f) {
                const float pdfCos = c / kPi;
                sum += environmentArriving(originToward(d), d, e, rays, occlusion) * (c / (pdfLight + pdfCos));
            }
        }
        {  // from the cosine lobe
            const glm::vec3 d = cosineDirection(s.normal, rng);
            const float c = glm::dot(s.normal, d);
            if (c > 0.f) {
                const float pdfCos = c / kPi, pdfLight = e.sampler->pdf(e.fromWorld * d);
                sum += environmentArriving(originToward(d), d, e, rays, occlusion) * (c / (pdfLight + pdfCos));
            }
        }
        return finiteOrZero(s.albedo / kPi * sum);
    }

    // One path's estimate of the light reaching the eye from `x` after
    // settings.bounces diffuse bounces (cosine-sampled, so each bounce
    // weighs by the albedo only).
    // `env`: the environment bounces too (null: it does not).
    glm::vec3 indirect(const Surface& x, const std::vector<LightParams>& lights, std::size_t firstBounced,
                       std::size_t lastBounced, const FrameEnvironment* env, Rng& rng, std::uint64_t& rays) const {
        glm::vec3 sum(0.f);
        glm::vec3 throughput = x.albedo;
        Surface cur = x;
        for (int bounce = 0; bounce < settings.bounces; ++bounce) {
            if (throughput.x <= 0.f && throughput.y <= 0.f && throughput.z <= 0.f) break;
            const glm::vec3 dir = cosineDirection(cur.normal, rng);
            // A shading normal can tilt the lobe below the real surface; those
            // directions carry nothing rather than passing through it.
            if (glm::dot(dir, cur.geometricNormal) <= 0.f) break;
            const glm::vec3 origin = cur.position + cur.geometricNormal * offsetAt(cur.position);
            unsigned tri;
            float u, v, dist;
            ++rays;
            const int id = intersect(origin, dir, kInf, tri, u, v, dist);
            if (id < 0) break;
            if (bounce == 0) {  // ReferenceSettings' isolation of the first bounce
                const float rel = dist / sceneRadius;
                if (!(rel >= settings.bounceMin && rel < settings.bounceMax)) break;
                if (settings.indirectClamp > 0.f)
                    throughput *= std::min(1.f, rel * rel / (settings.indirectClamp * settings.indirectClamp));
            }
            const Surface y = surfaceAt(id, tri, u, v, origin);
            throughput *= mediaTransmittance(origin, dir, dist);  // absorbed and out-scattered on the way
            sum += throughput * directLight(y, lights, firstBounced, lastBounced, rays);
            if (env) sum += throughput * environmentLight(y, *env, rng, rays);
            throughput *= y.albedo;
            cur = y;
        }
        return sum;
    }

    // Single scattering along the camera ray origin + t dir, t in [0, tEnd]:
    // the integral of T(0,t) * sum over volumes of sigmaS d(x) * sum over
    // lights of HG phase * light * shadow ray * T(x, light). Estimated with
    // stratified jittered points over the span the volumes cover (strata of at
    // most half the finest voxel, at least kMinStrata), T(0,t) carried from
    // stratum to stratum. Every light scatters, not only the bounced ones.
    // The environment scatters too: one direction from its density per stratum.
    glm::vec3 inScattered(const std::vector<LightParams>& lights, const FrameEnvironment& env, const glm::vec3& origin,
                          const glm::vec3& dir, float tEnd, Rng& rng, std::uint64_t& rays) const {
        float a = kInf, b = -kInf, voxel = kInf;
        for (const Volume& v : scene.volumes) {
            float t0, t1;
            if (v.sigmaS <= 0.f || !clipToVolume(v, origin, dir, 0.f, tEnd, t0, t1)) continue;
            a = std::min(a, t0);
            b = std::max(b, t1);
            voxel = std::min(voxel, v.voxelSizeWorld());
        }
        if (!(a < b)) return glm::vec3(0.f);
        const int strata = std::clamp(int(std::ceil((b - a) / (kMarchStepVoxels * voxel))), kMinStrata, kMaxStrata);
        const float dt = (b - a) / float(strata);
        glm::dvec3 sum(0.0);
        float tPrev = 0.f, viewT = 1.f;  // T(0, tPrev)
        for (int k = 0; k < strata; ++k) {
            const float t = a + (float(k) + rng.uniform()) * dt;
            viewT *= mediaTransmittance(origin + dir * tPrev, dir, t - tPrev);
            tPrev = t;
            if (viewT <= 0.f) break;
            const glm::vec3 x = origin + dir * t;
            for (const LightParams& l : lights) {
                if (!l.on) continue;
                glm::vec3 toLight;
                float dist;
                const float atten = arrival(l, x, toLight, dist);
                if (atten <= 0.f) continue;
                float scatter = 0.f;  // sum over volumes of sigmaS d(x) p(cos)
                for (const Volume& v : scene.volumes)
                    if (v.sigmaS > 0.f) scatter += v.sigmaS * densityAt(v, x) * hgPhase(glm::dot(toLight, dir), v.g);
                if (scatter <= 0.f) continue;
                const float eps = offsetAt(x);
                const float tfar = std::isinf(dist) ? kInf : dist - eps;
                ++rays;
                if (tfar > 0.f && occluded(x, toLight, tfar)) continue;
                const float lightT = mediaTransmittance(x, toLight, tfar);
                sum += glm::dvec3(l.radiantColor * (atten * scatter * lightT * viewT * dt));
            }
            if (env.sampler) {
                float pdf = 0.f;
                const float u1 = rng.uniform(), u2 = rng.uniform();
                const glm::vec3 toEnv = glm::normalize(glm::transpose(env.fromWorld) * env.sampler->sample(u1, u2, pdf));
                float scatter = 0.f;
                for (const Volume& v : scene.volumes)
                    if (v.sigmaS > 0.f) scatter += v.sigmaS * densityAt(v, x) * hgPhase(glm::dot(toEnv, dir), v.g);
                if (scatter > 0.f && pdf > 0.f)
                    sum += glm::dvec3(environmentArriving(x, toEnv, env, rays) * (scatter / pdf * viewT * dt));
            }
        }
        return finiteOrZero(glm::vec3(sum));
    }

    // Camera ray through normalized device coordinates (x right, y up):
    // from the near plane to the far plane, so the visible surface is the
    // rasteriser's, near and far clipping included.
    void cameraRay(const glm::dmat4& worldFromClip, double ndcX, double ndcY, glm::vec3& origin, glm::vec3& dir,
                   float& tfar) const {
        const glm::dvec4 a = worldFromClip * glm::dvec4(ndcX, ndcY, -1.0, 1.0);
        const glm::dvec4 b = worldFromClip * glm::dvec4(ndcX, ndcY, 1.0, 1.0);
        const glm::dvec3 p0 = glm::dvec3(a) / a.w, p1 = glm::dvec3(b) / b.w;
        const glm::dvec3 d = p1 - p0;
        const double len = glm::length(d);
        origin = glm::vec3(p0);
        dir = glm::vec3(d / len);
        tfar = float(len);
    }

    struct FrameContext {
        std::vector<LightParams> lights;
        std::size_t firstBounced = 0, lastBounced = 0;  // lights the bounces carry (inclusive)
        FrameEnvironment env;
        bool environmentBounces = false;  // the environment's light is carried by the bounces
        glm::dmat4 worldFromClip{1.0};
        glm::vec3 cameraPos{0.f};
    };

    FrameContext frameContext(const FrameSetup& frame) const {
        FrameContext fc;
        // The environment's directional lights are the GPU's approximation: here
        // the environment itself is integrated (kept in the list, off, so light i stays light i).
        for (const auto& l : frame.lights) {
            fc.lights.push_back(lightParams(l));
            if (l.environment) fc.lights.back().on = false;
        }
        fc.env = {frame.environment.get(), samplerOf(frame.environment.get()), frame.environmentFromWorld};
        if (frame.environment && !fc.env.sampler)
            throw RuntimeFailure("the reference has no sampling for the frame's environment (" + frame.environment->source + ")");
        fc.environmentBounces = fc.env.sampler && settings.indirectFromAllLights;
        fc.lastBounced = fc.lights.empty() ? 0 : fc.lights.size() - 1;
        if (!settings.indirectFromAllLights) {
            // The GPU's VPLs come from the first light with intensity > 0 only.
            fc.firstBounced = fc.lights.size();
            for (std::size_t i = 0; i < fc.lights.size(); ++i)
                if (fc.lights[i].on) {
                    fc.firstBounced = fc.lastBounced = i;
                    break;
                }
        }
        fc.worldFromClip = glm::inverse(glm::dmat4(frame.camera.clipFromView) * glm::dmat4(frame.camera.viewFromWorld));
        fc.cameraPos = frame.camera.position;
        return fc;
    }

    // The pixel's radiance and, in w, its coverage (1 on a surface, 0 on the
    // background, a volume's or the blend layer's share between).
    glm::vec4 pixelRadiance(const FrameContext& fc, int px, int py, Rng& rng, std::uint64_t& rays) const {
        const int spp = settings.samplesPerPixel;
        auto ndc = [&](float sx, float sy) {
            return glm::dvec2((double(px) + sx) / width * 2.0 - 1.0, 1.0 - (double(py) + sy) / height * 2.0);
        };
        glm::dvec4 sum(0.0);
        const glm::vec3 background = display.transparentBackground ? glm::vec3(0.f) : display.background;
        const bool environmentBehind = display.environmentBackground && scene.environment;
        // A surface's emission, direct light and (bounces > 0) indirect light toward the camera.
        // Without jitter the visible surface is the same for every sample:
        // trace it once, then average spp indirect paths (and spp estimates of
        // the environment's direct light).
        const int paths = settings.jitter ? 1 : spp;
        // The environment's direct light at `s` (unshadowed: `occlusion` false).
        auto environmentMean = [&](const Surface& s, bool occlusion) {
            if (!fc.env.sampler || s.albedo == glm::vec3(0.f)) return glm::vec3(0.f);
            glm::dvec3 env(0.0);
            for (int k = 0; k < paths; ++k) env += glm::dvec3(environmentLight(s, fc.env, rng, rays, occlusion));
            return glm::vec3(env / double(paths));
        };
        auto shade = [&](const Surface& s) {
            glm::vec3 radiance = s.emission + directLight(s, fc.lights, 0, fc.lights.size() - 1, rays);
            radiance += environmentMean(s, true);
            if (settings.bounces > 0 && (s.albedo.x > 0.f || s.albedo.y > 0.f || s.albedo.z > 0.f)) {
                const FrameEnvironment* envBounce = fc.environmentBounces ? &fc.env : nullptr;
                glm::dvec3 ind(0.0);
                for (int k = 0; k < paths; ++k)
                    ind += glm::dvec3(indirect(s, fc.lights, fc.firstBounced, fc.lastBounced, envBounce, rng, rays));
                radiance += glm::vec3(ind / double(paths));
            }
            return radiance;
        };
        // A shadow catcher's direct light with nothing in its way (its media kept), as the GPU's direct pass sums it.
        auto unshadowed = [&](const Surface& s) {
            return directLight(s, fc.lights, 0, fc.lights.size() - 1, rays, nullptr, false) + environmentMean(s, false);
        };
        auto visible = [&](glm::dvec2 c, glm::vec3& radiance, float& alpha) {
            glm::vec3 origin, dir;
            float tfar;
            cameraRay(fc.worldFromClip, c.x, c.y, origin, dir, tfar);
            unsigned tri;
            float u, v, t;
            ++rays;
            const int id = intersectFromCamera(origin, dir, tfar, tri, u, v, t);
            // The media in front: what they scatter toward the camera, and how
            // much of what lies behind them (surface or background) gets through.
            glm::vec3 scattered(0.f);
            float viewT = 1.f;
            if (!scene.volumes.empty()) {
                const float tEnd = id < 0 ? tfar : t;
                // Without jitter the ray is the same for every sample: average spp estimates.
                const int estimates = settings.jitter ? 1 : spp;
                for (int k = 0; k < estimates; ++k)
                    scattered += inScattered(fc.lights, fc.env, origin, dir, tEnd, rng, rays);
                scattered /= float(estimates);
                viewT = mediaTransmittance(origin, dir, tEnd);
            }
            const glm::vec3 behind = environmentBehind ? scene.environment->radiance(fc.env.fromWorld * dir) : background;
            glm::vec3 shown = behind;
            float cover = 0.f;  // of what lies behind: 1 on a surface, a shadow catcher's alpha
            if (id >= 0) {
                const Surface s = surfaceAt(id, tri, u, v, fc.cameraPos);
                if (s.shadowCatcher) {
                    const CatcherPixel c = shadowCatcherPixel(shade(s), float(luminance(unshadowed(s))));
                    shown = c.colour + (1.f - c.alpha) * behind;
                    cover = c.alpha;
                } else {
                    shown = shade(s);
                    cover = 1.f;
                }
            }
            radiance = shown * viewT + scattered;
            alpha = 1.f - (1.f - cover) * viewT;  // a medium in front covers the background by what it hides
            if (!hasBlend) return;
            // The blend layer: the nearest BLEND surface in front of that, over it by its coverage.
            unsigned btri;
            float bu, bv, bt;
            ++rays;
            const int bid = intersectFromCamera(origin, dir, id < 0 ? tfar : t, btri, bu, bv, bt, true);
            if (bid < 0 || geometries[std::size_t(bid)].material->alphaMode != AlphaMode::Blend) return;
            const float coverage = std::clamp(geometries[std::size_t(bid)].baseColorAt(btri, bu, bv).w, 0.f, 1.f);
            radiance += (shade(surfaceAt(bid, btri, bu, bv, fc.cameraPos)) - radiance) * coverage;
            alpha += (1.f - alpha) * coverage;
        };
        if (!settings.jitter) {
            glm::vec3 r;
            float a;
            visible(ndc(0.5f, 0.5f), r, a);
            return glm::vec4(finiteOrZero(r), a);
        }
        for (int k = 0; k < spp; ++k) {
            const float sx = rng.uniform(), sy = rng.uniform();
            glm::vec3 r;
            float a;
            visible(ndc(sx, sy), r, a);
            sum += glm::dvec4(glm::dvec3(finiteOrZero(r)), a);
        }
        return glm::vec4(sum / double(spp));
    }

    template <class RowFn>
    int forEachRow(RowFn&& fn) const {
        tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, height, 1), [&](const tbb::blocked_range<int>& rows) {
                for (int y = rows.begin(); y < rows.end(); ++y) fn(y);
            });
        });
        return arena.max_concurrency();
    }
};

// A frame whose meshes moved (pipeline/motion.h, the GPU's pose): the scene posed
// for it, a renderer of that scene with its own BVH, and the frame at rest there.
struct ReferenceRenderer::Posed {
    Scene scene;
    ReferenceRenderer renderer;
    FrameSetup still;
    Posed(const Impl& m, const FrameSetup& frame)
        : scene(posedScene(m.scene, frame.pose)), renderer(scene, m.display, m.settings, m.width, m.height),
          still(frame) {
        still.pose = GeometryPose{};
    }
};

ReferenceRenderer::ReferenceRenderer(const Scene& scene, const RenderSettings& display,
                                     const ReferenceSettings& settings, int width, int height)
    : impl_(std::make_unique<Impl>(scene, display, settings, width, height)) {
    if (settings.samplesPerPixel < 1)
        throw InputError(SourceLoc{"--spp"}, "samples per pixel must be >= 1, got " + std::to_string(settings.samplesPerPixel));
    if (settings.bounces < 0)
        throw InputError(SourceLoc{"--bounces"}, "bounces must be >= 0, got " + std::to_string(settings.bounces));
    if (!(settings.bounceMin >= 0.f && settings.bounceMax > settings.bounceMin))
        throw InputError(SourceLoc{"--bounce-range"}, "expected 0 <= MIN < MAX, got " + std::to_string(settings.bounceMin) +
                                                          ":" + std::to_string(settings.bounceMax));
    if (!(settings.indirectClamp >= 0.f && std::isfinite(settings.indirectClamp)))
        throw InputError(SourceLoc{"--indirect-clamp"}, "expected a finite value >= 0");
    if (width < 1 || height < 1) throw InputError(SourceLoc{"--resolution"}, "image size must be at least 1x1");
    impl_->build();
}

ReferenceRenderer::~ReferenceRenderer() = default;

ReferenceImage ReferenceRenderer::render(const FrameSetup& frame) const {
    if (!frame.pose.empty()) {
        const Posed posed(*impl_, frame);
        return posed.renderer.render(posed.still);
    }
    const Impl& m = *impl_;
    const auto t0 = std::chrono::steady_clock::now();
    const Impl::FrameContext fc = m.frameContext(frame);
    ReferenceImage out;
    out.width = m.width;
    out.height = m.height;
    out.linearRgb.assign(std::size_t(m.width) * m.height * 3, 0.f);
    out.alpha.assign(m.display.transparentBackground ? std::size_t(m.width) * m.height : 0, 0.f);
    std::vector<std::uint64_t> rowRays(std::size_t(m.height), 0);
    out.threads = m.forEachRow([&](int y) {
        std::uint64_t rays = 0;
        for (int x = 0; x < m.width; ++x) {
            const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(m.width) + std::uint64_t(x);
            Rng rng(m.settings.seed, frame.frame, pixel);
            const glm::vec4 r = m.pixelRadiance(fc, x, y, rng, rays);
            for (int c = 0; c < 3; ++c) out.linearRgb[pixel * 3 + c] = r[c];
            if (!out.alpha.empty()) out.alpha[pixel] = r.w;
        }
        rowRays[std::size_t(y)] = rays;
    });
    for (auto r : rowRays) out.rays += r;
    out.displayRgba8 = displayRgba8(out.linearRgb, m.display.exposureEv, m.display.toneMap, out.alpha);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

std::vector<PixelProbe> ReferenceRenderer::probe(const FrameSetup& frame) const {
    if (!frame.pose.empty()) {
        const Posed posed(*impl_, frame);
        return posed.renderer.probe(posed.still);
    }
    const Impl& m = *impl_;
    const Impl::FrameContext fc = m.frameContext(frame);
    std::vector<PixelProbe> out(std::size_t(m.width) * m.height);
    m.forEachRow([&](int y) {
        std::uint64_t rays = 0;
        for (int x = 0; x < m.width; ++x) {
            glm::vec3 origin, dir;
            float tfar;
            m.cameraRay(fc.worldFromClip, (x + 0.5) / m.width * 2.0 - 1.0, 1.0 - (y + 0.5) / m.height * 2.0, origin,
                        dir, tfar);
            unsigned tri;
            float u, v, t;
            const int id = m.intersectFromCamera(origin, dir, tfar, tri, u, v, t);
            if (id < 0) continue;
            const Surface s = m.surfaceAt(id, tri, u, v, fc.cameraPos);
            PixelProbe& p = out[std::size_t(y) * m.width + x];
            p.primitive = s.primitive;
            p.position = s.position;
            p.normal = s.normal;
            Surface white = s;
            white.albedo = glm::vec3(1.f);  // visibility even on black or unlit surfaces
            m.directLight(white, fc.lights, 0, fc.lights.size() - 1, rays, &p.litBy);
        }
    });
    return out;
}

std::string ReferenceRenderer::embreeVersion() {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) return "Embree (no device)";
    const ssize_t v = rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_VERSION);
    rtcReleaseDevice(d);
    return "Embree " + std::to_string(v / 10000) + "." + std::to_string((v / 100) % 100) + "." + std::to_string(v % 100);
}

}  // namespace vpl::ref
