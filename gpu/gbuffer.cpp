#include "gpu/gbuffer.h"

#include "gpu/pass_state.h"
#include "gpu/render_targets.h"
#include "pipeline/error.h"

#include <algorithm>
#include <string>

namespace vpl::gpu {

GBuffer::GBuffer(int w, int h) : width(w), height(h) {
    // Commands refuse this as input first (checkRenderFits); this names it for any other caller.
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    if (width < 1 || height < 1 || std::max(width, height) > maxSize)
        throw RuntimeFailure("a " + std::to_string(width) + "x" + std::to_string(height) +
                             " frame is outside what GL_MAX_TEXTURE_SIZE (" + std::to_string(maxSize) + ") allows");
    program = Program("gbuffer.vert.glsl", "gbuffer.frag.glsl");
    position = makeTarget(GL_RGBA32F, width, height);
    normal = makeTarget(GL_RGBA16F, width, height);
    albedo = makeTarget(GL_RGBA16F, width, height);
    emission = makeTarget(GL_RGBA32F, width, height);
    depth = makeTarget(GL_DEPTH_COMPONENT32F, width, height);
    fbo = makeFbo();
    glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT0, position.get(), 0);
    glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT1, normal.get(), 0);
    glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT2, albedo.get(), 0);
    glNamedFramebufferTexture(fbo.get(), GL_COLOR_ATTACHMENT3, emission.get(), 0);
    glNamedFramebufferTexture(fbo.get(), GL_DEPTH_ATTACHMENT, depth.get(), 0);
    const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
    glNamedFramebufferDrawBuffers(fbo.get(), 4, bufs);
    checkFramebuffer(fbo.get(), "the G-buffer");
}

void GBuffer::begin(const FrameSetup& frame, bool blendLayer) const {
    PassState state;
    state.framebuffer = fbo.get();
    state.viewport = {0, 0, width, height};
    state.program = program.id();
    state.depthTest = true;
    applyPassState(state);
    const float zero[4] = {0, 0, 0, 0};
    for (int a = 0; a < 4; ++a) glClearBufferfv(GL_COLOR, a, zero);
    program.set("uClipFromWorld", frame.camera.clipFromView * frame.camera.viewFromWorld);
    program.set("uCameraPos", frame.camera.position);
    program.set("uBaseColorTex", 0);
    program.set("uEmissiveTex", 1);
    program.set("uNormalTex", 2);
    program.set("uBlendLayer", blendLayer ? 1 : 0);
}

void GBuffer::render(const FrameSetup& frame, const SceneGpu& scene) const {
    begin(frame, false);
    glClear(GL_DEPTH_BUFFER_BIT);
    scene.drawWithMaterials(program, SceneGpu::Layer::Opaque);
}

void GBuffer::renderBlendLayer(const FrameSetup& frame, const SceneGpu& scene, const GBuffer& opaque) const {
    begin(frame, true);
    // Only what lies in front of the opaque surfaces is seen through.
    glBlitNamedFramebuffer(opaque.fbo.get(), fbo.get(), 0, 0, width, height, 0, 0, width, height,
                           GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    scene.drawWithMaterials(program, SceneGpu::Layer::Blend);
}

}  // namespace vpl::gpu
