#pragma once
// The closed-form set-up of the direct-light tests (GPU and reference): a
// camera above the plane y = 0 looking straight down, and the plane point each
// pixel sees, found independently of the renderers' own ray set-up.
#include "pipeline/frame.h"

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace vpltest {

// 3 units above the origin, 60 degree field of view, square image.
inline vpl::FrameCamera topCamera() {
    vpl::FrameCamera c;
    c.position = {0, 3, 0};
    c.viewFromWorld = glm::lookAt(c.position, glm::vec3(0), glm::vec3(0, 0, -1));
    c.znear = 0.5f;
    c.zfar = 10.f;
    c.clipFromView = glm::perspective(glm::radians(60.f), 1.f, c.znear, c.zfar);
    return c;
}

// The point of y = 0 seen through the centre of pixel (x, y) of a size x size
// image (top row first).
inline glm::vec3 planePointAt(const vpl::FrameCamera& cam, int x, int y, int size) {
    const glm::mat4 worldFromClip = glm::inverse(cam.clipFromView * cam.viewFromWorld);
    const glm::vec2 ndc((x + 0.5f) / float(size) * 2 - 1, 1 - (y + 0.5f) / float(size) * 2);
    const glm::vec4 a = worldFromClip * glm::vec4(ndc, -1, 1), b = worldFromClip * glm::vec4(ndc, 1, 1);
    const glm::vec3 p0 = glm::vec3(a) / a.w, p1 = glm::vec3(b) / b.w;
    return p0 + (p1 - p0) * (p0.y / (p0.y - p1.y));
}

}  // namespace vpltest
