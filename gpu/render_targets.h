#pragma once
// Render targets and the checks every pass's set-up makes. Requires a current context.
#include "gpu/gl_util.h"

namespace vpl::gpu {

// A 2D texture of `format`, nearest filtering, edges clamped.
Texture makeTarget(GLenum format, int width, int height);
// A 2D array texture of `layers` layers, `filter` filtering, edges clamped.
Texture makeTargetArray(GLenum format, int width, int height, int layers, GLenum filter);
Framebuffer makeFbo();
// `filter` for minification and magnification, edges clamped (s and t).
void setFilterAndClamp(GLuint texture, GLenum filter);

// Throw RuntimeFailure naming `what` / `where`.
void checkFramebuffer(GLuint fbo, const char* what);
void checkGlError(const char* where);

}  // namespace vpl::gpu
