#pragma once
// Every light's shadow map: a 2D depth map (spots up to 120 degrees,
// directional lights) or a cube of distances (point lights, wider spots),
// kept across frames and drawn again only when the light's pose changes.
// Requires a current context.
#include "gpu/gl_util.h"
#include "gpu/render_space.h"
#include "gpu/scene_gpu.h"
#include "gpu/shaders/host_device_shared.h"

#include <vector>

namespace vpl::gpu {

// A light's shadow map; kept across frames and re-rendered only when the light moves.
struct ShadowMap {
    int kind = SHADOW_NONE;  // SHADOW_2D or SHADOW_CUBE once allocated (host_device_shared.h)
    Texture depth;        // 2D depth, or cube depth used while rendering the cube
    Texture distance;     // cube only: R32F distance to the light
    Framebuffer fbo;
    glm::mat4 clipFromWorld{1.f};
    float texelAtUnitDist = 0.f;
    bool ortho = false;
    bool valid = false;
    FrameLight renderedFor;
    GeometryPose renderedPose;  // the geometry it was drawn over (FrameSetup::pose)
};

// The light's uniforms (uLight*, uSpot*; light.glsl) on `p`.
void setLightUniforms(const Program& p, const FrameLight& l);

class LightShadows {
public:
    LightShadows();  // compiles the shadow programs
    // Draws the map of every light that is on at `size` texels, or keeps the one
    // last drawn when the light's pose and the geometry are the same (keepsShadowMap) and `reuse` is on.
    void render(const FrameSetup& frame, const RenderSpace& space, const SceneGpu& scene, int size, bool reuse);
    int drawn() const { return drawn_; }  // of the last render()
    int kept() const { return kept_; }
    bool anyValid() const;
    // Light `index`'s uniforms, its shadow map's (uShadow*), and the map on texture unit 3 (2D) or 4 (cube).
    void bind(const Program& p, const FrameLight& l, std::size_t index) const;

private:
    void update(ShadowMap& sm, const FrameLight& light, const GeometryPose& pose, const RenderSpace& space,
                const SceneGpu& scene, int size,
                bool reuse);

    CasterPrograms programs_;
    std::vector<ShadowMap> maps_;  // one per frame light
    int drawn_ = 0, kept_ = 0;
};

}  // namespace vpl::gpu
