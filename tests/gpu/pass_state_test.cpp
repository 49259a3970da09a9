// Every pass states the GL state it draws with (gpu/pass_state.h), so a frame
// does not depend on what was set before it: a renderer whose context was
// left with odd state by someone else renders the same bits as one that
// started from GL's defaults. The modes chosen cover every pass: direct
// (shadow, G-buffer, direct, resolve), allsm (RSM, VPL shadow atlases,
// per-pixel gathering) and rsm tiled (the compute gather); the scene is the
// project's generated two_rooms, which has a spot light (2D shadow map).
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/scene_source.h"
#include "pipeline/frame.h"
#include "gl_fixture.h"
#include "gpu/two_rooms_spot.h"

#include <glad/gl.h>

using namespace vpl;

namespace {

constexpr int kSize = 48;

Config twoRoomsConfig(RenderMode mode, bool tiled) {
    Config cfg = vpltest::twoRoomsSpotConfig(mode, kSize);
    cfg.render.tiled = tiled;
    cfg.render.vplCount = 32;
    cfg.render.shadowMapSize = 128;
    return cfg;
}

// State no pass wants, each piece one that some pass used to inherit or
// that a clear or draw obeys.
void dirtyGlState(GLuint vao, GLuint fbo) {
    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_FALSE);
    glDepthFunc(GL_GREATER);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_FRONT_AND_BACK);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ZERO, GL_SRC_COLOR);
    glViewport(3, 5, 7, 9);
    glColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_FALSE);
    glEnable(GL_SCISSOR_TEST);
    glScissor(1, 2, 3, 4);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(-40.f, -40.f);
    glBindVertexArray(vao);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glUseProgram(0);
}

class PassState : public vpltest::GlBackendTest {
protected:
    void expectSameAfterDirtyState(RenderMode mode, bool tiled) {
        const Scene scene = loadScene("generated:two_rooms");
        const Config cfg = twoRoomsConfig(mode, tiled);
        const FrameSetup f = resolveFrame(scene, cfg, 0);
        gpu::Renderer clean(scene, cfg.render, cfg.width, cfg.height);
        gpu::Renderer dirtied(scene, cfg.render, cfg.width, cfg.height);
        const gpu::RenderedFrame want = clean.render(f);
        GLuint vao = 0, fbo = 0;
        glCreateVertexArrays(1, &vao);
        glCreateFramebuffers(1, &fbo);
        dirtyGlState(vao, fbo);
        const gpu::RenderedFrame got = dirtied.render(f);
        glDeleteVertexArrays(1, &vao);
        glDeleteFramebuffers(1, &fbo);
        size_t differing = 0;
        for (size_t i = 0; i < want.linearRgb.size(); ++i) differing += want.linearRgb[i] != got.linearRgb[i];
        EXPECT_EQ(differing, 0u) << "of " << want.linearRgb.size() << " linear values differ";
        EXPECT_TRUE(want.displayRgba8 == got.displayRgba8);
    }
};

TEST_P(PassState, DirectFrameIgnoresLeftoverGlState) { expectSameAfterDirtyState(RenderMode::Direct, false); }
TEST_P(PassState, AllSmFrameIgnoresLeftoverGlState) { expectSameAfterDirtyState(RenderMode::AllSm, false); }
TEST_P(PassState, TiledRsmFrameIgnoresLeftoverGlState) { expectSameAfterDirtyState(RenderMode::Rsm, true); }

VPL_ON_DEFAULT_BACKEND(PassState);

}  // namespace
