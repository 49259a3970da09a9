// Frame orchestration: pass order and timing, resolve, read-back, statistics.
// The passes themselves live in render_resources.cpp, direct_passes.cpp and
// indirect_passes.cpp (see renderer_impl.h).
#include "gpu/renderer_impl.h"

#include "pipeline/error.h"
#include "pipeline/motion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace vpl::gpu {

using Impl = Renderer::Impl;

void Impl::begin(Pass p) {
    passUsed[p] = true;
    openPass = p;
    glQueryCounter(queries[2 * p].get(), GL_TIMESTAMP);
}

void Impl::end() { glQueryCounter(queries[2 * openPass + 1].get(), GL_TIMESTAMP); }

// Past the volume's (8, 9) and the environment's (10) units.
constexpr int kResolveAlbedoUnit = 11;

// Emission, background, exposure, tone mapping.
void Impl::resolve(const FrameSetup& frame) {
    PassState state;
    state.framebuffer = resolveFbo.get();
    state.viewport = {0, 0, width, height};
    state.program = resolveProgram.id();
    state.vertexArray = emptyVao.get();
    applyPassState(state);
    resolveProgram.set("uReflected", 0);
    resolveProgram.set("uGPosition", 1);
    resolveProgram.set("uGEmission", 2);
    resolveProgram.set("uGAlbedo", kResolveAlbedoUnit);
    resolveProgram.set("uBackground", settings.transparentBackground ? glm::vec3(0.f) : settings.background);
    resolveProgram.set("uTransparent", settings.transparentBackground ? 1 : 0);
    resolveProgram.set("uExposure", std::exp2(settings.exposureEv));
    // TONE_MAP_* take their values from ToneMap (host_device_shared.h).
    resolveProgram.set("uToneMap", int(settings.toneMap));
    glBindTextureUnit(0, reflected.get());
    glBindTextureUnit(1, gbuffer.position.get());
    glBindTextureUnit(2, gbuffer.emission.get());
    glBindTextureUnit(kResolveAlbedoUnit, gbuffer.albedo.get());
    resolveProgram.set("uBlendOn", blendLayer ? 1 : 0);
    if (blendLayer) {
        resolveProgram.set("uBlendPosition", 3);
        resolveProgram.set("uBlendNormal", 4);
        resolveProgram.set("uBlendReflected", 5);
        resolveProgram.set("uBlendEmission", 6);
        glBindTextureUnit(3, blendLayer->position.get());
        glBindTextureUnit(4, blendLayer->normal.get());
        glBindTextureUnit(5, blendReflected.get());
        glBindTextureUnit(6, blendLayer->emission.get());
    }
    setResolveVolumeUniforms(frame);
    setResolveEnvironmentUniforms(frame);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

void Impl::readBack(RenderedFrame& out) {
    out.width = width;
    out.height = height;
    std::vector<float> rgba(size_t(width) * height * 4);
    std::vector<std::uint8_t> display(size_t(width) * height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glNamedFramebufferReadBuffer(resolveFbo.get(), GL_COLOR_ATTACHMENT0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo.get());
    glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, rgba.data());
    glNamedFramebufferReadBuffer(resolveFbo.get(), GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, display.data());
    checkGlError("rendering a frame");

    // GL's rows run bottom-up; files run top-down.
    out.linearRgb.resize(size_t(width) * height * 3);
    out.displayRgba8.resize(display.size());
    out.alpha.assign(settings.transparentBackground ? size_t(width) * height : 0, 0.f);
    for (int y = 0; y < height; ++y) {
        const int src = height - 1 - y;
        for (int x = 0; x < width; ++x) {
            for (int c = 0; c < 3; ++c)
                out.linearRgb[(size_t(y) * width + x) * 3 + c] = rgba[(size_t(src) * width + x) * 4 + c];
            if (!out.alpha.empty()) out.alpha[size_t(y) * width + x] = rgba[(size_t(src) * width + x) * 4 + 3];
        }
        std::copy_n(&display[size_t(src) * width * 4], size_t(width) * 4, &out.displayRgba8[size_t(y) * width * 4]);
    }
}

FrameReuse Impl::beginFrame(const FrameSetup& worldFrame) {
    passUsed.fill(false);
    passRan.fill(false);
    passReused.fill(false);
    // What this frame may keep from the last (pipeline/effect_plan.h); exact by construction.
    // Compared in world space, as the plan compares them (render space is a fixed offset from it).
    FrameReuse reuse = frameReuse(settings.mode, settings.reuse && hasLastFrame ? &lastFrame : nullptr, worldFrame);
    // After advance() the targets hold an older frame's image, or none.
    if (!targetsCurrent) reuse.frame = reuse.gbuffer = false;
    // A frame that throws part way leaves its targets half written: the next keeps nothing.
    hasLastFrame = targetsCurrent = false;
    return reuse;
}

RenderedFrame Impl::render(const FrameSetup& worldFrame) {
    const auto t0 = std::chrono::steady_clock::now();
    const FrameSetup frame = space.toRenderSpace(worldFrame);
    sceneGpu.setPose(frame.pose);
    const bool indirectMode = settings.mode != RenderMode::Direct;
    const FrameReuse reuse = beginFrame(worldFrame);
    // The resolve targets still hold the last frame: nothing since its resolve wrote them.
    auto keepWhole = [&] {
        for (int p : {kPassGBuffer, kPassDirect, kPassResolve}) passReused[p] = true;
        passReused[kPassShadow] = lightShadows.anyValid();
        if (indirectMode && vplCountThisFrame() > 0) {
            passReused[kPassRsm] = passReused[kPassIndirect] = true;
            if (settings.mode != RenderMode::Rsm) passReused[kPassVplShadow] = true;
        }
    };

    IndirectStats indirect;
    if (reuse.frame) {
        keepWhole();
        indirect = bounce ? bounce->lastIndirect : IndirectStats{};
        indirect.pool.shadowMaps = indirect.shadowMapsDrawn = 0;
        indirect.validationMs = 0;
    } else {
        // Shadow maps for every light that casts onto the scene.
        begin(kPassShadow);
        lightShadows.render(frame, space, sceneGpu, settings.shadowMapSize, settings.reuse);
        end();
        passRan[kPassShadow] = lightShadows.drawn() > 0;
        passReused[kPassShadow] = lightShadows.kept() > 0;

        if (indirectMode) {
            indirect = renderIndirectSources(frame, reuse, true);
            passRan[kPassRsm] = passUsed[kPassRsm];
            passReused[kPassRsm] = indirect.rsmKept;
            // pooled opens the VPL shadow pass whenever its pool steps (a light is on).
            passRan[kPassValidation] = settings.mode == RenderMode::Pooled && passUsed[kPassVplShadow];
            passRan[kPassVplShadow] = indirect.shadowMapsDrawn > 0;
            passReused[kPassVplShadow] = settings.mode == RenderMode::AllSm && indirect.vplsKept;
        }
        // pooled: camera and lights still, and the pool step left its VPLs as they were.
        const bool still = reuse.gbuffer && reuse.lightsSame;
        if (still && settings.mode == RenderMode::Pooled && indirect.vplsUnchanged) {
            keepWhole();
        } else {
            if (reuse.gbuffer) passReused[kPassGBuffer] = true;
            else
                runPass(kPassGBuffer, [&] {
                    gbuffer.render(frame, sceneGpu);
                    if (blendLayer) blendLayer->renderBlendLayer(frame, sceneGpu, gbuffer);
                });
            runPass(kPassDirect, [&] {
                renderDirect(frame);
                if (volumeOn) renderVolumeScatter(frame);  // timed with direct light
            });
            if (indirectMode && vplCountThisFrame() > 0)
                runPass(kPassIndirect, [&] { gatherIndirect(vplCountThisFrame(), frame); });
            runPass(kPassResolve, [&] { resolve(frame); });
        }
    }

    RenderedFrame out;
    readBack(out);
    finishFrame(out, indirect);
    lastFrame = worldFrame;
    hasLastFrame = targetsCurrent = true;
    out.frameMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

RenderedFrame Impl::reexpose(const FrameSetup& worldFrame, float exposureEv) {
    if (!hasLastFrame || !targetsCurrent || lastFrame.frame != worldFrame.frame || lastFrame.timeSec != worldFrame.timeSec)
        throw std::logic_error("Renderer::reexpose: the targets do not hold that frame");
    settings.exposureEv = exposureEv;
    resolve(space.toRenderSpace(worldFrame));
    RenderedFrame out;
    readBack(out);
    return out;
}

RenderedFrame Impl::advance(const FrameSetup& worldFrame) {
    if (settings.mode != RenderMode::Pooled)
        throw std::logic_error("Renderer::advance: only pooled mode carries state from frame to frame");
    const auto t0 = std::chrono::steady_clock::now();
    const FrameSetup frame = space.toRenderSpace(worldFrame);
    sceneGpu.setPose(frame.pose);
    const IndirectStats indirect = renderIndirectSources(frame, beginFrame(worldFrame), false);
    passRan[kPassRsm] = passUsed[kPassRsm];
    passReused[kPassRsm] = indirect.rsmKept;
    passRan[kPassValidation] = indirect.stepped;
    RenderedFrame out;
    finishFrame(out, indirect);
    lastFrame = worldFrame;
    hasLastFrame = true;
    out.frameMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

void Impl::finishFrame(RenderedFrame& out, const IndirectStats& indirect) {
    for (int p = 0; p < kPassCount; ++p) {
        GLuint64 t0 = 0, t1 = 0;
        if (passUsed[p]) {
            glGetQueryObjectui64v(queries[2 * p].get(), GL_QUERY_RESULT, &t0);
            glGetQueryObjectui64v(queries[2 * p + 1].get(), GL_QUERY_RESULT, &t1);
        }
        const double gpuMs = t1 > t0 ? double(t1 - t0) * 1e-6 : 0.0;
        out.passMs.emplace_back(kPassNames[p], p == kPassValidation ? indirect.validationMs : gpuMs);
        if (passRan[p]) out.passesRun.push_back(kPassNames[p]);
        if (passReused[p]) out.passesReused.push_back(kPassNames[p]);
    }
    out.pool = indirect.pool;
    out.vplShadowMapsDrawn = indirect.shadowMapsDrawn;
    ++framesRendered;
}

Renderer::Renderer(const Scene& scene, const RenderSettings& settings, int width, int height)
    : impl_(std::make_unique<Impl>(scene, settings, width, height)) {
    Impl& m = *impl_;
    m.directProgram = Program("fullscreen.vert.glsl", "direct_light.frag.glsl");
    m.resolveProgram = Program("fullscreen.vert.glsl", "resolve.frag.glsl");
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    m.emptyVao = VertexArray(vao);
    for (auto& q : m.queries) {
        GLuint id = 0;
        glCreateQueries(GL_TIMESTAMP, 1, &id);
        q = Query(id);
    }
    if (m.sceneGpu.hasBlendLayer()) m.blendLayer.emplace(width, height);
    m.createTargets();
    if (settings.mode != RenderMode::Direct) m.bounce.emplace(settings, m.linearOut);
    if (settings.mode != RenderMode::Direct && settings.nearFieldRays > 0) {
        const std::vector<bool> moved = primitivesMoved(scene), morphed = primitivesMorphed(scene);
        const bool skinned = std::any_of(scene.primitives.begin(), scene.primitives.end(),
                                         [](const Primitive& p) { return p.skin >= 0; });
        if (skinned || std::find(moved.begin(), moved.end(), true) != moved.end() ||
            std::find(morphed.begin(), morphed.end(), true) != morphed.end())
            throw InputError(SourceLoc{"render.near_field_rays"},
                             "the near field traces the meshes at rest, and this scene's animations move, "
                             "skin or morph some of them: not supported yet; set render.near_field_rays: 0");
        m.nearField.emplace(scene, m.space.origin);
    }
    m.createVolumeResources();  // nothing for a scene without volumes
    m.createEnvironmentResources();  // nothing without an environment seen behind the scene
}

Renderer::~Renderer() = default;

std::vector<float> Renderer::readWorldPositions() const {
    const int w = impl_->width, h = impl_->height;
    std::vector<float> raw(size_t(w) * h * 4), out(raw.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(impl_->gbuffer.position.get(), 0, GL_RGBA, GL_FLOAT, GLsizei(raw.size() * sizeof(float)), raw.data());
    for (int y = 0; y < h; ++y)
        std::copy_n(&raw[size_t(h - 1 - y) * w * 4], size_t(w) * 4, &out[size_t(y) * w * 4]);
    // The G-buffer holds render-space positions; uncovered pixels stay 0.
    const glm::dvec3 origin = impl_->space.origin;
    for (size_t i = 0; i < out.size(); i += 4)
        if (out[i + 3] != 0.f)
            for (int c = 0; c < 3; ++c) out[i + c] = float(double(out[i + c]) + origin[c]);
    return out;
}

std::vector<std::uint8_t> Renderer::readUnlitPixels() const {
    const int w = impl_->width, h = impl_->height;
    std::vector<float> raw(size_t(w) * h * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(impl_->gbuffer.emission.get(), 0, GL_RGBA, GL_FLOAT, GLsizei(raw.size() * sizeof(float)), raw.data());
    std::vector<std::uint8_t> out(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) out[size_t(y) * w + x] = raw[(size_t(h - 1 - y) * w + x) * 4 + 3] != 0.f;
    return out;
}

RenderedFrame Renderer::render(const FrameSetup& frame) { return impl_->render(frame); }

RenderedFrame Renderer::advance(const FrameSetup& frame) { return impl_->advance(frame); }

RenderedFrame Renderer::reexpose(const FrameSetup& frame, float exposureEv) { return impl_->reexpose(frame, exposureEv); }

void Renderer::useGatherFloorForBench() {
    if (impl_->settings.mode == RenderMode::Direct) return;
    impl_->bounce->gatherFloorProgram = Program("fullscreen.vert.glsl", "vpl_gather_floor.frag.glsl");
}

void Renderer::setCasterCulling(bool on) { impl_->cullCasters = on; }

std::vector<std::string> Renderer::passNames() { return {kPassNames, kPassNames + kPassCount}; }

}  // namespace vpl::gpu
