// The scene's volume on the GPU (docs/volumes.md): the dense density grid as
// one GL_R32F 3D texture (4 bytes per voxel, GL_LINEAR: the trilinear lookup
// of pipeline/volume.h rule 2), a per-light additive ray-march pass for the
// in-scattered light, and the uniforms every pass that attenuates by the
// volume reads (direct light, RSM, resolve). A scene without volumes creates
// none of this: volumeOn stays false and no pass runs.
#include "gpu/renderer_impl.h"

#include <glm/gtc/matrix_transform.hpp>

namespace vpl::gpu {

using Impl = Renderer::Impl;

namespace {
constexpr int kVolumeDensityUnit = 8;
constexpr int kVolumeScatterUnit = 9;
// Steps per march at most: a bounded cost per pixel and per light sample.
constexpr int kVolumeMaxSteps = 512;
// Points per camera ray in the in-scattering march at least (the reference's
// kMinStrata is 32 jittered points; the GPU's midpoints are fixed, so more).
constexpr int kVolumeMinScatterSteps = 128;
}  // namespace

void Impl::createVolumeResources() {
    if (scene.volumes.empty()) return;
    if (scene.volumes.size() > 1)
        throw RuntimeFailure("the GPU renderer renders one volume; the scene has " +
                             std::to_string(scene.volumes.size()));
    const Volume& v = scene.volumes.front();
    volumeDensity = makeTexture(GL_TEXTURE_3D);
    glTextureStorage3D(volumeDensity.get(), 1, GL_R32F, v.nx, v.ny, v.nz);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage3D(volumeDensity.get(), 0, 0, 0, 0, v.nx, v.ny, v.nz, GL_RED, GL_FLOAT, v.density.data());
    glTextureParameteri(volumeDensity.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(volumeDensity.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(volumeDensity.get(), w, GL_CLAMP_TO_EDGE);
    volumeScatter = makeTarget(GL_RGBA32F);
    volumeFbo = makeFbo();
    glNamedFramebufferTexture(volumeFbo.get(), GL_COLOR_ATTACHMENT0, volumeScatter.get(), 0);
    checkFramebuffer(volumeFbo.get(), "volume scattering");
    volumeProgram = Program("fullscreen.vert.glsl", "volume_scatter.frag.glsl");
    checkGlError("uploading the volume");
    volumeOn = true;
}

void Impl::setVolumeUniforms(const Program& p) const {
    p.set("uVolumeOn", volumeOn ? 1 : 0);
    // Set even when off: a sampler3D left on unit 0 beside the pass's sampler2D
    // there is GL_INVALID_OPERATION at the draw, though it is never sampled.
    p.set("uVolumeDensity", kVolumeDensityUnit);
    if (!volumeOn) return;
    const Volume& v = scene.volumes.front();
    // Render space is world minus `origin`.
    const glm::dmat4 renderFromGrid =
        glm::translate(glm::dmat4(1.0), -space.origin) * glm::dmat4(v.worldFromGrid);
    p.set("uVolumeGridFromRender", glm::mat4(glm::inverse(renderFromGrid)));
    p.set("uVolumeDims", glm::vec3(float(v.nx), float(v.ny), float(v.nz)));
    p.set("uVolumeSigmaS", v.sigmaS);
    p.set("uVolumeSigmaT", v.sigmaT());
    p.set("uVolumeG", v.g);
    p.set("uVolumeConstant", v.constant() ? 1 : 0);
    p.set("uVolumeDensity0", v.density.empty() ? 0.f : v.density.front());
    p.set("uVolumeStep", 0.5f * v.voxelSizeWorld());
    p.set("uVolumeMaxSteps", kVolumeMaxSteps);
    glBindTextureUnit(kVolumeDensityUnit, volumeDensity.get());
}

void Impl::renderVolumeScatter(const FrameSetup& frame) {
    PassState state;
    state.framebuffer = volumeFbo.get();
    state.viewport = {0, 0, width, height};
    state.program = volumeProgram.id();
    state.vertexArray = emptyVao.get();
    state.additiveBlend = true;
    applyPassState(state);
    const float zero[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, zero);
    setVolumeUniforms(volumeProgram);
    volumeProgram.set("uGPosition", 0);
    volumeProgram.set("uShadow2D", 3);
    volumeProgram.set("uShadowCube", 4);
    volumeProgram.set("uWorldFromClip", glm::inverse(frame.camera.clipFromView * frame.camera.viewFromWorld));
    volumeProgram.set("uCameraPos", frame.camera.position);
    volumeProgram.set("uVolumeMinScatterSteps", kVolumeMinScatterSteps);
    glBindTextureUnit(0, gbuffer.position.get());
    for (size_t i = 0; i < frame.lights.size(); ++i) {
        const FrameLight& l = frame.lights[i];
        if (l.intensity <= 0.f) continue;
        lightShadows.bind(volumeProgram, l, i);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
}

void Impl::setResolveVolumeUniforms(const FrameSetup& frame) const {
    setVolumeUniforms(resolveProgram);
    resolveProgram.set("uVolumeScatter", kVolumeScatterUnit);
    if (!volumeOn) return;
    resolveProgram.set("uWorldFromClip", glm::inverse(frame.camera.clipFromView * frame.camera.viewFromWorld));
    glBindTextureUnit(kVolumeScatterUnit, volumeScatter.get());
}

}  // namespace vpl::gpu
