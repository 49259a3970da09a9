// VPL shadow-map faces drawn with only the caster clusters their frustum may
// see (SceneGpu::drawShadowCasters with a view, pipeline/caster_clusters.h)
// hold the same depth, texel for texel, as faces drawn with every caster in the
// scene's own triangle order. Faces look from points on the surfaces along
// their normals and the atlas's side directions, as renderVplShadow's do, on
// the generated textured relic room (opaque and alpha-masked casters) and on
// the statue scan (31,514 triangles) where the shared scenes are present.
#include "gpu/gl_util.h"
#include "gpu/render_targets.h"
#include "gpu/scene_gpu.h"
#include "io/scene_source.h"
#include "pipeline/caster_clusters.h"
#include "gl_fixture.h"
#include "test_util.h"

#include <glm/gtc/matrix_transform.hpp>

#include <random>

using namespace vpl;

namespace {

constexpr int kFace = 64;

struct FaceTarget {
    gpu::Texture depth;
    gpu::Framebuffer fbo;
    FaceTarget() {
        depth = gpu::makeTexture(GL_TEXTURE_2D);
        glTextureStorage2D(depth.get(), 1, GL_DEPTH_COMPONENT32F, kFace, kFace);
        GLuint id = 0;
        glCreateFramebuffers(1, &id);
        fbo = gpu::Framebuffer(id);
        glNamedFramebufferTexture(fbo.get(), GL_DEPTH_ATTACHMENT, depth.get(), 0);
        glNamedFramebufferDrawBuffer(fbo.get(), GL_NONE);
    }
};

std::vector<float> drawFace(const gpu::SceneGpu& sg, const gpu::CasterPrograms& p, const FaceTarget& t,
                            const glm::mat4& clipFromWorld, const Frustum* view) {
    glBindFramebuffer(GL_FRAMEBUFFER, t.fbo.get());
    glViewport(0, 0, kFace, kFace);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClear(GL_DEPTH_BUFFER_BIT);
    p.opaque.use();
    p.set("uClipFromWorld", clipFromWorld);
    sg.drawShadowCasters(p, view);
    std::vector<float> depth(std::size_t(kFace) * kFace);
    glGetTextureImage(t.depth.get(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, GLsizei(depth.size() * sizeof(float)),
                      depth.data());
    return depth;
}

// Compares culled and unculled faces from `samples` surface points of `scene`;
// returns the fraction of faces' texels that some caster covers (so the test
// knows the faces were not empty).
double expectCulledFacesEqual(const Scene& scene, int samples) {
    const gpu::SceneGpu sg(scene, glm::dvec3(0));
    gpu::CasterPrograms p{gpu::Program("shadow.vert.glsl", "vpl_shadow.frag.glsl"),
                          gpu::Program("shadow_masked.vert.glsl", "vpl_shadow_masked.frag.glsl")};
    const float far = 2.02f * glm::length(scene.bounds.max - scene.bounds.min);
    p.set("uFar", far);
    const FaceTarget target;
    std::mt19937 rng(7);
    const glm::mat4 proj = glm::perspective(glm::radians(90.f), 1.f, far * 1e-4f, far);
    const glm::vec3 targets[5] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    const glm::vec3 ups[5] = {{0, 1, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, -1}, {0, 0, 1}};
    std::size_t covered = 0, texels = 0;
    for (int s = 0; s < samples; ++s) {
        const Primitive& prim = scene.primitives[rng() % scene.primitives.size()];
        if (prim.positions.empty() || prim.normals.empty()) continue;
        const std::size_t v = rng() % prim.positions.size();
        const glm::vec3 n = glm::normalize(prim.normals[v]);
        const glm::vec3 eye = prim.positions[v] + n * 1e-3f;
        glm::vec3 t = glm::normalize(glm::cross(std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0), n));
        const glm::mat3 worldFromLocal(t, glm::cross(n, t), n);
        p.set("uVplPos", eye);
        for (int face = 0; face < 5; ++face) {
            SCOPED_TRACE("sample " + std::to_string(s) + " face " + std::to_string(face));
            const glm::mat4 clip =
                proj * glm::lookAt(eye, eye + worldFromLocal * targets[face], worldFromLocal * ups[face]);
            const Frustum frustum = frustumFromClip(clip);
            const std::vector<float> all = drawFace(sg, p, target, clip, nullptr);
            const std::vector<float> culled = drawFace(sg, p, target, clip, &frustum);
            std::size_t differ = 0;
            for (std::size_t i = 0; i < all.size(); ++i) differ += all[i] != culled[i];
            EXPECT_EQ(differ, 0u) << "texels whose depth changed when the face drew only its clusters";
            for (float d : all) covered += d < 1.f;
            texels += all.size();
        }
    }
    gpu::checkGlError("caster culling test");
    return texels ? double(covered) / double(texels) : 0.0;
}

class CasterCulling : public vpltest::DefaultBackendTest<::testing::Test> {};

TEST_F(CasterCulling, TexturedRelicRoomFacesKeepTheirDepth) {
    const Scene scene = loadScene("generated:relic_room_textured");
    bool masked = false;
    for (const auto& m : scene.materials) masked |= m.alphaMode == AlphaMode::Mask;
    ASSERT_TRUE(masked) << "the scene should have an alpha-masked caster";
    EXPECT_GT(expectCulledFacesEqual(scene, 24), 0.3);
}

TEST_F(CasterCulling, StatueScanFacesKeepTheirDepth) {
    VPL_REQUIRE_SCENES(dir);
    const Scene scene = loadScene(dir + "/statue_bust_man_wreath/BustManWreath.glb");
    EXPECT_GT(expectCulledFacesEqual(scene, 12), 0.2);
}

}  // namespace
