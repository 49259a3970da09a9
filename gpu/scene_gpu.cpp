#include "gpu/scene_gpu.h"

#include "gpu/render_targets.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace vpl::gpu {

SceneGpu::SceneGpu(const Scene& scene, const glm::dvec3& origin) : scene_(scene) {
    for (const auto& tex : scene_.textures) {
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
        int index = int(&tex - scene_.textures.data());
        for (const auto& m : scene_.materials) {
            srgbUse |= m.baseColorTexture.texture == index || m.emissiveTexture.texture == index;
            linearUse |= m.normalTexture.texture == index;
        }
        textures_.push_back(srgbUse ? upload(GL_SRGB8_ALPHA8) : Texture());
        linearTextures_.push_back(linearUse ? upload(GL_RGBA8) : Texture());
    }
    checkGlError("texture upload");

    for (const auto& p : scene.primitives) {
        const size_t n = p.positions.size();
        std::vector<float> v(n * kVertexFloats, 0.f);
        std::vector<glm::vec3> drawn(n);  // the positions the GPU gets, for the clusters' bounds
        for (size_t i = 0; i < n; ++i) {
            float* d = &v[i * kVertexFloats];
            const glm::vec3 local(glm::dvec3(p.positions[i]) - origin);  // exact: origin is on a coarse grid
            drawn[i] = local;
            d[0] = local.x, d[1] = local.y, d[2] = local.z;
            if (i < p.normals.size()) d[3] = p.normals[i].x, d[4] = p.normals[i].y, d[5] = p.normals[i].z;
            if (i < p.tangents.size())
                d[6] = p.tangents[i].x, d[7] = p.tangents[i].y, d[8] = p.tangents[i].z, d[9] = p.tangents[i].w;
            if (i < p.uv0.size()) d[10] = p.uv0[i].x, d[11] = p.uv0[i].y;
            if (i < p.uv1.size()) d[12] = p.uv1[i].x, d[13] = p.uv1[i].y;
        }
        GpuPrimitive g;
        GLuint ids[3];
        glCreateBuffers(3, ids);
        g.vertices = Buffer(ids[0]);
        g.indices = Buffer(ids[1]);
        g.clusterIndices = Buffer(ids[2]);
        glNamedBufferStorage(g.vertices.get(), GLsizeiptr(std::max<size_t>(v.size(), 1) * sizeof(float)),
                             v.empty() ? nullptr : v.data(), 0);
        glNamedBufferStorage(g.indices.get(),
                             GLsizeiptr(std::max<size_t>(p.indices.size(), 1) * sizeof(std::uint32_t)),
                             p.indices.empty() ? nullptr : p.indices.data(), 0);
        ClusteredTriangles clustered = clusterTriangles(drawn, p.indices, kCasterClusterTriangles);
        glNamedBufferStorage(g.clusterIndices.get(),
                             GLsizeiptr(std::max<size_t>(clustered.indices.size(), 1) * sizeof(std::uint32_t)),
                             clustered.indices.empty() ? nullptr : clustered.indices.data(), 0);
        g.clusters = std::move(clustered.clusters);
        auto makeVao = [&](const Buffer& elements) {
            GLuint vao = 0;
            glCreateVertexArrays(1, &vao);
            glVertexArrayVertexBuffer(vao, 0, g.vertices.get(), 0, kVertexFloats * sizeof(float));
            glVertexArrayElementBuffer(vao, elements.get());
            const int sizes[5] = {3, 3, 4, 2, 2};
            const int offsets[5] = {0, 3, 6, 10, 12};
            for (int a = 0; a < 5; ++a) {
                glEnableVertexArrayAttrib(vao, a);
                glVertexArrayAttribFormat(vao, a, sizes[a], GL_FLOAT, GL_FALSE, offsets[a] * sizeof(float));
                glVertexArrayAttribBinding(vao, a, 0);
            }
            return VertexArray(vao);
        };
        g.vao = makeVao(g.indices);
        g.clusterVao = makeVao(g.clusterIndices);
        g.indexCount = GLsizei(p.indices.size());
        g.material = p.material;
        primitives_.push_back(std::move(g));
    }
    checkGlError("geometry upload");
}

void SceneGpu::drawWithMaterials(const Program& p) const {
    for (const auto& g : primitives_) {
        if (g.indexCount == 0) continue;
        const Material& m = materialAt(g.material);
        bindBaseColor(p, m);
        p.set("uEmissiveFactor", m.emissiveFactor);
        p.set("uUnlit", m.unlit ? 1 : 0);
        p.set("uNormalScale", m.normalTexture.scale);
        bindTextureSlot(p, "Emissive", 1, m.emissiveTexture, false);
        bindTextureSlot(p, "Normal", 2, m.normalTexture, true);
        glBindVertexArray(g.vao.get());
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
    }
}

void SceneGpu::drawWithBaseColor(const Program& p) const {
    for (const auto& g : primitives_) {
        if (g.indexCount == 0) continue;
        const Material& m = materialAt(g.material);
        bindBaseColor(p, m);
        p.set("uUnlit", m.unlit ? 1 : 0);
        glBindVertexArray(g.vao.get());
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
    }
}

void SceneGpu::drawCasters(const GpuPrimitive& g, const CasterView* view) const {
    if (!view) {
        glBindVertexArray(g.vao.get());
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
        return;
    }
    visibleRanges(g.clusters, *view, ranges_);
    if (ranges_.count.empty()) return;
    offsets_.clear();
    for (std::uintptr_t byte : ranges_.first) offsets_.push_back(reinterpret_cast<const void*>(byte));
    glBindVertexArray(g.clusterVao.get());
    // Index counts as GLsizei: the signed type of the same width may alias them.
    static_assert(sizeof(GLsizei) == sizeof(std::uint32_t));
    glMultiDrawElements(GL_TRIANGLES, reinterpret_cast<const GLsizei*>(ranges_.count.data()), GL_UNSIGNED_INT,
                        offsets_.data(), GLsizei(ranges_.count.size()));
}

void SceneGpu::drawShadowCasters(const CasterPrograms& p, const CasterView* view) const {
    bool anyMasked = false;
    for (const auto& g : primitives_) {
        if (g.indexCount == 0) continue;
        if (materialAt(g.material).alphaMode == AlphaMode::Mask) {
            anyMasked = true;
            continue;
        }
        drawCasters(g, view);
    }
    if (!anyMasked) return;
    p.masked.use();
    for (const auto& g : primitives_) {
        const Material& m = materialAt(g.material);
        if (g.indexCount == 0 || m.alphaMode != AlphaMode::Mask) continue;
        bindBaseColor(p.masked, m);
        drawCasters(g, view);
    }
    p.opaque.use();
}

const Material& SceneGpu::materialAt(int index) const {
    static const Material kDefault;
    return index >= 0 && index < int(scene_.materials.size()) ? scene_.materials[std::size_t(index)] : kDefault;
}

void SceneGpu::bindBaseColor(const Program& p, const Material& m) const {
    p.set("uBaseColorFactor", m.baseColorFactor);
    p.set("uAlphaMask", m.alphaMode == AlphaMode::Mask ? 1 : 0);
    p.set("uAlphaCutoff", m.alphaCutoff);
    const TextureRef& ref = m.baseColorTexture;
    const GLuint id = ref.valid() && ref.texture < int(textures_.size()) ? textures_[std::size_t(ref.texture)].get() : 0;
    p.set("uHasBaseColorTex", id ? 1 : 0);
    p.set("uBaseColorUvSet", ref.texCoord);
    p.set("uBaseColorUvXform", ref.uvFromTexCoord);
    glBindTextureUnit(0, id);
}

void SceneGpu::bindTextureSlot(const Program& p, const char* prefix, int unit, const TextureRef& ref, bool linear) const {
    const std::string pre(prefix);
    GLuint id = 0;
    if (ref.valid() && ref.texture < int(textures_.size()))
        id = (linear ? linearTextures_ : textures_)[ref.texture].get();
    p.set(("uHas" + pre + "Tex").c_str(), id ? 1 : 0);
    p.set(("u" + pre + "UvSet").c_str(), ref.texCoord);
    p.set(("u" + pre + "UvXform").c_str(), ref.uvFromTexCoord);
    glBindTextureUnit(unit, id);
}

}  // namespace vpl::gpu
