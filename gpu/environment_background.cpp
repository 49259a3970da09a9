// The environment seen behind the scene (render.background: environment):
// its image as a nearest-filtered texture, looked up in the resolve pass by
// each background pixel's view direction, as the reference's camera rays do
// (pipeline/environment.h's mapping, operation for operation in resolve.frag.glsl).
// The environment's light on the scene is its directional lights (frame.lights).
#include "gpu/renderer_impl.h"

namespace vpl::gpu {

namespace {

constexpr int kEnvironmentUnit = 10;

}  // namespace

using Impl = Renderer::Impl;

void Impl::createEnvironmentResources() {
    if (!scene.environment || !settings.environmentBackground || settings.transparentBackground) return;
    const Environment& env = *scene.environment;
    // A uniform environment is one texel.
    const int w = env.isUniform() ? 1 : env.width(), h = env.isUniform() ? 1 : env.height();
    const glm::vec3 one = env.uniformRadiance();
    const float* texels = env.isUniform() ? &one.x : env.texels().data();
    environmentTexture = makeTexture(GL_TEXTURE_2D);
    glTextureStorage2D(environmentTexture.get(), 1, GL_RGB32F, w, h);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(environmentTexture.get(), 0, 0, 0, w, h, GL_RGB, GL_FLOAT, texels);
    glTextureParameteri(environmentTexture.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(environmentTexture.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(environmentTexture.get(), GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTextureParameteri(environmentTexture.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    checkGlError("uploading the environment");
    environmentOn = true;
}

void Impl::setResolveEnvironmentUniforms(const FrameSetup& frame) const {
    resolveProgram.set("uEnvironmentOn", environmentOn ? 1 : 0);
    resolveProgram.set("uEnvironment", kEnvironmentUnit);
    if (!environmentOn) return;
    resolveProgram.set("uEnvFromWorld", frame.environmentFromWorld);
    resolveProgram.set("uCameraWorldFromClip", glm::inverse(frame.camera.clipFromView * frame.camera.viewFromWorld));
    glBindTextureUnit(kEnvironmentUnit, environmentTexture.get());
}

}  // namespace vpl::gpu
