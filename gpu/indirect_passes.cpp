// Indirect light: the reflective shadow map of every light that is on, VPLs
// drawn from them (shared by their flux, pipeline/vpl_lights.h) per mode
// (rsm: fresh, no visibility; allsm: fresh, each with a shadow map; pooled:
// the buffer pool of pipeline/vpl.h plus fresh unpooled ones), the VPLs'
// hemisphere shadow atlases, and gathering (per pixel or tiled).
#include "gpu/renderer_impl.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace vpl::gpu {

using Impl = Renderer::Impl;

// The interleaved filter's surface test: a neighbour joins the pixel's mean
// when its normal is within ~26 degrees and it lies within 1% of the view
// distance of the pixel's tangent plane (a 256-pixel-wide view at 55 degrees
// spans ~0.4% of the distance per pixel, so a smooth curve passes and a step
// to another surface behind does not).
constexpr float kInterleaveMinNormalCos = 0.9f;
constexpr float kInterleavePlaneTolerance = 0.01f;
// VPL shadow maps leave out casters wholly this many texels' angles (radians
// times the face size) below the VPL's horizon (renderVplShadow says why).
constexpr float kVplHorizonCutTexels = 10.f;

void Impl::drawRsm(const FrameLight& light, int lightIndex, const GeometryPose& pose) {
    const int size = settings.rsmSize;
    const LightViews views = space.lightViews(light, size);
    bounce->rsmClipFromWorld = views.clipFromWorld;
    bounce->rsmHeld = {lightIndex, light, pose};
    PassState state;
    state.framebuffer = bounce->rsmFbo.get();
    state.viewport = {0, 0, size, size};
    state.program = bounce->rsmProgram.id();
    state.depthTest = true;
    applyPassState(state);
    setLightUniforms(bounce->rsmProgram, light);
    bounce->rsmProgram.set("uTexelArea", views.planeTexelArea);
    setVolumeUniforms(bounce->rsmProgram);  // VPLs behind the volume carry what it lets through
    bounce->rsmProgram.set("uBaseColorTex", 0);
    for (int layer = 0; layer < int(views.clipFromWorld.size()); ++layer) {
        glNamedFramebufferTextureLayer(bounce->rsmFbo.get(), GL_COLOR_ATTACHMENT0, bounce->rsmPosition.get(), 0, layer);
        glNamedFramebufferTextureLayer(bounce->rsmFbo.get(), GL_COLOR_ATTACHMENT1, bounce->rsmNormal.get(), 0, layer);
        glNamedFramebufferTextureLayer(bounce->rsmFbo.get(), GL_COLOR_ATTACHMENT2, bounce->rsmFlux.get(), 0, layer);
        glNamedFramebufferTextureLayer(bounce->rsmFbo.get(), GL_DEPTH_ATTACHMENT, bounce->rsmDepth.get(), 0, layer);
        checkFramebuffer(bounce->rsmFbo.get(), "the RSM");
        const float zero[4] = {0, 0, 0, 0};
        for (int a = 0; a < 3; ++a) glClearBufferfv(GL_COLOR, a, zero);
        glClear(GL_DEPTH_BUFFER_BIT);
        bounce->rsmProgram.set("uClipFromWorld", views.clipFromWorld[layer]);
        bounce->rsmProgram.set("uViewAxis", views.axis[layer]);
        sceneGpu.drawWithBaseColor(bounce->rsmProgram);  // the RSM needs base colour only
    }
    checkGlError("the RSM pass");
}

bool Impl::rsmHeldIs(const FrameLight& light, int lightIndex, const GeometryPose& pose) const {
    const auto& h = bounce->rsmHeld;
    return h.light == lightIndex && sameLight(h.state, light) && h.geometry == pose;
}

RsmData Impl::renderRsm(const FrameLight& light, int lightIndex, const GeometryPose& pose) {
    drawRsm(light, lightIndex, pose);
    const int size = settings.rsmSize;
    RsmData rsm;
    rsm.size = size;
    rsm.layers = int(bounce->rsmClipFromWorld.size());
    rsm.clipFromWorld = bounce->rsmClipFromWorld;
    const size_t layerTexels = size_t(size) * size;
    const size_t n = layerTexels * rsm.layers;
    std::vector<float> raw(n * 4);
    auto readLayers = [&](const Texture& t) {
        glGetTextureSubImage(t.get(), 0, 0, 0, 0, size, size, rsm.layers, GL_RGBA, GL_FLOAT,
                             GLsizei(raw.size() * sizeof(float)), raw.data());
    };
    readLayers(bounce->rsmPosition);
    rsm.position.resize(n);
    for (size_t i = 0; i < n; ++i) rsm.position[i] = glm::vec4(raw[i * 4], raw[i * 4 + 1], raw[i * 4 + 2], raw[i * 4 + 3]);
    readLayers(bounce->rsmNormal);
    rsm.normal.resize(n);
    for (size_t i = 0; i < n; ++i) rsm.normal[i] = glm::vec4(raw[i * 4], raw[i * 4 + 1], raw[i * 4 + 2], 0.f);
    readLayers(bounce->rsmFlux);
    rsm.flux.resize(n);
    for (size_t i = 0; i < n; ++i) rsm.flux[i] = glm::vec3(raw[i * 4], raw[i * 4 + 1], raw[i * 4 + 2]);
    checkGlError("the RSM pass");
    return rsm;
}

void Impl::renderVplShadow(const Vpl& v, int layer) {
    const int f = settings.vplShadowMapSize;
    const float far = space.radius * 2.02f;
    glm::vec3 t, b;
    vplFrame(v.normal, t, b);
    const glm::mat3 worldFromLocal(t, b, v.normal);
    // vplShadowFbo is bound (beginVplShadows); faces narrow the viewport to their tile.
    glNamedFramebufferTextureLayer(bounce->vplShadowFbo.get(), GL_DEPTH_ATTACHMENT, bounce->vplShadow.get(), 0, layer);
    glClear(GL_DEPTH_BUFFER_BIT);
    // The atlas stores distances from this VPL (vpl_shadow.frag.glsl).
    bounce->vplShadowProgram.set("uVplPos", v.position);
    const glm::mat4 proj = glm::perspective(glm::radians(90.f), 1.f, far * 1e-4f, far);
    // The gathers look up this atlas only towards receivers above the VPL's
    // tangent plane, and land at most 5 / f radians below it (vplVisibility:
    // the receiver's normal offset, at most 1.5 texel footprints, and the 2 x 2
    // filter's texel): what lies wholly more than 10 / f below is never read.
    // Faces under 16 texels would cut too near the plane to gain; they draw all.
    CasterView casters;
    casters.horizon = f >= 16;
    casters.apex = v.position;
    casters.up = glm::normalize(v.normal);
    casters.horizonCut = kVplHorizonCutTexels / float(f);
    for (int face = 0; face < 5; ++face) {
        glViewport((face % 3) * f, (face / 3) * f, f, f);
        const glm::mat4 view = glm::lookAt(v.position, v.position + worldFromLocal * kCubeTargets[face],
                                           worldFromLocal * kCubeUps[face]);
        const glm::mat4 clipFromWorld = proj * view;
        bounce->vplShadowProgram.set("uClipFromWorld", clipFromWorld);
        casters.frustum = frustumFromClip(clipFromWorld);  // draws only the casters this face may show
        sceneGpu.drawShadowCasters(bounce->vplShadowProgram, cullCasters ? &casters : nullptr);
    }
}

void Impl::beginVplShadows() {
    const float far = space.radius * 2.02f;
    const int f = settings.vplShadowMapSize;
    PassState state;
    state.framebuffer = bounce->vplShadowFbo.get();
    state.viewport = {0, 0, 3 * f, 2 * f};
    state.program = bounce->vplShadowProgram.opaque.id();
    state.depthTest = true;
    applyPassState(state);
    bounce->vplShadowProgram.set("uFar", far);
}

void Impl::uploadVpls(const std::vector<GpuVpl>& vpls) {
    if (vpls.size() > bounce->vplBufferCapacity || !bounce->vplBuffer) {
        GLuint id = 0;
        glCreateBuffers(1, &id);
        bounce->vplBuffer = Buffer(id);
        // Whole chunks: the gathers bind VPLS_PER_CHUNK VPLs at a time, the last chunk too.
        const std::size_t chunk = VPLS_PER_CHUNK;
        bounce->vplBufferCapacity = std::max<std::size_t>((vpls.size() + chunk - 1) / chunk, 1) * chunk;
        glNamedBufferStorage(id, GLsizeiptr(bounce->vplBufferCapacity * sizeof(GpuVpl)), nullptr, GL_DYNAMIC_STORAGE_BIT);
    }
    if (!vpls.empty())
        glNamedBufferSubData(bounce->vplBuffer.get(), 0, GLsizeiptr(vpls.size() * sizeof(GpuVpl)), vpls.data());
}

GpuVpl Impl::toGpu(const Vpl& v, int layer) {
    glm::vec3 t, b;
    vplFrame(v.normal, t, b);
    return {glm::vec4(v.position, float(layer)), glm::vec4(v.normal, 0), glm::vec4(v.flux, 0), glm::vec4(t, 0),
            glm::vec4(b, 0)};
}

void Impl::setGatherUniforms(const Program& p) const {
    const float clamp = settings.indirectClamp * space.radius;
    p.set("uInterleave", settings.interleave);
    p.set("uClampDistSq", clamp * clamp);
    p.set("uVplShadowFar", space.radius * 2.02f);
    p.set("uVplFaceSize", settings.vplShadowMapSize);
    p.set("uGPosition", 0);
    p.set("uGNormal", 1);
    p.set("uGAlbedo", 2);
    p.set("uVplShadow", 3);
}

void Impl::gatherIndirect(int count, const FrameSetup& frame) {
    const bool interleave = settings.interleave > 1;
    glBindTextureUnit(0, gbuffer.position.get());
    glBindTextureUnit(1, gbuffer.normal.get());
    glBindTextureUnit(2, gbuffer.albedo.get());
    glBindTextureUnit(3, bounce->vplShadow ? bounce->vplShadow.get() : 0);
    PassState state;
    state.framebuffer = interleave ? bounce->interleavedFbo.get() : reflectedFbo.get();
    state.viewport = {0, 0, width, height};
    // Every gather reads the VPL buffer a chunk at a time, bound as a uniform block
    // (host_device_shared.h): one pass per chunk, each adding to what the ones before left.
    const auto forEachChunk = [&](const Program& p, const auto& pass) {
        for (int base = 0; base < count; base += VPLS_PER_CHUNK) {
            glBindBufferRange(GL_UNIFORM_BUFFER, VPL_UNIFORM_BINDING, bounce->vplBuffer.get(),
                              GLintptr(std::size_t(base) * sizeof(GpuVpl)), GLsizeiptr(VPLS_PER_CHUNK * sizeof(GpuVpl)));
            p.set("uVplCount", std::min(VPLS_PER_CHUNK, count - base));
            p.set("uVplBase", base);
            pass();
        }
    };
    const auto draw = [] { glDrawArrays(GL_TRIANGLES, 0, 3); };
    if (bounce->gatherFloorProgram.id() != 0) {
        state.framebuffer = reflectedFbo.get();
        state.program = bounce->gatherFloorProgram.id();
        state.vertexArray = emptyVao.get();
        state.additiveBlend = true;
        applyPassState(state);
        bounce->gatherFloorProgram.set("uGPosition", 0);
        bounce->gatherFloorProgram.set("uGNormal", 1);
        forEachChunk(bounce->gatherFloorProgram, draw);
        return;
    }
    if (settings.tiled) {
        // Compute: only the program matters; the rest is stated so no draw state lingers.
        setGatherUniforms(bounce->tiledProgram);
        bounce->tiledProgram.set("uSize", glm::ivec2(width, height));
        state.program = bounce->tiledProgram.id();
        applyPassState(state);
        glBindImageTexture(0, reflected.get(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
        if (interleave) glBindImageTexture(1, linearOut.get(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
        forEachChunk(bounce->tiledProgram, [&] {
            glDispatchCompute(GLuint((width + 15) / 16), GLuint((height + 15) / 16), 1);
            // The next chunk reads what this one stored.
            glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        });
    } else {
        setGatherUniforms(bounce->gatherProgram);
        state.program = bounce->gatherProgram.id();
        state.vertexArray = emptyVao.get();
        state.additiveBlend = true;
        applyPassState(state);
        if (interleave) {
            // The chunks add into it, and the gather discards pixels without a surface: the filter must see them empty.
            const float zero[4] = {0, 0, 0, 0};
            glClearBufferfv(GL_COLOR, 0, zero);
        }
        forEachChunk(bounce->gatherProgram, draw);
    }
    // The near field of every light that is on, each over its own RSM (drawn
    // again into the RSM targets where they hold another light's).
    if (nearField)
        for (int i : litLights(frame)) {
            const FrameLight& light = frame.lights[std::size_t(i)];
            if (!rsmHeldIs(light, i, frame.pose)) drawRsm(light, i, frame.pose);
            addNearField(light, std::size_t(i));
        }
    if (interleave) filterInterleaved(frame.camera.position);
}

void Impl::filterInterleaved(const glm::vec3& eye) {
    PassState state;
    state.framebuffer = reflectedFbo.get();
    state.viewport = {0, 0, width, height};
    state.program = bounce->interleaveFilterProgram.id();
    state.vertexArray = emptyVao.get();
    state.additiveBlend = true;
    applyPassState(state);
    const Program& p = bounce->interleaveFilterProgram;
    p.set("uInterleaved", 0);
    p.set("uGPosition", 1);
    p.set("uGNormal", 2);
    p.set("uGAlbedo", 3);
    p.set("uInterleave", settings.interleave);
    p.set("uDeinterleaved", settings.tiled ? 0 : 1);
    p.set("uEye", eye);
    p.set("uPlaneTolerance", kInterleavePlaneTolerance);
    p.set("uMinNormalCos", kInterleaveMinNormalCos);
    glBindTextureUnit(0, linearOut.get());
    glBindTextureUnit(1, gbuffer.position.get());
    glBindTextureUnit(2, gbuffer.normal.get());
    glBindTextureUnit(3, gbuffer.albedo.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

IndirectStats Impl::renderIndirectSources(const FrameSetup& frame, const FrameReuse& reuse, bool draw) {
    IndirectStats st;
    const std::vector<int> lit = litLights(frame);
    const std::size_t lightCount = frame.lights.size();
    bounce->lastLight.resize(lightCount);
    bounce->keptRsm.resize(lightCount);
    // Each light's state the VPLs were last drawn or stepped for; a light that is off has none.
    const auto remember = [&] {
        for (std::size_t i = 0; i < lightCount; ++i) bounce->lastLight[i].reset();
        for (int i : lit) bounce->lastLight[std::size_t(i)] = frame.lights[std::size_t(i)];
    };
    // rsm, allsm: the same lights give the same RSMs and, with the same seed,
    // the same VPLs, so the buffer and the shadow atlases of the frame before stand.
    if (!lit.empty() && reuse.vpls) {
        st = bounce->lastIndirect;
        st.pool.shadowMaps = st.shadowMapsDrawn = 0;
        st.validationMs = 0;
        st.rsmKept = st.vplsKept = true;
        st.vplsUnchanged = true;
        remember();
        return st;
    }
    std::vector<GpuVpl> gpu;
    if (!lit.empty()) {
        // Every light that is on bounces: its RSM, kept while it holds still
        // (for the frames after, when reuse is on), else rendered.
        std::vector<RsmData> fresh(lit.size());
        std::vector<LightRsm> sources;
        bool opened = false;
        const bool geometryMoved = !(bounce->lastPose == frame.pose);
        for (std::size_t k = 0; k < lit.size(); ++k) {
            const std::size_t i = std::size_t(lit[k]);
            const FrameLight& light = frame.lights[i];
            RsmData& rsm = settings.reuse ? bounce->keptRsm[i] : fresh[k];
            const bool kept = reuse.rsmOf[i] && rsm.texelCount() > 0;
            if (!kept) {
                if (!opened) begin(kPassRsm);
                opened = true;
                rsm = renderRsm(light, int(i), frame.pose);
            }
            // pooled: a light's VPLs retire while it moves or changes, or while the meshes move
            // (a change of the light's view as a moving light is: pipeline/motion.h).
            const std::optional<FrameLight>& last = bounce->lastLight[i];
            const bool moved = !last || !sameLightPose(*last, light) || last->intensity != light.intensity ||
                               last->color != light.color || geometryMoved;
            sources.push_back({int(i), &rsm, moved});
        }
        if (opened) end();
        // The lights' RSMs not needed again are not kept.
        for (std::size_t i = 0; i < lightCount; ++i)
            if (!settings.reuse || frame.lights[i].intensity <= 0.f) bounce->keptRsm[i] = RsmData{};
        st.rsmKept = !opened;
        const std::uint64_t seed = settings.seed;
        if (settings.mode == RenderMode::Rsm) {
            for (const auto& v : sampleVplsOfLights(sources, settings.vplCount, seed))
                gpu.push_back(toGpu(v, -1));
            st.pool.unpooled = int(gpu.size());
        } else if (settings.mode == RenderMode::AllSm) {
            const auto vpls = sampleVplsOfLights(sources, settings.vplCount, seed);
            begin(kPassVplShadow);
            beginVplShadows();
            for (size_t i = 0; i < vpls.size(); ++i) {
                renderVplShadow(vpls[i], int(i));
                gpu.push_back(toGpu(vpls[i], int(i)));
            }
            end();
            st.pool.shadowMaps = st.shadowMapsDrawn = int(vpls.size());
        } else {
            const auto t0 = std::chrono::steady_clock::now();
            // The pool's rules (pipeline/vpl.h, per light: pipeline/vpl_lights.h): validate, add,
            // retire, re-weight, unpooled VPLs; its capacity shared among the lights by their flux.
            const std::vector<int>& quota =
                bounce->budget.update(sources, int(lightCount), bounce->pool->settings().capacity);
            const PoolStep step = stepPoolOfLights(*bounce->pool, sources, quota, framesRendered,
                                                   {settings.unpooledVpls, settings.reweightCells, seed});
            const PoolFrameReport& report = step.report;
            const std::vector<Vpl>& unpooled = step.unpooled;
            st.validationMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            st.stepped = true;
            // A slot's map depends on its VPL and the geometry, so one drawn late, for the VPL
            // the slot holds now, is the one the frame that added it drew; after the meshes
            // moved, every pooled VPL's map is drawn again.
            std::vector<int>& pending = bounce->shadowsPending;
            pending.insert(pending.end(), report.addedSlots.begin(), report.addedSlots.end());
            if (geometryMoved)
                for (const auto& p : bounce->pool->vpls()) pending.push_back(p.slot);
            std::sort(pending.begin(), pending.end());
            pending.erase(std::unique(pending.begin(), pending.end()), pending.end());
            if (draw) {
                begin(kPassVplShadow);
                beginVplShadows();
                for (const auto& p : bounce->pool->vpls())
                    if (std::binary_search(pending.begin(), pending.end(), p.slot)) {
                        renderVplShadow(p.vpl, p.slot);
                        ++st.shadowMapsDrawn;
                    }
                end();
                pending.clear();
            }
            for (const auto& p : bounce->pool->vpls()) gpu.push_back(toGpu(p.vpl, p.slot));
            for (const auto& v : unpooled) gpu.push_back(toGpu(v, -1));
            st.pool.size = report.size;
            st.pool.added = int(report.addedSlots.size());
            st.pool.shadowMaps = st.pool.added;  // what the pool's rules asked for this frame (the statistics)
            st.pool.removedOccluded = report.removedOccluded;
            st.pool.removedAged = report.removedAged;
            st.pool.unpooled = int(unpooled.size());
            st.pool.meanAge = report.meanAge;
            st.pool.maxAge = report.maxAge;
        }
        bounce->lastPose = frame.pose;
    } else if (bounce->pool && !bounce->pool->vpls().empty()) {
        // No light is on, so no pooled VPL's surface is lit: all are invalid
        // (rule 1) and the pool drains, as it would for an RSM without flux.
        const PoolFrameReport report = bounce->pool->update(std::vector<bool>(bounce->pool->vpls().size(), false), {}, true);
        st.pool.size = report.size;
        st.pool.removedOccluded = report.removedOccluded;
        st.pool.removedAged = report.removedAged;
    }
    remember();
    for (const auto& v : gpu) st.pool.totalFlux += 0.2126 * v.flux.x + 0.7152 * v.flux.y + 0.0722 * v.flux.z;
    st.vplsUnchanged = settings.reuse && st.pool.shadowMaps == 0 && st.shadowMapsDrawn == 0 &&
                       bounce->countThisFrame == int(gpu.size()) &&
                       bounce->lastGpuVpls.size() == gpu.size() &&
                       (gpu.empty() || std::memcmp(gpu.data(), bounce->lastGpuVpls.data(), gpu.size() * sizeof(GpuVpl)) == 0);
    if (draw) uploadVpls(gpu);
    bounce->countThisFrame = int(gpu.size());
    if (settings.reuse) bounce->lastGpuVpls = std::move(gpu);
    bounce->lastIndirect = st;
    return st;
}

}  // namespace vpl::gpu
