#include "gpu/scene_gpu.h"

#include "gpu/render_targets.h"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vpl::gpu {

SceneGpu::SceneGpu(const Scene& scene, const glm::dvec3& origin) : scene_(scene), origin_(origin) {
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
        std::vector<glm::vec3> drawn(n);  // the positions the GPU gets, for the clusters' bounds
        for (size_t i = 0; i < n; ++i)
            drawn[i] = glm::vec3(glm::dvec3(p.positions[i]) - origin);  // exact: origin is on a coarse grid
        const std::vector<float> v = interleaved(p, drawn, p.normals, p.tangents);
        GpuPrimitive g;
        GLuint ids[3];
        glCreateBuffers(3, ids);
        g.vertices = Buffer(ids[0]);
        g.indices = Buffer(ids[1]);
        g.clusterIndices = Buffer(ids[2]);
        // A skinned or morphed primitive's vertices are written again as it deforms (setPose).
        glNamedBufferStorage(g.vertices.get(), GLsizeiptr(std::max<size_t>(v.size(), 1) * sizeof(float)),
                             v.empty() ? nullptr : v.data(), p.deforms() ? GL_DYNAMIC_STORAGE_BIT : 0);
        // COLOR_0 in a buffer of its own, only where the primitive has it (uVertexColors).
        if (p.colors.size() == n && n > 0) {
            GLuint id = 0;
            glCreateBuffers(1, &id);
            g.colors = Buffer(id);
            glNamedBufferStorage(id, GLsizeiptr(n * sizeof(glm::vec4)), p.colors.data(), 0);
        }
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
            if (g.colors.get()) {
                glVertexArrayVertexBuffer(vao, 1, g.colors.get(), 0, sizeof(glm::vec4));
                glEnableVertexArrayAttrib(vao, kColorAttribute);
                glVertexArrayAttribFormat(vao, kColorAttribute, 4, GL_FLOAT, GL_FALSE, 0);
                glVertexArrayAttribBinding(vao, kColorAttribute, 1);
            }
            return VertexArray(vao);
        };
        g.vao = makeVao(g.indices);
        g.clusterVao = makeVao(g.clusterIndices);
        g.indexCount = GLsizei(p.indices.size());
        g.material = p.material;
        hasBlend_ = hasBlend_ || (g.indexCount > 0 && isBlend(g));
        primitives_.push_back(std::move(g));
    }
    checkGlError("geometry upload");
}

std::vector<float> SceneGpu::interleaved(const Primitive& p, const std::vector<glm::vec3>& positions,
                                         const std::vector<glm::vec3>& normals, const std::vector<glm::vec4>& tangents) {
    const size_t n = positions.size();
    std::vector<float> v(n * kVertexFloats, 0.f);
    for (size_t i = 0; i < n; ++i) {
        float* d = &v[i * kVertexFloats];
        d[0] = positions[i].x, d[1] = positions[i].y, d[2] = positions[i].z;
        if (i < normals.size()) d[3] = normals[i].x, d[4] = normals[i].y, d[5] = normals[i].z;
        if (i < tangents.size()) d[6] = tangents[i].x, d[7] = tangents[i].y, d[8] = tangents[i].z, d[9] = tangents[i].w;
        if (i < p.uv0.size()) d[10] = p.uv0[i].x, d[11] = p.uv0[i].y;
        if (i < p.uv1.size()) d[12] = p.uv1[i].x, d[13] = p.uv1[i].y;
    }
    return v;
}

void SceneGpu::setPose(const GeometryPose& pose) {
    const std::vector<glm::mat4>& motion = pose.motion;
    if (!motion.empty() && motion.size() != primitives_.size())
        throw std::invalid_argument("SceneGpu::setPose: " + std::to_string(motion.size()) + " motions for " +
                                    std::to_string(primitives_.size()) + " primitives");
    motion_ = motion;
    motionNormal_.resize(motion.size());
    for (std::size_t i = 0; i < motion.size(); ++i) motionNormal_[i] = glm::inverseTranspose(glm::mat3(motion[i]));
    if (pose.skinning == skinning_ && pose.morphWeights == morphWeights_) return;
    // The skinned and morphed primitives deformed on the CPU (pipeline/motion.h
    // deformVertices) and written into their vertex buffers: in render space, as
    // the joint matrices are; an unskinned primitive's bind shape is in world
    // space, so its positions are moved by -origin as the upload's were. One
    // the pose leaves undeformed gets its rest shape back if it was deformed.
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec4> tangents;
    for (std::size_t i = 0; i < primitives_.size(); ++i) {
        const Primitive& p = scene_.primitives[i];
        if (!p.deforms() || primitives_[i].indexCount == 0) continue;
        const bool skinned = p.skin >= 0 && std::size_t(p.skin) < pose.skinning.size();
        const bool morphed = i < pose.morphWeights.size() && !pose.morphWeights[i].empty();
        if (skinned || morphed) {
            deformVertices(p, morphed ? pose.morphWeights[i] : std::vector<float>{},
                           skinned ? pose.skinning[std::size_t(p.skin)] : std::vector<glm::mat4>{}, positions, normals,
                           tangents);
            if (!skinned)
                for (auto& v : positions) v = glm::vec3(glm::dvec3(v) - origin_);
        } else if (deformedBuffers_.count(i)) {
            positions = p.positions;
            for (auto& v : positions) v = glm::vec3(glm::dvec3(v) - origin_);
            normals = p.normals;
            tangents = p.tangents;
        } else {
            continue;
        }
        if (skinned || morphed) deformedBuffers_.insert(i);
        else deformedBuffers_.erase(i);
        const std::vector<float> v = interleaved(p, positions, normals, tangents);
        glNamedBufferSubData(primitives_[i].vertices.get(), 0, GLsizeiptr(v.size() * sizeof(float)), v.data());
    }
    skinning_ = pose.skinning;
    morphWeights_ = pose.morphWeights;
    checkGlError("deformed vertex upload");
}

void SceneGpu::applyMotion(const Program& p, std::size_t index) const {
    const bool moved = index < motion_.size() && motion_[index] != glm::mat4(1.f);
    p.set("uMoved", moved ? 1 : 0);
    if (!moved) return;
    p.set("uMotion", motion_[index]);
    p.set("uMotionNormal", motionNormal_[index]);
}

void SceneGpu::drawWithMaterials(const Program& p, Layer layer) const {
    glCullFace(GL_BACK);
    for (std::size_t i = 0; i < primitives_.size(); ++i) {
        const GpuPrimitive& g = primitives_[i];
        if (g.indexCount == 0 || isBlend(g) != (layer == Layer::Blend)) continue;
        applyMotion(p, i);
        const Material& m = materialAt(g.material);
        // glTF's front faces wind counter-clockwise (the loader keeps them so under mirroring transforms).
        if (m.doubleSided) glDisable(GL_CULL_FACE);
        else glEnable(GL_CULL_FACE);
        bindBaseColor(p, m);
        p.set("uVertexColors", g.colors.get() ? 1 : 0);
        p.set("uEmissiveFactor", m.emissiveFactor);
        p.set("uUnlit", m.unlit ? 1 : 0);
        p.set("uShadowCatcher", m.shadowCatcher ? 1 : 0);
        p.set("uNormalScale", m.normalTexture.scale);
        bindTextureSlot(p, "Emissive", 1, m.emissiveTexture, false);
        bindTextureSlot(p, "Normal", 2, m.normalTexture, true);
        glBindVertexArray(g.vao.get());
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_CULL_FACE);
}

void SceneGpu::drawWithBaseColor(const Program& p) const {
    for (std::size_t i = 0; i < primitives_.size(); ++i) {
        const GpuPrimitive& g = primitives_[i];
        if (g.indexCount == 0 || isBlend(g)) continue;
        applyMotion(p, i);
        const Material& m = materialAt(g.material);
        bindBaseColor(p, m);
        p.set("uVertexColors", g.colors.get() ? 1 : 0);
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
    // A moved or deformed primitive is drawn whole: its clusters' bounds are the rest pose's.
    const auto viewFor = [&](std::size_t i) {
        const bool moved = (i < motion_.size() && motion_[i] != glm::mat4(1.f)) || deformedBuffers_.count(i) > 0;
        return moved ? nullptr : view;
    };
    for (std::size_t i = 0; i < primitives_.size(); ++i) {
        const GpuPrimitive& g = primitives_[i];
        if (g.indexCount == 0 || isBlend(g)) continue;
        if (materialAt(g.material).alphaMode == AlphaMode::Mask) {
            anyMasked = true;
            continue;
        }
        applyMotion(p.opaque, i);
        drawCasters(g, viewFor(i));
    }
    if (!anyMasked) return;
    p.masked.use();
    for (std::size_t i = 0; i < primitives_.size(); ++i) {
        const GpuPrimitive& g = primitives_[i];
        const Material& m = materialAt(g.material);
        if (g.indexCount == 0 || m.alphaMode != AlphaMode::Mask) continue;
        bindBaseColor(p.masked, m);
        p.masked.set("uVertexColors", g.colors.get() ? 1 : 0);
        applyMotion(p.masked, i);
        drawCasters(g, viewFor(i));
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
