#include "gpu/render_targets.h"

#include "pipeline/error.h"

#include <string>

namespace vpl::gpu {

void setFilterAndClamp(GLuint t, GLenum filter) {
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, filter);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, filter);
    glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

Texture makeTarget(GLenum format, int width, int height) {
    Texture t = makeTexture(GL_TEXTURE_2D);
    glTextureStorage2D(t.get(), 1, format, width, height);
    setFilterAndClamp(t.get(), GL_NEAREST);
    return t;
}

Texture makeTargetArray(GLenum format, int width, int height, int layers, GLenum filter) {
    Texture t = makeTexture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(t.get(), 1, format, width, height, layers);
    setFilterAndClamp(t.get(), filter);
    return t;
}

Framebuffer makeFbo() {
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    return Framebuffer(id);
}

void checkFramebuffer(GLuint fbo, const char* what) {
    GLenum status = glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        throw RuntimeFailure(std::string("framebuffer for ") + what + " is incomplete (status " +
                             std::to_string(status) + ")");
}

void checkGlError(const char* where) {
    GLenum e = glGetError();
    if (e == GL_OUT_OF_MEMORY) throw RuntimeFailure(std::string("out of GPU memory during ") + where);
    if (e != GL_NO_ERROR) throw RuntimeFailure(std::string("OpenGL error ") + std::to_string(e) + " during " + where);
}

}  // namespace vpl::gpu
