#include "gpu/renderer.h"

#include "gpu/gl_util.h"
#include "pipeline/error.h"
#include "pipeline/vpl.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace vpl::gpu {

namespace {

constexpr int kVertexFloats = 14;  // position 3, normal 3, tangent 4, uv0 2, uv1 2

// Pass order for timings; the stats columns follow it. Validation runs on the
// CPU (wall time); every other pass is timed on the GPU.
enum Pass { kPassShadow, kPassRsm, kPassValidation, kPassVplShadow, kPassGBuffer, kPassDirect, kPassIndirect,
            kPassResolve, kPassCount };
const char* const kPassNames[kPassCount] = {"shadow", "rsm", "validation", "vpl_shadow", "gbuffer", "direct",
                                            "indirect", "resolve"};

// One VPL as the shaders read it (gpu/shaders/vpl_common.glsl, std430).
struct GpuVpl {
    glm::vec4 positionLayer;
    glm::vec4 normal;
    glm::vec4 flux;
    glm::vec4 tangent;
    glm::vec4 bitangent;
};
static_assert(sizeof(GpuVpl) == 80, "GpuVpl must match vpl_common.glsl's std430 layout");

// The views a light is rendered from: one perspective or orthographic view,
// or six cube faces for point lights and spots too wide for one frustum.
struct LightViews {
    std::vector<glm::mat4> clipFromWorld;
    std::vector<glm::vec3> axis;   // forward axis per view
    bool cube = false;
    bool ortho = false;
    float texelAtUnitDist = 0.f;   // per texel of `size`; ortho: absolute
    float planeTexelArea = 0.f;    // area of one texel on the plane at distance 1 (ortho: world area)
};

// Orthonormal frame (tangent, bitangent) around a VPL normal; the shadow-map
// faces are rendered in it and vpl_common.glsl samples in it.
void vplFrame(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    const glm::vec3 a = std::abs(n.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    t = glm::normalize(glm::cross(a, n));
    b = glm::cross(n, t);
}

constexpr glm::vec3 kCubeTargets[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
constexpr glm::vec3 kCubeUps[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};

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
    // Two GL_TIMESTAMP queries per pass (start, end): llvmpipe reports a bogus
    // GL_TIME_ELAPSED for the first pass of a context.
    std::array<Query, 2 * kPassCount> queries;

    // Indirect light.
    Program rsmProgram, vplShadowProgram, gatherProgram, tiledProgram;
    Framebuffer rsmFbo;
    Texture rsmPosition, rsmNormal, rsmFlux, rsmDepth;  // 2D arrays, one layer per light view
    Framebuffer vplShadowFbo;
    Texture vplShadow;  // 2D array of 3x2-face atlases, one layer per shadowed VPL
    int vplShadowLayers = 0;
    Buffer vplBuffer;
    std::size_t vplBufferCapacity = 0;
    std::unique_ptr<VplPool> pool;
    FrameLight lastPrimary;
    bool hasLastPrimary = false;
    int framesRendered = 0;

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
        const int size = settings.shadowMapSize;
        const LightViews views = lightViews(light, size);
        const int kind = views.cube ? 2 : 1;
        if (sm.kind != kind) allocateShadow(sm, kind);
        if (sm.valid && samePose(sm.renderedFor, light)) return;

        glViewport(0, 0, size, size);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        shadowProgram.use();
        if (kind == 1) {
            sm.clipFromWorld = views.clipFromWorld[0];
            glBindFramebuffer(GL_FRAMEBUFFER, sm.fbo.get());
            glClear(GL_DEPTH_BUFFER_BIT);
            glEnable(GL_POLYGON_OFFSET_FILL);
            glPolygonOffset(1.5f, 2.f);
            shadowProgram.set("uClipFromWorld", sm.clipFromWorld);
            shadowProgram.set("uWriteDistance", 0);
            drawScene(false);
            glDisable(GL_POLYGON_OFFSET_FILL);
        } else {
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
                shadowProgram.set("uClipFromWorld", views.clipFromWorld[face]);
                drawScene(false);
            }
        }
        sm.texelAtUnitDist = views.texelAtUnitDist;
        sm.ortho = views.ortho;
        sm.valid = true;
        sm.renderedFor = light;
    }

    LightViews lightViews(const FrameLight& light, int size) const {
        LightViews v;
        const bool wide = light.type == LightType::Point ||
                          (light.type == LightType::Spot && light.outerConeRad > glm::radians(60.f));
        if (light.type == LightType::Directional) {
            const float r = std::max(scene.bounds.radius(), 1e-4f) * 1.01f;
            const glm::vec3 c = scene.bounds.center();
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

    void setLightUniforms(const Program& p, const FrameLight& l) const {
        p.set("uLightType", l.type == LightType::Point ? 0 : l.type == LightType::Spot ? 1 : 2);
        p.set("uLightPos", l.position);
        p.set("uLightDir", l.direction);
        p.set("uLightRadiantColor", l.color * l.intensity);
        p.set("uLightRange", l.range);
        // glTF's spot falloff: scale = 1/max(1e-3, cos(inner) - cos(outer)), offset = -cos(outer) * scale.
        const float scale = 1.f / std::max(1e-3f, std::cos(l.innerConeRad) - std::cos(l.outerConeRad));
        p.set("uSpotScale", scale);
        p.set("uSpotOffset", -std::cos(l.outerConeRad) * scale);
    }

    Texture makeArray(GLenum format, int w, int h, int layers, GLenum filter) {
        Texture t = makeTexture(GL_TEXTURE_2D_ARRAY);
        glTextureStorage3D(t.get(), 1, format, w, h, layers);
        glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, filter);
        glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, filter);
        glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        return t;
    }

    void createIndirectResources() {
        rsmProgram = Program("gbuffer.vert.glsl", "rsm.frag.glsl");
        vplShadowProgram = Program("shadow.vert.glsl", "vpl_shadow.frag.glsl");
        gatherProgram = Program("fullscreen.vert.glsl", "vpl_gather.frag.glsl");
        tiledProgram = Program("vpl_tiled.comp.glsl");
        const int r = settings.rsmSize;
        rsmPosition = makeArray(GL_RGBA32F, r, r, 6, GL_NEAREST);
        rsmNormal = makeArray(GL_RGBA16F, r, r, 6, GL_NEAREST);
        rsmFlux = makeArray(GL_RGBA32F, r, r, 6, GL_NEAREST);
        rsmDepth = makeArray(GL_DEPTH_COMPONENT32F, r, r, 6, GL_NEAREST);
        rsmFbo = makeFbo();
        const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
        glNamedFramebufferDrawBuffers(rsmFbo.get(), 3, bufs);

        // Shadowed VPLs: the pool's capacity, or every VPL in allsm mode.
        vplShadowLayers = settings.mode == RenderMode::Pooled ? settings.poolCapacity()
                          : settings.mode == RenderMode::AllSm ? settings.vplCount
                                                               : 0;
        if (vplShadowLayers > 0) {
            const int f = settings.vplShadowMapSize;
            vplShadow = makeArray(GL_DEPTH_COMPONENT32F, 3 * f, 2 * f, vplShadowLayers, GL_LINEAR);
            glTextureParameteri(vplShadow.get(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
            glTextureParameteri(vplShadow.get(), GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
            vplShadowFbo = makeFbo();
            glNamedFramebufferDrawBuffer(vplShadowFbo.get(), GL_NONE);
        }
        if (settings.mode == RenderMode::Pooled) {
            PoolSettings ps;
            ps.capacity = settings.poolCapacity();
            ps.minRemoved = settings.poolMinRemoved;
            ps.maxAdded = settings.poolMaxAdded;
            pool = std::make_unique<VplPool>(ps);
        }
        checkGlError("indirect-light resources");
    }

    // Renders the primary light's RSM and reads it back.
    RsmData renderRsm(const FrameLight& light) {
        const int size = settings.rsmSize;
        const LightViews views = lightViews(light, size);
        RsmData rsm;
        rsm.size = size;
        rsm.layers = int(views.clipFromWorld.size());
        rsm.clipFromWorld = views.clipFromWorld;
        glViewport(0, 0, size, size);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        rsmProgram.use();
        setLightUniforms(rsmProgram, light);
        rsmProgram.set("uTexelArea", views.planeTexelArea);
        rsmProgram.set("uBaseColorTex", 0);
        // bindMaterial drives the G-buffer program; the RSM needs base colour only.
        for (int layer = 0; layer < rsm.layers; ++layer) {
            glNamedFramebufferTextureLayer(rsmFbo.get(), GL_COLOR_ATTACHMENT0, rsmPosition.get(), 0, layer);
            glNamedFramebufferTextureLayer(rsmFbo.get(), GL_COLOR_ATTACHMENT1, rsmNormal.get(), 0, layer);
            glNamedFramebufferTextureLayer(rsmFbo.get(), GL_COLOR_ATTACHMENT2, rsmFlux.get(), 0, layer);
            glNamedFramebufferTextureLayer(rsmFbo.get(), GL_DEPTH_ATTACHMENT, rsmDepth.get(), 0, layer);
            checkFramebuffer(rsmFbo.get(), "the RSM");
            glBindFramebuffer(GL_FRAMEBUFFER, rsmFbo.get());
            const float zero[4] = {0, 0, 0, 0};
            for (int a = 0; a < 3; ++a) glClearBufferfv(GL_COLOR, a, zero);
            glClear(GL_DEPTH_BUFFER_BIT);
            rsmProgram.set("uClipFromWorld", views.clipFromWorld[layer]);
            rsmProgram.set("uViewAxis", views.axis[layer]);
            for (const auto& g : primitives) {
                if (g.indexCount == 0) continue;
                static const Material kDefault;
                const Material& m = g.material >= 0 && g.material < int(scene.materials.size())
                                        ? scene.materials[g.material] : kDefault;
                rsmProgram.set("uBaseColorFactor", m.baseColorFactor);
                rsmProgram.set("uUnlit", m.unlit ? 1 : 0);
                rsmProgram.set("uAlphaMask", m.alphaMode == AlphaMode::Mask ? 1 : 0);
                rsmProgram.set("uAlphaCutoff", m.alphaCutoff);
                const TextureRef& ref = m.baseColorTexture;
                const GLuint id = ref.valid() && ref.texture < int(textures.size()) ? textures[ref.texture].get() : 0;
                rsmProgram.set("uHasBaseColorTex", id ? 1 : 0);
                rsmProgram.set("uBaseColorUvSet", ref.texCoord);
                rsmProgram.set("uBaseColorUvXform", ref.uvFromTexCoord);
                glBindTextureUnit(0, id);
                glBindVertexArray(g.vao.get());
                glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
            }
        }
        const size_t layerTexels = size_t(size) * size;
        const size_t n = layerTexels * rsm.layers;
        std::vector<float> raw(n * 4);
        auto readLayers = [&](const Texture& t) {
            glGetTextureSubImage(t.get(), 0, 0, 0, 0, size, size, rsm.layers, GL_RGBA, GL_FLOAT,
                                 GLsizei(raw.size() * sizeof(float)), raw.data());
        };
        readLayers(rsmPosition);
        rsm.position.resize(n);
        for (size_t i = 0; i < n; ++i) rsm.position[i] = glm::vec4(raw[i * 4], raw[i * 4 + 1], raw[i * 4 + 2], raw[i * 4 + 3]);
        readLayers(rsmNormal);
        rsm.normal.resize(n);
        for (size_t i = 0; i < n; ++i) rsm.normal[i] = glm::vec4(raw[i * 4], raw[i * 4 + 1], raw[i * 4 + 2], 0.f);
        readLayers(rsmFlux);
        rsm.flux.resize(n);
        for (size_t i = 0; i < n; ++i) rsm.flux[i] = glm::vec3(raw[i * 4], raw[i * 4 + 1], raw[i * 4 + 2]);
        checkGlError("the RSM pass");
        return rsm;
    }

    // Renders the five hemisphere faces of a VPL's shadow atlas into `layer`.
    void renderVplShadow(const Vpl& v, int layer) {
        const int f = settings.vplShadowMapSize;
        const float far = std::max(scene.bounds.radius(), 1e-4f) * 2.02f;
        glm::vec3 t, b;
        vplFrame(v.normal, t, b);
        const glm::mat3 worldFromLocal(t, b, v.normal);
        glNamedFramebufferTextureLayer(vplShadowFbo.get(), GL_DEPTH_ATTACHMENT, vplShadow.get(), 0, layer);
        glBindFramebuffer(GL_FRAMEBUFFER, vplShadowFbo.get());
        glViewport(0, 0, 3 * f, 2 * f);
        glClear(GL_DEPTH_BUFFER_BIT);
        const glm::mat4 proj = glm::perspective(glm::radians(90.f), 1.f, far * 1e-4f, far);
        for (int face = 0; face < 5; ++face) {
            glViewport((face % 3) * f, (face / 3) * f, f, f);
            const glm::mat4 view = glm::lookAt(v.position, v.position + worldFromLocal * kCubeTargets[face],
                                               worldFromLocal * kCubeUps[face]);
            vplShadowProgram.set("uClipFromWorld", proj * view);
            drawScene(false);
        }
    }

    void beginVplShadows() {
        const float far = std::max(scene.bounds.radius(), 1e-4f) * 2.02f;
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        vplShadowProgram.use();
        vplShadowProgram.set("uFar", far);
    }

    void uploadVpls(const std::vector<GpuVpl>& vpls) {
        if (vpls.size() > vplBufferCapacity || !vplBuffer) {
            GLuint id = 0;
            glCreateBuffers(1, &id);
            vplBuffer = Buffer(id);
            vplBufferCapacity = std::max<std::size_t>(vpls.size(), 64);
            glNamedBufferStorage(id, GLsizeiptr(vplBufferCapacity * sizeof(GpuVpl)), nullptr, GL_DYNAMIC_STORAGE_BIT);
        }
        if (!vpls.empty())
            glNamedBufferSubData(vplBuffer.get(), 0, GLsizeiptr(vpls.size() * sizeof(GpuVpl)), vpls.data());
    }

    static GpuVpl toGpu(const Vpl& v, int layer) {
        glm::vec3 t, b;
        vplFrame(v.normal, t, b);
        return {glm::vec4(v.position, float(layer)), glm::vec4(v.normal, 0), glm::vec4(v.flux, 0), glm::vec4(t, 0),
                glm::vec4(b, 0)};
    }

    void setGatherUniforms(const Program& p, int count) const {
        const float clamp = settings.indirectClamp * std::max(scene.bounds.radius(), 1e-4f);
        p.set("uVplCount", count);
        p.set("uClampDistSq", clamp * clamp);
        p.set("uVplShadowFar", std::max(scene.bounds.radius(), 1e-4f) * 2.02f);
        p.set("uVplFaceSize", settings.vplShadowMapSize);
        p.set("uGPosition", 0);
        p.set("uGNormal", 1);
        p.set("uGAlbedo", 2);
        p.set("uVplShadow", 3);
    }

    // Adds albedo/pi * VPL irradiance to the reflected-light buffer.
    void gatherIndirect(int count) {
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, vplBuffer.get());
        glBindTextureUnit(0, gPosition.get());
        glBindTextureUnit(1, gNormal.get());
        glBindTextureUnit(2, gAlbedo.get());
        glBindTextureUnit(3, vplShadow ? vplShadow.get() : 0);
        if (settings.tiled) {
            setGatherUniforms(tiledProgram, count);
            tiledProgram.set("uSize", glm::ivec2(width, height));
            tiledProgram.use();
            glBindImageTexture(0, reflected.get(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
            glDispatchCompute(GLuint((width + 15) / 16), GLuint((height + 15) / 16), 1);
            glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        } else {
            setGatherUniforms(gatherProgram, count);
            glBindFramebuffer(GL_FRAMEBUFFER, reflectedFbo.get());
            glViewport(0, 0, width, height);
            glDisable(GL_DEPTH_TEST);
            glEnable(GL_BLEND);
            glBlendFunc(GL_ONE, GL_ONE);
            glBindVertexArray(emptyVao.get());
            gatherProgram.use();
            glDrawArrays(GL_TRIANGLES, 0, 3);
            glDisable(GL_BLEND);
        }
    }

    // What the pool did this frame, for the statistics.
    struct IndirectStats {
        int poolSize = 0, added = 0, removedOccluded = 0, removedAged = 0, shadowMaps = 0, unpooled = 0;
        double meanAge = 0, maxAge = 0, totalFlux = 0;
        double validationMs = 0;
    };

    IndirectStats renderIndirectSources(const FrameSetup& frame) {
        IndirectStats st;
        const FrameLight* primary = nullptr;
        for (const auto& l : frame.lights)
            if (l.intensity > 0.f) { primary = &l; break; }
        std::vector<GpuVpl> gpu;
        if (primary) {
            begin(kPassRsm);
            const RsmData rsm = renderRsm(*primary);
            end();
            const std::uint64_t seed = settings.seed;
            if (settings.mode == RenderMode::Rsm) {
                for (const auto& v : sampleVpls(rsm, settings.vplCount, seed)) gpu.push_back(toGpu(v, -1));
                st.unpooled = int(gpu.size());
            } else if (settings.mode == RenderMode::AllSm) {
                const auto vpls = sampleVpls(rsm, settings.vplCount, seed);
                begin(kPassVplShadow);
                beginVplShadows();
                for (size_t i = 0; i < vpls.size(); ++i) {
                    renderVplShadow(vpls[i], int(i));
                    gpu.push_back(toGpu(vpls[i], int(i)));
                }
                end();
                st.shadowMaps = int(vpls.size());
            } else {
                const auto t0 = std::chrono::steady_clock::now();
                const bool moved = !hasLastPrimary || !samePose(lastPrimary, *primary) ||
                                   lastPrimary.intensity != primary->intensity || lastPrimary.color != primary->color;
                // Also makes every pooled VPL's texel current, for the pool's duplicate check.
                const std::vector<bool> valid = validatePool(rsm, pool->vpls());
                // Fresh candidates differ from frame to frame so the pool can refresh.
                const auto candidates = sampleVpls(rsm, pool->settings().capacity, seed + 0x9e3779b97f4a7c15ull * std::uint64_t(framesRendered + 1));
                const PoolFrameReport report = pool->update(valid, candidates, moved);
                std::vector<int> texelOf;
                for (const auto& p : pool->vpls()) texelOf.push_back(rsmTexelOf(rsm, p.vpl.position, p.vpl.normal));
                const auto holes = reweightPool(rsm, pool->vpls(), texelOf, settings.reweightCells);
                const auto unpooled = sampleVpls(rsm, settings.unpooledVpls, seed, holes);
                st.validationMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                begin(kPassVplShadow);
                beginVplShadows();
                for (int slot : report.addedSlots)
                    for (const auto& p : pool->vpls())
                        if (p.slot == slot) renderVplShadow(p.vpl, slot);
                end();
                for (const auto& p : pool->vpls()) gpu.push_back(toGpu(p.vpl, p.slot));
                for (const auto& v : unpooled) gpu.push_back(toGpu(v, -1));
                st.poolSize = report.size;
                st.added = int(report.addedSlots.size());
                st.shadowMaps = st.added;
                st.removedOccluded = report.removedOccluded;
                st.removedAged = report.removedAged;
                st.unpooled = int(unpooled.size());
                st.meanAge = report.meanAge;
                st.maxAge = report.maxAge;
            }
            lastPrimary = *primary;
            hasLastPrimary = true;
        }
        for (const auto& v : gpu) st.totalFlux += 0.2126 * v.flux.x + 0.7152 * v.flux.y + 0.0722 * v.flux.z;
        uploadVpls(gpu);
        vplCountThisFrame = int(gpu.size());
        return st;
    }
    int vplCountThisFrame = 0;

    std::array<bool, kPassCount> passUsed{};
    Pass openPass = kPassCount;
    void begin(Pass p) {
        passUsed[p] = true;
        openPass = p;
        glQueryCounter(queries[2 * p].get(), GL_TIMESTAMP);
    }
    void end() { glQueryCounter(queries[2 * openPass + 1].get(), GL_TIMESTAMP); }

    RenderedFrame render(const FrameSetup& frame) {
        const auto t0 = std::chrono::steady_clock::now();
        glDisable(GL_CULL_FACE);
        glDisable(GL_BLEND);
        passUsed.fill(false);

        // Shadow maps for every light that casts onto the scene.
        shadowMaps.resize(frame.lights.size());
        begin(kPassShadow);
        for (size_t i = 0; i < frame.lights.size(); ++i)
            if (frame.lights[i].intensity > 0.f) updateShadow(shadowMaps[i], frame.lights[i]);
        end();

        IndirectStats indirect;
        if (settings.mode != RenderMode::Direct) indirect = renderIndirectSources(frame);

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
            setLightUniforms(directProgram, l);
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

        if (settings.mode != RenderMode::Direct && vplCountThisFrame > 0) {
            begin(kPassIndirect);
            gatherIndirect(vplCountThisFrame);
            end();
        }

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
            GLuint64 t0 = 0, t1 = 0;
            if (passUsed[p]) {
                glGetQueryObjectui64v(queries[2 * p].get(), GL_QUERY_RESULT, &t0);
                glGetQueryObjectui64v(queries[2 * p + 1].get(), GL_QUERY_RESULT, &t1);
            }
            const double gpuMs = t1 > t0 ? double(t1 - t0) * 1e-6 : 0.0;
            out.passMs.emplace_back(kPassNames[p], p == kPassValidation ? indirect.validationMs : gpuMs);
        }
        out.poolSize = indirect.poolSize;
        out.vplAdded = indirect.added;
        out.vplRemovedOccluded = indirect.removedOccluded;
        out.vplRemovedAged = indirect.removedAged;
        out.shadowMapsRendered = indirect.shadowMaps;
        out.unpooledVpls = indirect.unpooled;
        out.meanVplAge = indirect.meanAge;
        out.maxVplAge = indirect.maxAge;
        out.totalVplFlux = indirect.totalFlux;
        ++framesRendered;
        out.frameMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        return out;
    }
};

Renderer::Renderer(const Scene& scene, const RenderSettings& settings, int width, int height)
    : impl_(std::make_unique<Impl>(scene, settings, width, height)) {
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
        glCreateQueries(GL_TIMESTAMP, 1, &id);
        q = Query(id);
    }
    m.createTargets();
    m.uploadTextures();
    m.uploadGeometry();
    if (settings.mode != RenderMode::Direct) m.createIndirectResources();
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
