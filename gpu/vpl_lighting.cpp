#include "gpu/vpl_lighting.h"

#include "gpu/render_targets.h"
#include "pipeline/error.h"
#include "pipeline/render_limits.h"

#include <string>

namespace vpl::gpu {

VplLighting::VplLighting(const RenderSettings& settings, const Texture& linearOut) {
    rsmProgram = Program("gbuffer.vert.glsl", "rsm.frag.glsl");
    vplShadowProgram = {Program("shadow.vert.glsl", "vpl_shadow.frag.glsl"),
                        Program("shadow_masked.vert.glsl", "vpl_shadow_masked.frag.glsl")};
    gatherProgram = Program("fullscreen.vert.glsl", "vpl_gather.frag.glsl");
    tiledProgram = Program("vpl_tiled.comp.glsl");
    if (settings.interleave > 1) {
        interleaveFilterProgram = Program("fullscreen.vert.glsl", "interleave_filter.frag.glsl");
        interleavedFbo = makeFbo();
        glNamedFramebufferTexture(interleavedFbo.get(), GL_COLOR_ATTACHMENT0, linearOut.get(), 0);
        checkFramebuffer(interleavedFbo.get(), "interleaved gathering");
    }
    const int r = settings.rsmSize;
    rsmPosition = makeTargetArray(GL_RGBA32F, r, r, 6, GL_NEAREST);
    rsmNormal = makeTargetArray(GL_RGBA16F, r, r, 6, GL_NEAREST);
    rsmFlux = makeTargetArray(GL_RGBA32F, r, r, 6, GL_NEAREST);
    rsmDepth = makeTargetArray(GL_DEPTH_COMPONENT32F, r, r, 6, GL_NEAREST);
    rsmFbo = makeFbo();
    const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glNamedFramebufferDrawBuffers(rsmFbo.get(), 3, bufs);

    // Shadowed VPLs: the pool's capacity, or every VPL in allsm mode.
    vplShadowLayers = vpl::vplShadowLayers(settings);
    // Commands refuse this as input first (checkRenderFits); this names it for any other caller.
    GLint maxLayers = 0;
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &maxLayers);
    if (vplShadowLayers > maxLayers)
        throw RuntimeFailure(std::string(toString(settings.mode)) + " mode needs " + std::to_string(vplShadowLayers) +
                             " VPL shadow-map layers, more than GL_MAX_ARRAY_TEXTURE_LAYERS (" +
                             std::to_string(maxLayers) + ")");
    // The gathers bind the VPL buffer in uniform-block chunks (host_device_shared.h).
    GLint maxBlock = 0, offsetAlignment = 0;
    glGetIntegerv(GL_MAX_UNIFORM_BLOCK_SIZE, &maxBlock);
    glGetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &offsetAlignment);
    const GLint chunkBytes = GLint(VPLS_PER_CHUNK * sizeof(GpuVpl));
    if (maxBlock < chunkBytes || offsetAlignment <= 0 || chunkBytes % offsetAlignment != 0)
        throw RuntimeFailure("this GL device's uniform blocks (GL_MAX_UNIFORM_BLOCK_SIZE " + std::to_string(maxBlock) +
                             ", GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT " + std::to_string(offsetAlignment) +
                             ") cannot hold the gather's VPL chunks of " + std::to_string(chunkBytes) + " bytes");
    if (vplShadowLayers > 0) {
        const int f = settings.vplShadowMapSize;
        vplShadow = makeTargetArray(GL_DEPTH_COMPONENT32F, 3 * f, 2 * f, vplShadowLayers, GL_LINEAR);
        glTextureParameteri(vplShadow.get(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
        glTextureParameteri(vplShadow.get(), GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
        vplShadowFbo = makeFbo();
        glNamedFramebufferDrawBuffer(vplShadowFbo.get(), GL_NONE);
    }
    if (settings.mode == RenderMode::Pooled) {
        PoolSettings ps;
        ps.capacity = settings.poolCapacity();
        ps.minRemoved = settings.poolMinRemoved;
        ps.maxAdded = settings.poolMaxAdded;
        pool = std::make_unique<VplPool>(ps);
    }
    checkGlError("indirect-light resources");
}

}  // namespace vpl::gpu
