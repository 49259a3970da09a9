// The near field (near_field.frag.glsl): after the gather, the light it
// leaves out by clamping 1/d^2 at the clamp distance, traced from every pixel
// over at most that distance and added where the gather's light went.
#include "gpu/renderer_impl.h"

#include <algorithm>

namespace vpl::gpu {

using Impl = Renderer::Impl;

namespace {
// Ray offsets from a surface, as a fraction of the scene's bounding radius
// (the statue: 0.04 mm, against its 7.5 mm clamp distance).
constexpr float kNearFieldEpsilon = 1e-4f;
}  // namespace

void Impl::addNearField(const FrameLight& light, std::size_t lightIndex) {
    const float clamp = settings.indirectClamp * space.radius;
    const int layers = int(bounce->rsmClipFromWorld.size());
    if (!nearField || nearField->triangleCount == 0 || clamp <= 0.f || layers == 0) return;
    const bool interleave = settings.interleave > 1;
    const Program& p = nearField->program;
    PassState state;
    state.framebuffer = interleave ? bounce->interleavedFbo.get() : reflectedFbo.get();
    state.viewport = {0, 0, width, height};
    state.program = p.id();
    state.vertexArray = emptyVao.get();
    state.additiveBlend = true;
    applyPassState(state);
    // The tiled gather stored its light with image stores: blending must see them.
    if (settings.tiled) glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT);
    p.set("uGPosition", 0);
    p.set("uGNormal", 1);
    p.set("uGAlbedo", 2);
    // Units 3 and 4: the light's shadow map (LightShadows::bind).
    p.set("uShadow2D", 3);
    p.set("uShadowCube", 4);
    p.set("uFilterRadius", settings.shadowFilterRadius);
    p.set("uBvhNodes", 5);
    p.set("uBvhTriangles", 6);
    p.set("uRsmPosition", 7);
    p.set("uRsmNormal", 8);
    p.set("uRsmFlux", 9);
    glBindTextureUnit(0, gbuffer.position.get());
    glBindTextureUnit(1, gbuffer.normal.get());
    glBindTextureUnit(2, gbuffer.albedo.get());
    glBindTextureUnit(5, nearField->nodes.get());
    glBindTextureUnit(6, nearField->triangles.get());
    glBindTextureUnit(7, bounce->rsmPosition.get());
    glBindTextureUnit(8, bounce->rsmNormal.get());
    glBindTextureUnit(9, bounce->rsmFlux.get());
    lightShadows.bind(p, light, lightIndex);
    std::array<glm::mat4, 6> views{};
    std::copy_n(bounce->rsmClipFromWorld.begin(), std::min(layers, 6), views.begin());
    glProgramUniformMatrix4fv(p.id(), p.loc("uRsmClipFromWorld"), 6, GL_FALSE, &views[0][0][0]);
    p.set("uRsmLayers", std::min(layers, 6));
    p.set("uRays", settings.nearFieldRays);
    p.set("uClampDist", clamp);
    p.set("uEpsilon", kNearFieldEpsilon * space.radius);
    glProgramUniform1ui(p.id(), p.loc("uSeed"), GLuint(settings.seed ^ (settings.seed >> 32)));
    p.set("uDeinterleaved", interleave && !settings.tiled ? 1 : 0);
    p.set("uInterleave", settings.interleave);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace vpl::gpu
