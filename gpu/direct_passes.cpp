// Direct light: the views each light is rendered from, its shadow map
// (kept while the light holds still), the G-buffer, and one additive
// full-screen pass per light.
#include "gpu/renderer_impl.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace vpl::gpu {

using Impl = Renderer::Impl;

LightViews Impl::lightViews(const FrameLight& light, int size) const {
    LightViews v;
    const bool wide = light.type == LightType::Point ||
                      (light.type == LightType::Spot && light.outerConeRad > glm::radians(60.f));
    if (light.type == LightType::Directional) {
        const float r = radius * 1.01f;
        const glm::vec3 c = bounds.center();
        const glm::mat4 view = glm::lookAt(c - light.direction * r * 2.f, c, anyPerpendicular(light.direction));
        v.clipFromWorld.push_back(glm::ortho(-r, r, -r, r, r * 0.5f, r * 3.5f) * view);
        v.axis.push_back(light.direction);
        v.ortho = true;
        v.texelAtUnitDist = 2.f * r / float(size);
        v.planeTexelArea = v.texelAtUnitDist * v.texelAtUnitDist;
    } else if (!wide) {
        const float fov = std::min(2.f * light.outerConeRad + glm::radians(4.f), glm::radians(150.f));
        auto [n, f] = depthRange(light.position);
        const glm::mat4 view =
            glm::lookAt(light.position, light.position + light.direction, anyPerpendicular(light.direction));
        v.clipFromWorld.push_back(glm::perspective(fov, 1.f, n, f) * view);
        v.axis.push_back(light.direction);
        v.texelAtUnitDist = 2.f * std::tan(fov * 0.5f) / float(size);
        v.planeTexelArea = v.texelAtUnitDist * v.texelAtUnitDist;
    } else {
        auto [n, f] = depthRange(light.position);
        n = std::min(n, f * 1e-3f);  // faces look in every direction
        const glm::mat4 proj = glm::perspective(glm::radians(90.f), 1.f, n, f);
        for (int face = 0; face < 6; ++face) {
            v.clipFromWorld.push_back(
                proj * glm::lookAt(light.position, light.position + kCubeTargets[face], kCubeUps[face]));
            v.axis.push_back(kCubeTargets[face]);
        }
        v.cube = true;
        v.texelAtUnitDist = 2.f / float(size);
        v.planeTexelArea = v.texelAtUnitDist * v.texelAtUnitDist;
    }
    return v;
}

void Impl::setLightUniforms(const Program& p, const FrameLight& l) const {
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

void Impl::allocateShadow(ShadowMap& sm, int kind) {
    const int size = settings.shadowMapSize;
    sm = ShadowMap();
    sm.kind = kind;
    sm.fbo = makeFbo();
    if (kind == SHADOW_2D) {
        sm.depth = makeTexture(GL_TEXTURE_2D);
        glTextureStorage2D(sm.depth.get(), 1, GL_DEPTH_COMPONENT32F, size, size);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
        glTextureParameteri(sm.depth.get(), GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
        glNamedFramebufferTexture(sm.fbo.get(), GL_DEPTH_ATTACHMENT, sm.depth.get(), 0);
        glNamedFramebufferDrawBuffer(sm.fbo.get(), GL_NONE);
    } else {
        sm.depth = makeTexture(GL_TEXTURE_CUBE_MAP);
        glTextureStorage2D(sm.depth.get(), 1, GL_DEPTH_COMPONENT32F, size, size);
        sm.distance = makeTexture(GL_TEXTURE_CUBE_MAP);
        glTextureStorage2D(sm.distance.get(), 1, GL_R32F, size, size);
        glTextureParameteri(sm.distance.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(sm.distance.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTextureParameteri(sm.distance.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(sm.distance.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    checkGlError("shadow map allocation");
}

void Impl::updateShadow(ShadowMap& sm, const FrameLight& light) {
    const int size = settings.shadowMapSize;
    const LightViews views = lightViews(light, size);
    const int kind = views.cube ? SHADOW_CUBE : SHADOW_2D;
    if (sm.kind != kind) allocateShadow(sm, kind);
    if (settings.reuse && sm.valid && keepsShadowMap(&sm.renderedFor, light)) {
        ++shadowMapsKept;
        return;
    }
    ++shadowMapsDrawn;
    sm.valid = false;  // until drawn whole: a draw that throws leaves nothing to keep

    PassState state;
    state.framebuffer = sm.fbo.get();
    state.viewport = {0, 0, size, size};
    state.program = shadowProgram.opaque.id();
    state.depthTest = true;
    // 2D maps are offset against acne; cube maps store distances and bias in the shader.
    state.polygonOffset = kind == SHADOW_2D;
    state.polygonOffsetFactor = 1.5f;
    state.polygonOffsetUnits = 2.f;
    applyPassState(state);
    if (kind == SHADOW_2D) {
        sm.clipFromWorld = views.clipFromWorld[0];
        glClear(GL_DEPTH_BUFFER_BIT);
        shadowProgram.set("uClipFromWorld", sm.clipFromWorld);
        shadowProgram.set("uWriteDistance", 0);
        drawShadowCasters(shadowProgram);
    } else {
        shadowProgram.set("uLightPos", light.position);
        shadowProgram.set("uWriteDistance", 1);
        for (int face = 0; face < 6; ++face) {
            glNamedFramebufferTextureLayer(sm.fbo.get(), GL_COLOR_ATTACHMENT0, sm.distance.get(), 0, face);
            glNamedFramebufferTextureLayer(sm.fbo.get(), GL_DEPTH_ATTACHMENT, sm.depth.get(), 0, face);
            checkFramebuffer(sm.fbo.get(), "a cube shadow map");
            const float far = 3.4e38f;
            glClearNamedFramebufferfv(sm.fbo.get(), GL_COLOR, 0, &far);
            glClear(GL_DEPTH_BUFFER_BIT);
            shadowProgram.set("uClipFromWorld", views.clipFromWorld[face]);
            drawShadowCasters(shadowProgram);
        }
    }
    sm.texelAtUnitDist = views.texelAtUnitDist;
    sm.ortho = views.ortho;
    sm.valid = true;
    sm.renderedFor = light;
}

void Impl::renderShadowMaps(const FrameSetup& frame) {
    shadowMaps.resize(frame.lights.size());
    for (size_t i = 0; i < frame.lights.size(); ++i)
        if (frame.lights[i].intensity > 0.f) updateShadow(shadowMaps[i], frame.lights[i]);
}

void Impl::renderGBuffer(const FrameSetup& frame) {
    PassState state;
    state.framebuffer = gbufferFbo.get();
    state.viewport = {0, 0, width, height};
    state.program = gbufferProgram.id();
    state.depthTest = true;
    applyPassState(state);
    const float zero[4] = {0, 0, 0, 0};
    for (int a = 0; a < 4; ++a) glClearBufferfv(GL_COLOR, a, zero);
    glClear(GL_DEPTH_BUFFER_BIT);
    gbufferProgram.set("uClipFromWorld", frame.camera.clipFromView * frame.camera.viewFromWorld);
    gbufferProgram.set("uCameraPos", frame.camera.position);
    gbufferProgram.set("uBaseColorTex", 0);
    gbufferProgram.set("uEmissiveTex", 1);
    gbufferProgram.set("uNormalTex", 2);
    drawSceneWithMaterials();
}

void Impl::setLightAndShadow(const Program& p, const FrameLight& l, const ShadowMap& sm) const {
    setLightUniforms(p, l);
    p.set("uShadowKind", sm.kind);
    p.set("uShadowClipFromWorld", sm.clipFromWorld);
    p.set("uShadowTexelAtUnitDist", sm.texelAtUnitDist);
    p.set("uShadowOrtho", sm.ortho ? 1 : 0);
    glBindTextureUnit(3, sm.kind == SHADOW_2D ? sm.depth.get() : 0);
    glBindTextureUnit(4, sm.kind == SHADOW_CUBE ? sm.distance.get() : 0);
}

void Impl::renderDirect(const FrameSetup& frame) {
    // One additive full-screen triangle per light.
    PassState state;
    state.framebuffer = reflectedFbo.get();
    state.viewport = {0, 0, width, height};
    state.program = directProgram.id();
    state.vertexArray = emptyVao.get();
    state.additiveBlend = true;
    applyPassState(state);
    const float zero[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, zero);
    directProgram.set("uGPosition", 0);
    directProgram.set("uGNormal", 1);
    directProgram.set("uGAlbedo", 2);
    directProgram.set("uShadow2D", 3);
    directProgram.set("uShadowCube", 4);
    directProgram.set("uFilterRadius", settings.shadowFilterRadius);
    setVolumeUniforms(directProgram);  // the volume's shadow on surfaces
    glBindTextureUnit(0, gPosition.get());
    glBindTextureUnit(1, gNormal.get());
    glBindTextureUnit(2, gAlbedo.get());
    for (size_t i = 0; i < frame.lights.size(); ++i) {
        const FrameLight& l = frame.lights[i];
        if (l.intensity <= 0.f) continue;
        const ShadowMap& sm = shadowMaps[i];
        setLightAndShadow(directProgram, l, sm);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
}

}  // namespace vpl::gpu
