#include "gpu/pass_state.h"

namespace vpl::gpu {

namespace {
void enable(GLenum cap, bool on) { on ? glEnable(cap) : glDisable(cap); }
}  // namespace

void applyPassState(const PassState& s) {
    glBindFramebuffer(GL_FRAMEBUFFER, s.framebuffer);
    glViewport(s.viewport.x, s.viewport.y, s.viewport.z, s.viewport.w);
    glUseProgram(s.program);
    glBindVertexArray(s.vertexArray);
    enable(GL_DEPTH_TEST, s.depthTest);
    glDepthMask(s.depthWrite ? GL_TRUE : GL_FALSE);
    glDepthFunc(s.depthFunc);
    enable(GL_CULL_FACE, s.cullFace != GL_NONE);
    if (s.cullFace != GL_NONE) glCullFace(s.cullFace);
    enable(GL_BLEND, s.additiveBlend);
    if (s.additiveBlend) {
        glBlendEquation(GL_FUNC_ADD);
        glBlendFunc(GL_ONE, GL_ONE);
    }
    const GLboolean c = s.colorWrite ? GL_TRUE : GL_FALSE;
    glColorMask(c, c, c, c);
    enable(GL_POLYGON_OFFSET_FILL, s.polygonOffset);
    if (s.polygonOffset) glPolygonOffset(s.polygonOffsetFactor, s.polygonOffsetUnits);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_STENCIL_TEST);
}

}  // namespace vpl::gpu
