// The targets the passes share: the reflected-light buffer (direct light,
// then the indirect bounce added) and the resolve pass's linear and display images.
#include "gpu/renderer_impl.h"

namespace vpl::gpu {

using Impl = Renderer::Impl;

void Impl::createTargets() {
    // Flux and radiance can exceed half-float range (65504): 32-bit targets (the G-buffer's size was checked).
    reflected = makeTarget(GL_RGBA32F);
    reflectedFbo = makeFbo();
    glNamedFramebufferTexture(reflectedFbo.get(), GL_COLOR_ATTACHMENT0, reflected.get(), 0);
    checkFramebuffer(reflectedFbo.get(), "reflected light");
    if (blendLayer) {
        blendReflected = makeTarget(GL_RGBA32F);
        blendReflectedFbo = makeFbo();
        glNamedFramebufferTexture(blendReflectedFbo.get(), GL_COLOR_ATTACHMENT0, blendReflected.get(), 0);
        checkFramebuffer(blendReflectedFbo.get(), "the blend layer's reflected light");
    }

    linearOut = makeTarget(GL_RGBA32F);
    displayOut = makeTarget(GL_RGBA8);
    resolveFbo = makeFbo();
    glNamedFramebufferTexture(resolveFbo.get(), GL_COLOR_ATTACHMENT0, linearOut.get(), 0);
    glNamedFramebufferTexture(resolveFbo.get(), GL_COLOR_ATTACHMENT1, displayOut.get(), 0);
    const GLenum rbufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(resolveFbo.get(), 2, rbufs);
    checkFramebuffer(resolveFbo.get(), "the resolve pass");
}

}  // namespace vpl::gpu
