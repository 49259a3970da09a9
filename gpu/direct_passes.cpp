// Direct light: one additive full-screen pass per light that is on, shadowed
// by its map (light_shadows.h), on the G-buffer's surfaces, and on the blend
// layer's (gbuffer.h) into a target of its own.
#include "gpu/renderer_impl.h"

namespace vpl::gpu {

using Impl = Renderer::Impl;

void Impl::renderDirect(const FrameSetup& frame) {
    lightSurfaces(frame, gbuffer, reflectedFbo);
    if (blendLayer) lightSurfaces(frame, *blendLayer, blendReflectedFbo);
}

void Impl::lightSurfaces(const FrameSetup& frame, const GBuffer& surfaces, const Framebuffer& target) {
    // One additive full-screen triangle per light.
    PassState state;
    state.framebuffer = target.get();
    state.viewport = {0, 0, width, height};
    state.program = directProgram.id();
    state.vertexArray = emptyVao.get();
    state.additiveBlend = true;
    applyPassState(state);
    const float zero[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, zero);
    directProgram.set("uGPosition", 0);
    directProgram.set("uGNormal", 1);
    directProgram.set("uGAlbedo", 2);
    directProgram.set("uShadow2D", 3);
    directProgram.set("uShadowCube", 4);
    directProgram.set("uFilterRadius", settings.shadowFilterRadius);
    setVolumeUniforms(directProgram);  // the volume's shadow on surfaces
    glBindTextureUnit(0, surfaces.position.get());
    glBindTextureUnit(1, surfaces.normal.get());
    glBindTextureUnit(2, surfaces.albedo.get());
    for (size_t i = 0; i < frame.lights.size(); ++i) {
        const FrameLight& l = frame.lights[i];
        if (l.intensity <= 0.f) continue;
        lightShadows.bind(directProgram, l, i);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
}

}  // namespace vpl::gpu
