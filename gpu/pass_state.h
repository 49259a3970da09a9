#pragma once
// The GL state one pass draws with, stated whole and applied at the pass's
// start (as Filament's PipelineState), so no pass depends on what the pass
// before it, or a caller sharing the context, left behind.
#include <glad/gl.h>
#include <glm/glm.hpp>

namespace vpl::gpu {

struct PassState {
    GLuint framebuffer = 0;            // bound to GL_FRAMEBUFFER (draw and read)
    glm::ivec4 viewport{0, 0, 0, 0};   // x, y, width, height; a pass may narrow it per view
    GLuint program = 0;
    GLuint vertexArray = 0;            // scene draws bind each primitive's own
    bool depthTest = false;
    bool depthWrite = true;            // also what lets glClear clear depth
    GLenum depthFunc = GL_LESS;
    GLenum cullFace = GL_NONE;         // GL_NONE: both sides drawn; else GL_BACK or GL_FRONT
    bool additiveBlend = false;        // dst + src (GL_ONE, GL_ONE); else no blending
    bool colorWrite = true;            // every channel; also what lets clears clear colour
    bool polygonOffset = false;        // fill offset by (polygonOffsetFactor, polygonOffsetUnits)
    float polygonOffsetFactor = 0.f, polygonOffsetUnits = 0.f;
};

// Sets every piece of state PassState names, and turns scissor and stencil
// tests off (no pass uses them), whatever was set before.
void applyPassState(const PassState& s);

}  // namespace vpl::gpu
