#pragma once
// The CPU ground truth: a path tracer on Embree 3 and TBB that computes the
// light transport the GPU renderer approximates, from the same scene model and
// the same resolved frame (pipeline/frame.h): the camera, Lambertian materials
// (baseColorFactor x sRGB-decoded baseColorTexture with its uv set and
// KHR_texture_transform x COLOR_0, alpha-mask cut-off, normal maps, unlit, emission),
// the punctual lights in glTF units with the shaders' range window and spot
// falloff, the background, and the resolve pass's exposure, tone map and sRGB
// encoding (pipeline/display.h). docs/reference.md lists what it computes and
// where it differs from the GPU on purpose.
//
// Transport: emission seen directly (never bounced, as on the GPU), direct
// light from every punctual light with exact visibility (shadow rays), and
// `bounces` diffuse bounces (cosine-sampled; at each bounce hit the direct
// light reflected there). The scene's environment (pipeline/environment.h) is
// integrated itself, not the GPU's directional lights for it (FrameLight::
// environment, skipped): at the visible surface and at every bounce hit, one
// direction from its importance sampling and one from the cosine lobe per
// estimate, each with a shadow ray, combined by the balance heuristic; camera
// rays that escape see it with render.background: environment; media scatter
// it. Deterministic for a seed whatever the thread count:
// every pixel draws from its own random stream.
//
// Media (Scene::volumes, pipeline/volume.h): camera rays gather single
// scattering of every punctual light (stratified jittered points along the
// ray, each with a shadow ray for geometry and the marched transmittance to
// the light, HG phase), and what they see behind (surface, background) is
// attenuated by the transmittance to it; shadow rays and bounce rays are
// attenuated by the media too. Bounce rays gather no in-scattering (single
// scattering from the camera only), and light scattered twice is not traced.
// Transmittance is ray-marched (rule 5 of pipeline/volume.h, half-voxel
// steps), deterministic, exact for constant grids.
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/scene.h"

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace vpl::ref {

struct ReferenceSettings {
    int samplesPerPixel = 64;  // indirect paths per pixel (and primary rays with jitter), >= 1
    int bounces = 1;           // diffuse bounces after the visible surface; 0 = direct light only
    // Primary rays: false = one ray through each pixel centre (the rasteriser's
    // visible surface, so differences measure lighting, not edge aliasing);
    // true = samplesPerPixel rays jittered uniformly within the pixel (box filter).
    bool jitter = false;
    // Which lights the bounces carry: all of them (the truth), or only the
    // first light with intensity > 0, as the GPU's VPLs do.
    bool indirectFromAllLights = true;
    // Isolation of where indirect light comes from (docs/accuracy.md), in
    // units of the scene's bounding radius, the GPU's unit for indirect_clamp:
    // the first bounce's segment x -> y counts only when its length over the
    // radius lies in [bounceMin, bounceMax); with indirectClamp > 0 it is
    // weighed by min(1, d^2 / c^2), c = indirectClamp * radius, which is the
    // GPU's clamp of a VPL's 1/d^2 to 1/max(d^2, c^2). The defaults change nothing.
    float bounceMin = 0.f, bounceMax = std::numeric_limits<float>::infinity();
    float indirectClamp = 0.f;
    int threads = 0;           // 0 = TBB's default (all cores)
    std::uint64_t seed = 0;
};

struct ReferenceImage {
    int width = 0, height = 0;
    std::vector<float> linearRgb;             // scene-linear radiance, top row first
    std::vector<std::uint8_t> displayRgba8;   // tone-mapped sRGB, top row first (alpha straight)
    // background: transparent: each pixel's coverage (the share of its paths that
    // meet a surface; linearRgb is premultiplied by it), as the GPU's; else empty.
    std::vector<float> alpha;
    std::uint64_t rays = 0;                   // primary + shadow + bounce rays traced
    double seconds = 0;                       // wall time of render()
    int threads = 0;                          // worker threads it could use
};

// What the pixel-centre ray of a pixel sees; lets tests relate pixels to the
// scene and mask shadow edges.
struct PixelProbe {
    int primitive = -1;       // index into Scene::primitives; -1 = background
    glm::vec3 position{0.f};  // world position of the visible surface
    glm::vec3 normal{0.f};    // its shading normal, facing the camera
    std::uint32_t litBy = 0;  // bit i: light i (i < 32) reaches it (unoccluded, cos > 0, attenuation > 0)
};

class ReferenceRenderer {
public:
    // Builds the Embree scene. `display` gives exposure, tone map and
    // background. Throws RuntimeFailure when Embree cannot start or build,
    // InputError for settings out of range (samples < 1, bounces < 0, size < 1).
    ReferenceRenderer(const Scene& scene, const RenderSettings& display, const ReferenceSettings& settings,
                      int width, int height);
    ~ReferenceRenderer();
    ReferenceRenderer(const ReferenceRenderer&) = delete;
    ReferenceRenderer& operator=(const ReferenceRenderer&) = delete;

    // A frame whose meshes moved (FrameSetup::motion) is traced on the scene posed
    // for it (pipeline/motion.h posedScene), its BVH built for that frame.
    ReferenceImage render(const FrameSetup& frame) const;
    std::vector<PixelProbe> probe(const FrameSetup& frame) const;

    // "Embree 3.13.5" (the library actually loaded).
    static std::string embreeVersion();

    struct Impl;

private:
    struct Posed;
    std::unique_ptr<Impl> impl_;
};

}  // namespace vpl::ref
