#pragma once
// The deferred renderer: shadow maps, G-buffer, direct light, resolve with
// exposure and tone mapping, read-back. Needs a current GlContext.
#include "pipeline/config.h"
#include "pipeline/frame.h"
#include "pipeline/scene.h"
#include "pipeline/stats.h"

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace vpl::gpu {

struct RenderedFrame {
    int width = 0, height = 0;
    std::vector<float> linearRgb;             // scene-linear radiance, top row first
    std::vector<std::uint8_t> displayRgba8;   // tone-mapped sRGB, top row first (alpha straight)
    // render.background: transparent: each pixel's coverage, top row first
    // (linearRgb is premultiplied by it); empty otherwise (opaque).
    std::vector<float> alpha;
    std::vector<std::pair<std::string, double>> passMs;  // GPU time per pass
    double frameMs = 0;                        // wall time, submission to read-back
    PoolCounters pool;  // what the VPL stages did (zero in direct mode)
    // VPL shadow maps drawn: pool.shadowMaps (what the pool's rules add), and
    // after advance() the maps of the VPLs it added (not in the statistics).
    int vplShadowMapsDrawn = 0;
    // Passes that did work this frame, and passes whose result was kept from
    // the frame before (pipeline/effect_plan.h), in pass order (passNames()).
    // A pass may be in both: shadow when some lights' maps were drawn and others kept.
    std::vector<std::string> passesRun, passesReused;
};

class Renderer {
public:
    // Uploads the scene. Throws RuntimeFailure on GL errors (shader compile,
    // incomplete framebuffer, out of memory).
    Renderer(const Scene& scene, const RenderSettings& settings, int width, int height);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    RenderedFrame render(const FrameSetup& frame);

    // The frame render() just drew (`frame`, the same setup) shown at exposure
    // `exposureEv`, without drawing it again: only the resolve runs (exposure
    // enters nothing else), and the exposure holds for the frames after. The
    // images are those a renderer made with that exposure would have drawn;
    // the statistics are the caller's to keep from render(). `exposure_ev:
    // auto` meters a run's first frame this way. Throws std::logic_error when
    // the targets do not hold `frame` (another frame, or advance() since).
    RenderedFrame reexpose(const FrameSetup& frame, float exposureEv);

    // Pooled mode: steps what the renderer carries from frame to frame (the VPL
    // pool) as render(frame) would, drawing only the RSMs of the lights that are
    // on (each kept while it holds still) and no image: no shadow map, G-buffer,
    // gather or read-back. The next render() draws the shadow maps of the VPLs
    // added meanwhile, so its image and every later one are the bytes render()
    // gives after rendering each frame (a scene's geometry holds still). Returns
    // the statistics render(frame) reports, timings and passes aside (frameMs:
    // the step's wall time). Resuming, stepping over skipped frames and chunks
    // (docs/farm.md) use it. Throws std::logic_error in other modes, which carry nothing.
    RenderedFrame advance(const FrameSetup& frame);

    // World position (xyz) and coverage (w: 1 where geometry) of every pixel of
    // the last rendered frame, top row first: lets tests relate pixels to the scene.
    std::vector<float> readWorldPositions() const;
    // 1 where the last rendered frame shows an unlit material (KHR_materials_unlit), else 0, top row first.
    std::vector<std::uint8_t> readUnlitPixels() const;

    // vplpool-bench only: gather with the floor kernel (vpl_gather_floor.frag.glsl,
    // per pixel, no visibility) instead of the real one, to measure what the
    // real gather costs above it. No-op in direct mode.
    void useGatherFloorForBench();

    // vplpool-bench and tests only: with false, every VPL shadow-map face draws
    // every caster instead of the clusters it may show (SceneGpu::drawShadowCasters),
    // to measure what culling saves and to check that the image is the same.
    void setCasterCulling(bool on);

    // Pass names in the order RenderedFrame::passMs reports them.
    static std::vector<std::string> passNames();

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace vpl::gpu
