#include "gpu/light_shadows.h"

#include "gpu/pass_state.h"
#include "gpu/render_targets.h"
#include "pipeline/effect_plan.h"

#include <algorithm>
#include <cmath>

namespace vpl::gpu {

void setLightUniforms(const Program& p, const FrameLight& l) {
    // LIGHT_* take their values from LightType (host_device_shared.h).
    p.set("uLightType", int(l.type));
    p.set("uLightPos", l.position);
    p.set("uLightDir", l.direction);
    p.set("uLightRadiantColor", l.color * l.intensity);
    p.set("uLightRange", l.range);
    // glTF's spot falloff: scale = 1/max(1e-3, cos(inner) - cos(outer)), offset = -cos(outer) * scale.
    const float scale = 1.f / std::max(1e-3f, std::cos(l.innerConeRad) - std::cos(l.outerConeRad));
    p.set("uSpotScale", scale);
    p.set("uSpotOffset", -std::cos(l.outerConeRad) * scale);
}

namespace {

void allocateShadow(ShadowMap& sm, int kind, int size) {
    sm = ShadowMap();
    sm.kind = kind;
    sm.fbo = makeFbo();
    if (kind == SHADOW_2D) {
        sm.depth = makeTexture(GL_TEXTURE_2D);
        glTextureStorage2D(sm.depth.get(), 1, GL_DEPTH_COMPONENT32F, size, size);
        setFilterAndClamp(sm.depth.get(), GL_LINEAR);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
        glNamedFramebufferTexture(sm.fbo.get(), GL_DEPTH_ATTACHMENT, sm.depth.get(), 0);
        glNamedFramebufferDrawBuffer(sm.fbo.get(), GL_NONE);
    } else {
        sm.depth = makeTexture(GL_TEXTURE_CUBE_MAP);
        glTextureStorage2D(sm.depth.get(), 1, GL_DEPTH_COMPONENT32F, size, size);
        sm.distance = makeTexture(GL_TEXTURE_CUBE_MAP);
        glTextureStorage2D(sm.distance.get(), 1, GL_R32F, size, size);
        setFilterAndClamp(sm.distance.get(), GL_NEAREST);
    }
    checkGlError("shadow map allocation");
}

}  // namespace

LightShadows::LightShadows()
    : programs_{Program("shadow.vert.glsl", "shadow.frag.glsl"), Program("shadow_masked.vert.glsl", "shadow_masked.frag.glsl")} {}

void LightShadows::render(const FrameSetup& frame, const RenderSpace& space, const SceneGpu& scene, int size,
                          bool reuse) {
    drawn_ = kept_ = 0;
    maps_.resize(frame.lights.size());
    for (size_t i = 0; i < frame.lights.size(); ++i)
        if (frame.lights[i].intensity > 0.f) update(maps_[i], frame.lights[i], frame.pose, space, scene, size, reuse);
}

bool LightShadows::anyValid() const {
    return std::any_of(maps_.begin(), maps_.end(), [](const ShadowMap& sm) { return sm.valid; });
}

void LightShadows::update(ShadowMap& sm, const FrameLight& light, const GeometryPose& pose,
                          const RenderSpace& space, const SceneGpu& scene,
                          int size, bool reuse) {
    const LightViews views = space.lightViews(light, size);
    const int kind = views.cube ? SHADOW_CUBE : SHADOW_2D;
    if (sm.kind != kind) allocateShadow(sm, kind, size);
    if (reuse && sm.valid && keepsShadowMap(&sm.renderedFor, light, sm.renderedPose, pose)) {
        ++kept_;
        return;
    }
    ++drawn_;
    sm.valid = false;  // until drawn whole: a draw that throws leaves nothing to keep

    PassState state;
    state.framebuffer = sm.fbo.get();
    state.viewport = {0, 0, size, size};
    state.program = programs_.opaque.id();
    state.depthTest = true;
    // 2D maps are offset against acne; cube maps store distances and bias in the shader.
    state.polygonOffset = kind == SHADOW_2D;
    state.polygonOffsetFactor = 1.5f;
    state.polygonOffsetUnits = 2.f;
    applyPassState(state);
    if (kind == SHADOW_2D) {
        sm.clipFromWorld = views.clipFromWorld[0];
        glClear(GL_DEPTH_BUFFER_BIT);
        programs_.set("uClipFromWorld", sm.clipFromWorld);
        programs_.set("uWriteDistance", 0);
        scene.drawShadowCasters(programs_);
    } else {
        programs_.set("uLightPos", light.position);
        programs_.set("uWriteDistance", 1);
        for (int face = 0; face < 6; ++face) {
            glNamedFramebufferTextureLayer(sm.fbo.get(), GL_COLOR_ATTACHMENT0, sm.distance.get(), 0, face);
            glNamedFramebufferTextureLayer(sm.fbo.get(), GL_DEPTH_ATTACHMENT, sm.depth.get(), 0, face);
            checkFramebuffer(sm.fbo.get(), "a cube shadow map");
            const float far = 3.4e38f;
            glClearNamedFramebufferfv(sm.fbo.get(), GL_COLOR, 0, &far);
            glClear(GL_DEPTH_BUFFER_BIT);
            programs_.set("uClipFromWorld", views.clipFromWorld[face]);
            scene.drawShadowCasters(programs_);
        }
    }
    sm.texelAtUnitDist = views.texelAtUnitDist;
    sm.ortho = views.ortho;
    sm.valid = true;
    sm.renderedFor = light;
    sm.renderedPose = pose;
}

void LightShadows::bind(const Program& p, const FrameLight& l, std::size_t index) const {
    const ShadowMap& sm = maps_[index];
    setLightUniforms(p, l);
    p.set("uShadowKind", sm.kind);
    p.set("uShadowClipFromWorld", sm.clipFromWorld);
    p.set("uShadowTexelAtUnitDist", sm.texelAtUnitDist);
    p.set("uShadowOrtho", sm.ortho ? 1 : 0);
    glBindTextureUnit(3, sm.kind == SHADOW_2D ? sm.depth.get() : 0);
    glBindTextureUnit(4, sm.kind == SHADOW_CUBE ? sm.distance.get() : 0);
}

}  // namespace vpl::gpu
