#include "gpu/renderer.h"

#include "gpu/gl_util.h"
#include "pipeline/error.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace vpl::gpu {

namespace {

constexpr int kVertexFloats = 14;  // position 3, normal 3, tangent 4, uv0 2, uv1 2

// Pass order for timings; the stats columns follow it.
enum Pass { kPassShadow, kPassGBuffer, kPassDirect, kPassResolve, kPassCount };
const char* const kPassNames[kPassCount] = {"shadow", "gbuffer", "direct", "resolve"};

struct GpuPrimitive {
    VertexArray vao;
    Buffer vertices, indices;
    GLsizei indexCount = 0;
    int material = -1;
};

// A light's shadow map; kept across frames and re-rendered only when the light moves.
struct ShadowMap {
    int kind = 0;  // SHADOW_2D or SHADOW_CUBE (common.glsl)
    Texture depth;        // 2D depth, or cube depth used while rendering the cube
    Texture distance;     // cube only: R32F distance to the light
    Framebuffer fbo;
    glm::mat4 clipFromWorld{1.f};
    float texelAtUnitDist = 0.f;
    bool ortho = false;
    bool valid = false;
    FrameLight renderedFor;
};

bool samePose(const FrameLight& a, const FrameLight& b) {
    return a.type == b.type && a.position == b.position && a.direction == b.direction &&
           a.outerConeRad == b.outerConeRad;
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

glm::vec3 anyPerpendicular(const glm::vec3& d) {
    return std::abs(d.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
}

}  // namespace

struct Renderer::Impl {
    const Scene& scene;
    RenderSettings settings;
    int width, height;

    std::vector<GpuPrimitive> primitives;
    std::vector<Texture> textures;  // index as Scene::textures; colour textures in sRGB
    std::vector<Texture> linearTextures;  // same images uploaded as linear (normal maps)
    VertexArray emptyVao;

    Program gbufferProgram, shadowProgram, directProgram, resolveProgram;

    Framebuffer gbufferFbo;
    Texture gPosition, gNormal, gAlbedo, gEmission, gDepth;
    Framebuffer reflectedFbo;
    Texture reflected;
    Framebuffer resolveFbo;
    Texture linearOut, displayOut;

    std::vector<ShadowMap> shadowMaps;
    std::array<Query, kPassCount> queries;

    Impl(const Scene& s, const RenderSettings& rs, int w, int h) : scene(s), settings(rs), width(w), height(h) {}

    Texture makeTarget(GLenum format) {
        Texture t = makeTexture(GL_TEXTURE_2D);
        glTextureStorage2D(t.get(), 1, format, width, height);
        glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        return t;
    }

    static Framebuffer makeFbo() {
        GLuint id = 0;
        glCreateFramebuffers(1, &id);
        return Framebuffer(id);
    }

    void createTargets() {
        gPosition = makeTarget(GL_RGBA32F);
        gNormal = makeTarget(GL_RGBA16F);
        gAlbedo = makeTarget(GL_RGBA16F);
        gEmission = makeTarget(GL_RGBA16F);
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

    void uploadTextures() {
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

    void uploadGeometry() {
        for (const auto& p : scene.primitives) {
            const size_t n = p.positions.size();
            std::vector<float> v(n * kVertexFloats, 0.f);
            for (size_t i = 0; i < n; ++i) {
                float* d = &v[i * kVertexFloats];
                d[0] = p.positions[i].x, d[1] = p.positions[i].y, d[2] = p.positions[i].z;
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

    void drawScene(bool withMaterials) {
        for (const auto& g : primitives) {
            if (g.indexCount == 0) continue;
            if (withMaterials) bindMaterial(g.material);
            glBindVertexArray(g.vao.get());
            glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
        }
    }

    void bindTextureSlot(const char* prefix, int unit, const TextureRef& ref, bool linear) {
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

    void bindMaterial(int index) {
        static const Material kDefault;
        const Material& m = index >= 0 && index < int(scene.materials.size()) ? scene.materials[index] : kDefault;
        const Program& p = gbufferProgram;
        p.set("uBaseColorFactor", m.baseColorFactor);
        p.set("uEmissiveFactor", m.emissiveFactor);
        p.set("uUnlit", m.unlit ? 1 : 0);
        p.set("uAlphaMask", m.alphaMode == AlphaMode::Mask ? 1 : 0);
        p.set("uAlphaCutoff", m.alphaCutoff);
        p.set("uNormalScale", m.normalTexture.scale);
        bindTextureSlot("BaseColor", 0, m.baseColorTexture, false);
        bindTextureSlot("Emissive", 1, m.emissiveTexture, false);
        bindTextureSlot("Normal", 2, m.normalTexture, true);
    }

    // Near and far planes that enclose the scene as seen from `eye`.
    std::pair<float, float> depthRange(const glm::vec3& eye) const {
        const float r = std::max(scene.bounds.radius(), 1e-4f);
        const float d = glm::length(scene.bounds.center() - eye);
        float farPlane = d + r * 1.01f;
        float nearPlane = std::max(d - r * 1.01f, farPlane * 1e-4f);
        return {nearPlane, farPlane};
    }

    void allocateShadow(ShadowMap& sm, int kind) {
        const int size = settings.shadowMapSize;
        sm = ShadowMap();
        sm.kind = kind;
        sm.fbo = makeFbo();
        if (kind == 1) {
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

    // Renders the light's shadow map, or keeps last frame's when the light did not move.
    void updateShadow(ShadowMap& sm, const FrameLight& light) {
        const bool wide = light.type == LightType::Point ||
                          (light.type == LightType::Spot && light.outerConeRad > glm::radians(60.f));
        const int kind = wide ? 2 : 1;
        if (sm.kind != kind) allocateShadow(sm, kind);
        if (sm.valid && samePose(sm.renderedFor, light)) return;

        const int size = settings.shadowMapSize;
        glViewport(0, 0, size, size);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        shadowProgram.use();
        if (kind == 1) {
            glm::mat4 view, proj;
            if (light.type == LightType::Directional) {
                const float r = std::max(scene.bounds.radius(), 1e-4f) * 1.01f;
                const glm::vec3 c = scene.bounds.center();
                view = glm::lookAt(c - light.direction * r * 2.f, c, anyPerpendicular(light.direction));
                proj = glm::ortho(-r, r, -r, r, r * 0.5f, r * 3.5f);
                sm.texelAtUnitDist = 2.f * r / float(size);
                sm.ortho = true;
            } else {
                const float fov = std::min(2.f * light.outerConeRad + glm::radians(4.f), glm::radians(150.f));
                auto [n, f] = depthRange(light.position);
                view = glm::lookAt(light.position, light.position + light.direction, anyPerpendicular(light.direction));
                proj = glm::perspective(fov, 1.f, n, f);
                sm.texelAtUnitDist = 2.f * std::tan(fov * 0.5f) / float(size);
                sm.ortho = false;
            }
            sm.clipFromWorld = proj * view;
            glBindFramebuffer(GL_FRAMEBUFFER, sm.fbo.get());
            glClear(GL_DEPTH_BUFFER_BIT);
            glEnable(GL_POLYGON_OFFSET_FILL);
            glPolygonOffset(1.5f, 2.f);
            shadowProgram.set("uClipFromWorld", sm.clipFromWorld);
            shadowProgram.set("uWriteDistance", 0);
            drawScene(false);
            glDisable(GL_POLYGON_OFFSET_FILL);
        } else {
            static const glm::vec3 kTargets[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
            static const glm::vec3 kUps[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
            auto [n, f] = depthRange(light.position);
            n = std::min(n, f * 1e-3f);  // faces look in every direction
            const glm::mat4 proj = glm::perspective(glm::radians(90.f), 1.f, n, f);
            shadowProgram.set("uLightPos", light.position);
            shadowProgram.set("uWriteDistance", 1);
            for (int face = 0; face < 6; ++face) {
                glNamedFramebufferTextureLayer(sm.fbo.get(), GL_COLOR_ATTACHMENT0, sm.distance.get(), 0, face);
                glNamedFramebufferTextureLayer(sm.fbo.get(), GL_DEPTH_ATTACHMENT, sm.depth.get(), 0, face);
                checkFramebuffer(sm.fbo.get(), "a cube shadow map");
                glBindFramebuffer(GL_FRAMEBUFFER, sm.fbo.get());
                const float far = 3.4e38f;
                glClearNamedFramebufferfv(sm.fbo.get(), GL_COLOR, 0, &far);
                glClear(GL_DEPTH_BUFFER_BIT);
                const glm::mat4 view = glm::lookAt(light.position, light.position + kTargets[face], kUps[face]);
                shadowProgram.set("uClipFromWorld", proj * view);
                drawScene(false);
            }
            sm.texelAtUnitDist = 2.f / float(size);
            sm.ortho = false;
        }
        sm.valid = true;
        sm.renderedFor = light;
    }

    void begin(Pass p) { glBeginQuery(GL_TIME_ELAPSED, queries[p].get()); }
    void end() { glEndQuery(GL_TIME_ELAPSED); }

    RenderedFrame render(const FrameSetup& frame) {
        const auto t0 = std::chrono::steady_clock::now();
        glDisable(GL_CULL_FACE);
        glDisable(GL_BLEND);

        // Shadow maps for every light that casts onto the scene.
        shadowMaps.resize(frame.lights.size());
        begin(kPassShadow);
        for (size_t i = 0; i < frame.lights.size(); ++i)
            if (frame.lights[i].intensity > 0.f) updateShadow(shadowMaps[i], frame.lights[i]);
        end();

        // G-buffer.
        begin(kPassGBuffer);
        glViewport(0, 0, width, height);
        glBindFramebuffer(GL_FRAMEBUFFER, gbufferFbo.get());
        const float zero[4] = {0, 0, 0, 0};
        for (int a = 0; a < 4; ++a) glClearBufferfv(GL_COLOR, a, zero);
        glClear(GL_DEPTH_BUFFER_BIT);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        gbufferProgram.use();
        gbufferProgram.set("uClipFromWorld", frame.camera.clipFromView * frame.camera.viewFromWorld);
        gbufferProgram.set("uCameraPos", frame.camera.position);
        gbufferProgram.set("uBaseColorTex", 0);
        gbufferProgram.set("uEmissiveTex", 1);
        gbufferProgram.set("uNormalTex", 2);
        drawScene(true);
        end();

        // Direct light, one additive full-screen pass per light.
        begin(kPassDirect);
        glDisable(GL_DEPTH_TEST);
        glBindFramebuffer(GL_FRAMEBUFFER, reflectedFbo.get());
        glClearBufferfv(GL_COLOR, 0, zero);
        glEnable(GL_BLEND);
        glBlendFunc(GL_ONE, GL_ONE);
        glBindVertexArray(emptyVao.get());
        directProgram.use();
        directProgram.set("uGPosition", 0);
        directProgram.set("uGNormal", 1);
        directProgram.set("uGAlbedo", 2);
        directProgram.set("uShadow2D", 3);
        directProgram.set("uShadowCube", 4);
        directProgram.set("uFilterRadius", settings.shadowFilterRadius);
        glBindTextureUnit(0, gPosition.get());
        glBindTextureUnit(1, gNormal.get());
        glBindTextureUnit(2, gAlbedo.get());
        for (size_t i = 0; i < frame.lights.size(); ++i) {
            const FrameLight& l = frame.lights[i];
            if (l.intensity <= 0.f) continue;
            const ShadowMap& sm = shadowMaps[i];
            directProgram.set("uLightType", l.type == LightType::Point ? 0 : l.type == LightType::Spot ? 1 : 2);
            directProgram.set("uLightPos", l.position);
            directProgram.set("uLightDir", l.direction);
            directProgram.set("uLightRadiantColor", l.color * l.intensity);
            directProgram.set("uLightRange", l.range);
            // glTF's spot falloff: scale = 1/max(1e-3, cos(inner) - cos(outer)), offset = -cos(outer) * scale.
            const float scale = 1.f / std::max(1e-3f, std::cos(l.innerConeRad) - std::cos(l.outerConeRad));
            directProgram.set("uSpotScale", scale);
            directProgram.set("uSpotOffset", -std::cos(l.outerConeRad) * scale);
            directProgram.set("uShadowKind", sm.kind);
            directProgram.set("uShadowClipFromWorld", sm.clipFromWorld);
            directProgram.set("uShadowTexelAtUnitDist", sm.texelAtUnitDist);
            directProgram.set("uShadowOrtho", sm.ortho ? 1 : 0);
            glBindTextureUnit(3, sm.kind == 1 ? sm.depth.get() : 0);
            glBindTextureUnit(4, sm.kind == 2 ? sm.distance.get() : 0);
            glDrawArrays(GL_TRIANGLES, 0, 3);
        }
        glDisable(GL_BLEND);
        end();

        // Resolve: emission, background, exposure, tone mapping.
        begin(kPassResolve);
        glBindFramebuffer(GL_FRAMEBUFFER, resolveFbo.get());
        resolveProgram.use();
        resolveProgram.set("uReflected", 0);
        resolveProgram.set("uGPosition", 1);
        resolveProgram.set("uGEmission", 2);
        resolveProgram.set("uBackground", settings.background);
        resolveProgram.set("uExposure", std::exp2(settings.exposureEv));
        resolveProgram.set("uToneMap", int(settings.toneMap));
        glBindTextureUnit(0, reflected.get());
        glBindTextureUnit(1, gPosition.get());
        glBindTextureUnit(2, gEmission.get());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        end();

        RenderedFrame out;
        out.width = width;
        out.height = height;
        std::vector<float> rgba(size_t(width) * height * 4);
        std::vector<std::uint8_t> display(size_t(width) * height * 4);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glNamedFramebufferReadBuffer(resolveFbo.get(), GL_COLOR_ATTACHMENT0);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo.get());
        glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, rgba.data());
        glNamedFramebufferReadBuffer(resolveFbo.get(), GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, display.data());
        checkGlError("rendering a frame");

        // GL's rows run bottom-up; files run top-down.
        out.linearRgb.resize(size_t(width) * height * 3);
        out.displayRgba8.resize(display.size());
        for (int y = 0; y < height; ++y) {
            const int src = height - 1 - y;
            for (int x = 0; x < width; ++x) {
                for (int c = 0; c < 3; ++c)
                    out.linearRgb[(size_t(y) * width + x) * 3 + c] = rgba[(size_t(src) * width + x) * 4 + c];
            }
            std::copy_n(&display[size_t(src) * width * 4], size_t(width) * 4, &out.displayRgba8[size_t(y) * width * 4]);
        }
        for (int p = 0; p < kPassCount; ++p) {
            GLuint64 ns = 0;
            glGetQueryObjectui64v(queries[p].get(), GL_QUERY_RESULT, &ns);
            out.passMs.emplace_back(kPassNames[p], double(ns) * 1e-6);
        }
        out.frameMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        return out;
    }
};

Renderer::Renderer(const Scene& scene, const RenderSettings& settings, int width, int height)
    : impl_(std::make_unique<Impl>(scene, settings, width, height)) {
    if (settings.mode != RenderMode::Direct)
        throw InputError(SourceLoc{"--mode"}, std::string("mode '") + toString(settings.mode) +
                                                   "' is not available yet: this build renders direct light only "
                                                   "(use --mode direct)");
    Impl& m = *impl_;
    m.gbufferProgram = Program("gbuffer.vert.glsl", "gbuffer.frag.glsl");
    m.shadowProgram = Program("shadow.vert.glsl", "shadow.frag.glsl");
    m.directProgram = Program("fullscreen.vert.glsl", "direct_light.frag.glsl");
    m.resolveProgram = Program("fullscreen.vert.glsl", "resolve.frag.glsl");
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    m.emptyVao = VertexArray(vao);
    for (auto& q : m.queries) {
        GLuint id = 0;
        glCreateQueries(GL_TIME_ELAPSED, 1, &id);
        q = Query(id);
    }
    m.createTargets();
    m.uploadTextures();
    m.uploadGeometry();
}

Renderer::~Renderer() = default;

std::vector<float> Renderer::readWorldPositions() const {
    const int w = impl_->width, h = impl_->height;
    std::vector<float> raw(size_t(w) * h * 4), out(raw.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(impl_->gPosition.get(), 0, GL_RGBA, GL_FLOAT, GLsizei(raw.size() * sizeof(float)), raw.data());
    for (int y = 0; y < h; ++y)
        std::copy_n(&raw[size_t(h - 1 - y) * w * 4], size_t(w) * 4, &out[size_t(y) * w * 4]);
    return out;
}

RenderedFrame Renderer::render(const FrameSetup& frame) { return impl_->render(frame); }

std::vector<std::string> Renderer::passNames() { return {kPassNames, kPassNames + kPassCount}; }

}  // namespace vpl::gpu
