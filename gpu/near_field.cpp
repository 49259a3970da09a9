#include "gpu/near_field.h"

#include "gpu/render_targets.h"
#include "pipeline/bvh.h"
#include "pipeline/error.h"

#include <algorithm>
#include <string>
#include <vector>

namespace vpl::gpu {

namespace {

Buffer upload(const std::vector<float>& data) {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    glNamedBufferStorage(id, GLsizeiptr(std::max<std::size_t>(data.size(), 4) * sizeof(float)),
                         data.empty() ? nullptr : data.data(), 0);
    return Buffer(id);
}

Texture view(const Buffer& b) {
    Texture t = makeTexture(GL_TEXTURE_BUFFER);
    glTextureBuffer(t.get(), GL_RGBA32F, b.get());
    return t;
}

}  // namespace

NearField::NearField(const Scene& scene, const glm::dvec3& origin) {
    program = Program("fullscreen.vert.glsl", "near_field.frag.glsl");
    std::vector<glm::vec3> corners;
    for (const auto& p : scene.primitives) {
        // BLEND surfaces occlude nothing (scene_gpu.h): not in the near field's BVH either.
        if (p.material >= 0 && std::size_t(p.material) < scene.materials.size() &&
            scene.materials[std::size_t(p.material)].alphaMode == AlphaMode::Blend)
            continue;
        for (std::size_t t = 0; t + 2 < p.indices.size(); t += 3) {
            const std::uint32_t* i = &p.indices[t];
            if (i[0] >= p.positions.size() || i[1] >= p.positions.size() || i[2] >= p.positions.size()) continue;
            for (int k = 0; k < 3; ++k) corners.emplace_back(glm::dvec3(p.positions[i[k]]) - origin);
        }
    }
    const Bvh bvh = buildBvh(corners);
    triangleCount = bvh.triangles.size();
    // The shader reads `first` and `count` as floats: exact below 2^24.
    std::vector<float> n;
    n.reserve(bvh.nodes.size() * 8);
    for (const BvhNode& b : bvh.nodes)
        n.insert(n.end(), {b.lo.x, b.lo.y, b.lo.z, float(b.first), b.hi.x, b.hi.y, b.hi.z, float(b.count)});
    std::vector<float> tri;
    tri.reserve(bvh.triangles.size() * 12);
    for (const BvhTriangle& t : bvh.triangles)
        for (const glm::vec4* v : {&t.v0, &t.e1, &t.e2}) tri.insert(tri.end(), {v->x, v->y, v->z, 0.f});
    GLint maxTexels = 0;
    glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &maxTexels);
    const std::size_t texels = std::max(n.size(), tri.size()) / 4;
    if (texels > std::size_t(maxTexels) || bvh.triangles.size() >= (std::size_t(1) << 24))
        throw RuntimeFailure("render.near_field_rays: the scene's " + std::to_string(bvh.triangles.size()) +
                             " triangles need " + std::to_string(texels) +
                             " texels of a texture buffer, more than this GL device's GL_MAX_TEXTURE_BUFFER_SIZE (" +
                             std::to_string(maxTexels) + "); set near_field_rays: 0");
    if (bvh.nodes.empty()) n.assign(8, 0.f);  // a placeholder: without triangles the pass does not run
    nodeData = upload(n);
    triangleData = upload(tri);
    nodes = view(nodeData);
    triangles = view(triangleData);
    checkGlError("the near-field BVH");
}

}  // namespace vpl::gpu
