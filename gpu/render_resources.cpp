// Render targets, the scene's textures and geometry on the GPU, and drawing
// them with or without materials.
#include "gpu/renderer_impl.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace vpl::gpu {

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

Framebuffer makeFbo() {
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    return Framebuffer(id);
}

using Impl = Renderer::Impl;

void Impl::chooseRenderSpace() {
    const float r = scene.bounds.radius();
    radius = r > 0.f && std::isfinite(r) ? r : 1.f;
    origin = glm::dvec3(0.0);
    if (!scene.bounds.empty()) {
        const double grid = std::exp2(std::ceil(std::log2(4.0 * double(radius))));
        origin = glm::round(glm::dvec3(scene.bounds.center()) / grid) * grid;
        bounds.extend(glm::vec3(glm::dvec3(scene.bounds.min) - origin));
        bounds.extend(glm::vec3(glm::dvec3(scene.bounds.max) - origin));
    }
}

FrameSetup Impl::toRenderSpace(const FrameSetup& worldFrame) const {
    FrameSetup f = worldFrame;
    if (origin == glm::dvec3(0.0)) return f;
    for (auto& l : f.lights) l.position = glm::vec3(glm::dvec3(l.position) - origin);
    f.camera.position = glm::vec3(glm::dvec3(f.camera.position) - origin);
    // viewFromRender = viewFromWorld * worldFromRender, in double: in float the
    // product would lose what the translation by origin cancels.
    f.camera.viewFromWorld = glm::mat4(glm::dmat4(worldFrame.camera.viewFromWorld) *
                                       glm::translate(glm::dmat4(1.0), origin));
    return f;
}

Texture Impl::makeTarget(GLenum format) {
    Texture t = makeTexture(GL_TEXTURE_2D);
    glTextureStorage2D(t.get(), 1, format, width, height);
    glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

Texture Impl::makeArray(GLenum format, int w, int h, int layers, GLenum filter) {
    Texture t = makeTexture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(t.get(), 1, format, w, h, layers);
    glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, filter);
    glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, filter);
    glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

void Impl::createTargets() {
    // Commands refuse this as input first (checkRenderFits); this names it for any other caller.
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    if (width < 1 || height < 1 || std::max(width, height) > maxSize)
        throw RuntimeFailure("a " + std::to_string(width) + "x" + std::to_string(height) +
                             " frame is outside what GL_MAX_TEXTURE_SIZE (" + std::to_string(maxSize) + ") allows");
    // Half floats only where values are bounded: unit normals, albedo in [0, 1].
    // Emission (KHR_materials_emissive_strength) and every flux or radiance
    // target can exceed half-float range (65504), so they are 32-bit.
    gPosition = makeTarget(GL_RGBA32F);
    gNormal = makeTarget(GL_RGBA16F);
    gAlbedo = makeTarget(GL_RGBA16F);
    gEmission = makeTarget(GL_RGBA32F);
    gDepth = makeTarget(GL_DEPTH_COMPONENT32F);
    gbufferFbo = makeFbo();
    glNamedFramebufferTexture(gbufferFbo.get(), GL_COLOR_ATTACHMENT0, gPosition.get(), 0);
    glNamedFramebufferTexture(gbufferFbo.get(), GL_COLOR_ATTACHMENT1, gNormal.get(), 0);
    glNamedFramebufferTexture(gbufferFbo.get(), GL_COLOR_ATTACHMENT2, gAlbedo.get(), 0);
    glNamedFramebufferTexture(gbufferFbo.get(), GL_COLOR_ATTACHMENT3, gEmission.get(), 0);
    glNamedFramebufferTexture(gbufferFbo.get(), GL_DEPTH_ATTACHMENT, gDepth.get(), 0);
    const GLenum gbufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
    glNamedFramebufferDrawBuffers(gbufferFbo.get(), 4, gbufs);
    checkFramebuffer(gbufferFbo.get(), "the G-buffer");

    reflected = makeTarget(GL_RGBA32F);
    reflectedFbo = makeFbo();
    glNamedFramebufferTexture(reflectedFbo.get(), GL_COLOR_ATTACHMENT0, reflected.get(), 0);
    checkFramebuffer(reflectedFbo.get(), "reflected light");

    linearOut = makeTarget(GL_RGBA32F);
    displayOut = makeTarget(GL_RGBA8);
    resolveFbo = makeFbo();
    glNamedFramebufferTexture(resolveFbo.get(), GL_COLOR_ATTACHMENT0, linearOut.get(), 0);
    glNamedFramebufferTexture(resolveFbo.get(), GL_COLOR_ATTACHMENT1, displayOut.get(), 0);
    const GLenum rbufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(resolveFbo.get(), 2, rbufs);
    checkFramebuffer(resolveFbo.get(), "the resolve pass");
}

void Impl::uploadTextures() {
    for (const auto& tex : scene.textures) {
        auto upload = [&](GLenum format) {
            Texture t = makeTexture(GL_TEXTURE_2D);
            if (tex.width <= 0 || tex.height <= 0 || tex.rgba8.size() != size_t(tex.width) * tex.height * 4) {
                return t;  // the loader never produces this; an empty texture samples as black
            }
            int levels = 1 + int(std::floor(std::log2(double(std::max(tex.width, tex.height)))));
            glTextureStorage2D(t.get(), levels, format, tex.width, tex.height);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTextureSubImage2D(t.get(), 0, 0, 0, tex.width, tex.height, GL_RGBA, GL_UNSIGNED_BYTE,
                                tex.rgba8.data());
            glGenerateTextureMipmap(t.get());
            glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, tex.wrapS);
            glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, tex.wrapT);
            glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, tex.minFilter);
            glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, tex.magFilter);
            return t;
        };
        // Upload lazily by use: most images are used in one colour space only.
        bool srgbUse = false, linearUse = false;
        int index = int(&tex - scene.textures.data());
        for (const auto& m : scene.materials) {
            srgbUse |= m.baseColorTexture.texture == index || m.emissiveTexture.texture == index;
            linearUse |= m.normalTexture.texture == index;
        }
        textures.push_back(srgbUse ? upload(GL_SRGB8_ALPHA8) : Texture());
        linearTextures.push_back(linearUse ? upload(GL_RGBA8) : Texture());
    }
    checkGlError("texture upload");
}

void Impl::uploadGeometry() {
    for (const auto& p : scene.primitives) {
        const size_t n = p.positions.size();
        std::vector<float> v(n * kVertexFloats, 0.f);
        for (size_t i = 0; i < n; ++i) {
            float* d = &v[i * kVertexFloats];
            const glm::vec3 local(glm::dvec3(p.positions[i]) - origin);  // exact: origin is on a coarse grid
            d[0] = local.x, d[1] = local.y, d[2] = local.z;
            if (i < p.normals.size()) d[3] = p.normals[i].x, d[4] = p.normals[i].y, d[5] = p.normals[i].z;
            if (i < p.tangents.size())
                d[6] = p.tangents[i].x, d[7] = p.tangents[i].y, d[8] = p.tangents[i].z, d[9] = p.tangents[i].w;
            if (i < p.uv0.size()) d[10] = p.uv0[i].x, d[11] = p.uv0[i].y;
            if (i < p.uv1.size()) d[12] = p.uv1[i].x, d[13] = p.uv1[i].y;
        }
        GpuPrimitive g;
        GLuint ids[2];
        glCreateBuffers(2, ids);
        g.vertices = Buffer(ids[0]);
        g.indices = Buffer(ids[1]);
        glNamedBufferStorage(g.vertices.get(), GLsizeiptr(std::max<size_t>(v.size(), 1) * sizeof(float)),
                             v.empty() ? nullptr : v.data(), 0);
        glNamedBufferStorage(g.indices.get(),
                             GLsizeiptr(std::max<size_t>(p.indices.size(), 1) * sizeof(std::uint32_t)),
                             p.indices.empty() ? nullptr : p.indices.data(), 0);
        GLuint vao = 0;
        glCreateVertexArrays(1, &vao);
        g.vao = VertexArray(vao);
        glVertexArrayVertexBuffer(vao, 0, g.vertices.get(), 0, kVertexFloats * sizeof(float));
        glVertexArrayElementBuffer(vao, g.indices.get());
        const int sizes[5] = {3, 3, 4, 2, 2};
        const int offsets[5] = {0, 3, 6, 10, 12};
        for (int a = 0; a < 5; ++a) {
            glEnableVertexArrayAttrib(vao, a);
            glVertexArrayAttribFormat(vao, a, sizes[a], GL_FLOAT, GL_FALSE, offsets[a] * sizeof(float));
            glVertexArrayAttribBinding(vao, a, 0);
        }
        g.indexCount = GLsizei(p.indices.size());
        g.material = p.material;
        primitives.push_back(std::move(g));
    }
    checkGlError("geometry upload");
}

void Impl::drawSceneWithMaterials() {
    for (const auto& g : primitives) {
        if (g.indexCount == 0) continue;
        bindMaterial(g.material);
        glBindVertexArray(g.vao.get());
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
    }
}

void Impl::drawShadowCasters(const CasterPrograms& p) {
    bool anyMasked = false;
    for (const auto& g : primitives) {
        if (g.indexCount == 0) continue;
        if (materialAt(g.material).alphaMode == AlphaMode::Mask) {
            anyMasked = true;
            continue;
        }
        glBindVertexArray(g.vao.get());
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
    }
    if (!anyMasked) return;
    p.masked.use();
    for (const auto& g : primitives) {
        const Material& m = materialAt(g.material);
        if (g.indexCount == 0 || m.alphaMode != AlphaMode::Mask) continue;
        bindBaseColor(p.masked, m);
        glBindVertexArray(g.vao.get());
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
    }
    p.opaque.use();
}

const Material& Impl::materialAt(int index) const {
    static const Material kDefault;
    return index >= 0 && index < int(scene.materials.size()) ? scene.materials[std::size_t(index)] : kDefault;
}

void Impl::bindBaseColor(const Program& p, const Material& m) {
    p.set("uBaseColorFactor", m.baseColorFactor);
    p.set("uAlphaMask", m.alphaMode == AlphaMode::Mask ? 1 : 0);
    p.set("uAlphaCutoff", m.alphaCutoff);
    const TextureRef& ref = m.baseColorTexture;
    const GLuint id = ref.valid() && ref.texture < int(textures.size()) ? textures[std::size_t(ref.texture)].get() : 0;
    p.set("uHasBaseColorTex", id ? 1 : 0);
    p.set("uBaseColorUvSet", ref.texCoord);
    p.set("uBaseColorUvXform", ref.uvFromTexCoord);
    glBindTextureUnit(0, id);
}

void Impl::bindTextureSlot(const char* prefix, int unit, const TextureRef& ref, bool linear) {
    const Program& p = gbufferProgram;
    const std::string pre(prefix);
    GLuint id = 0;
    if (ref.valid() && ref.texture < int(textures.size()))
        id = (linear ? linearTextures : textures)[ref.texture].get();
    p.set(("uHas" + pre + "Tex").c_str(), id ? 1 : 0);
    p.set(("u" + pre + "UvSet").c_str(), ref.texCoord);
    p.set(("u" + pre + "UvXform").c_str(), ref.uvFromTexCoord);
    glBindTextureUnit(unit, id);
}

void Impl::bindMaterial(int index) {
    const Material& m = materialAt(index);
    const Program& p = gbufferProgram;
    bindBaseColor(p, m);
    p.set("uEmissiveFactor", m.emissiveFactor);
    p.set("uUnlit", m.unlit ? 1 : 0);
    p.set("uNormalScale", m.normalTexture.scale);
    bindTextureSlot("Emissive", 1, m.emissiveTexture, false);
    bindTextureSlot("Normal", 2, m.normalTexture, true);
}

std::pair<float, float> Impl::depthRange(const glm::vec3& eye) const {
    const float r = radius;
    const float d = glm::length(bounds.center() - eye);
    float farPlane = d + r * 1.01f;
    float nearPlane = std::max(d - r * 1.01f, farPlane * 1e-4f);
    return {nearPlane, farPlane};
}

}  // namespace vpl::gpu
