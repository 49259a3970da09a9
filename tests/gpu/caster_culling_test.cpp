// VPL shadow-map faces drawn with only the caster clusters they may show
// (SceneGpu::drawShadowCasters with a CasterView, pipeline/caster_clusters.h)
// hold the same depth as faces drawn with every caster in the scene's own
// triangle order, in every texel the gathers can read: all of them for the
// frustum alone, those above the VPL's horizon cut with it. Faces look from
// points on the surfaces along their normals and the atlas's side directions,
// as renderVplShadow's do, on the generated textured relic room (opaque and
// alpha-masked casters) and on the statue scan (31,514 triangles) where the
// shared scenes are present. Then whole frames, rendered with culling and
// without (Renderer::setCasterCulling), are the same bytes in pooled and allsm.
#include "gpu/gl_util.h"
#include "gpu/render_targets.h"
#include "gpu/renderer.h"
#include "gpu/scene_gpu.h"
#include "hard/hard_util.h"
#include "io/formats/scene_source.h"
#include "pipeline/caster_clusters.h"
#include "pipeline/frame.h"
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
                            const glm::mat4& clipFromWorld, const CasterView* view) {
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

// The world direction through texel i's centre of a face drawn with `clip`.
glm::vec3 texelDirection(const glm::mat4& clip, std::size_t i) {
    const glm::mat4 inv = glm::inverse(clip);
    const float x = (float(i % kFace) + 0.5f) / kFace * 2.f - 1.f, y = (float(i / kFace) + 0.5f) / kFace * 2.f - 1.f;
    const glm::vec4 nearP = inv * glm::vec4(x, y, -1.f, 1.f), farP = inv * glm::vec4(x, y, 1.f, 1.f);
    return glm::normalize(glm::vec3(farP) / farP.w - glm::vec3(nearP) / nearP.w);
}

// Compares culled and unculled faces from `samples` surface points of `scene`,
// with the frustum alone and with the horizon (cut as renderVplShadow cuts it
// for 64-texel faces); returns the fraction of faces' texels that some caster
// covers (so the test knows the faces were not empty).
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
    // vplVisibility reads at most 5 / f radians below the horizon; the cut is 10 / f.
    const float cut = 10.f / kFace, read = 5.f / kFace;
    std::size_t covered = 0, texels = 0, belowCut = 0, differBelowCut = 0;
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
            CasterView view;
            view.frustum = frustumFromClip(clip);
            const std::vector<float> all = drawFace(sg, p, target, clip, nullptr);
            const std::vector<float> culled = drawFace(sg, p, target, clip, &view);
            view.horizon = true;
            view.apex = eye;
            view.up = n;
            view.horizonCut = cut;
            const std::vector<float> belowCulled = drawFace(sg, p, target, clip, &view);
            std::size_t differ = 0, differRead = 0;
            for (std::size_t i = 0; i < all.size(); ++i) {
                differ += all[i] != culled[i];
                const float elevation = std::asin(std::clamp(glm::dot(texelDirection(clip, i), n), -1.f, 1.f));
                if (elevation >= -read) differRead += all[i] != belowCulled[i];
                else if (elevation < -cut) belowCut++, differBelowCut += all[i] != belowCulled[i];
            }
            EXPECT_EQ(differ, 0u) << "texels whose depth changed when the face drew only the clusters in its frustum";
            EXPECT_EQ(differRead, 0u) << "texels the gathers read whose depth changed with the horizon cut";
            for (float d : all) covered += d < 1.f;
            texels += all.size();
        }
    }
    gpu::checkGlError("caster culling test");
    std::printf("[ measured ] texels below the cut that the horizon changed: %zu of %zu\n", differBelowCut, belowCut);
    return texels ? double(covered) / double(texels) : 0.0;
}

// Pooled and allsm frames of `scene` under `cfg`, with caster culling and without, are the same bytes.
void expectFramesEqual(const Scene& scene, Config cfg, int frames) {
    for (RenderMode mode : {RenderMode::Pooled, RenderMode::AllSm}) {
        SCOPED_TRACE(toString(mode));
        cfg.render.mode = mode;
        gpu::Renderer culled(scene, cfg.render, cfg.width, cfg.height), every(scene, cfg.render, cfg.width, cfg.height);
        every.setCasterCulling(false);
        for (int f = 0; f < frames; ++f) {
            const FrameSetup setup = resolveFrame(scene, cfg, f);
            const gpu::RenderedFrame a = culled.render(setup), b = every.render(setup);
            EXPECT_EQ(a.linearRgb, b.linearRgb) << "frame " << f;
            EXPECT_EQ(a.displayRgba8, b.displayRgba8) << "frame " << f;
        }
    }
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

TEST_F(CasterCulling, RelicRoomFramesAreTheSameBytesWithAndWithout) {
    const Scene scene = loadScene("generated:relic_room_textured");
    Config cfg = vplhard::lookAtConfig({0.f, 1.6f, 3.2f}, {0.f, 0.9f, 0.f}, 55.f);
    cfg.width = cfg.height = 64;
    LightSpec spot = vplhard::spotLight({-1.2f, 2.4f, 1.4f}, {0.f, 0.8f, 0.f}, 30.f, 25.f, 45.f);
    spot.path.position.timesSec = {0.f, 0.1f};  // a light that moves: the pool retires and adds VPLs
    spot.path.position.values = {*spot.position, *spot.position + glm::vec3(0.6f, 0.f, 0.f)};
    cfg.lights.push_back(spot);
    cfg.render.vplCount = 64;
    cfg.render.unpooledVpls = 8;
    expectFramesEqual(scene, cfg, 3);
}

TEST_F(CasterCulling, StatueFramesAreTheSameBytesWithAndWithout) {
    VPL_REQUIRE_SCENES(dir);
    const Scene scene = loadScene(dir + "/statue_bust_man_wreath/BustManWreath.glb");
    Config cfg = vplhard::lookAtConfig({0.f, 0.4f, 0.9f}, {0.f, 0.35f, 0.05f}, 45.f);
    cfg.width = cfg.height = 64;
    cfg.lights.push_back(vplhard::spotLight({0.45f, 0.75f, 0.6f}, {0.f, 0.35f, 0.05f}, 1.5f, 25.f, 35.f));
    cfg.render.vplShadowMapSize = 64;  // the default
    cfg.render.vplCount = 64;
    cfg.render.unpooledVpls = 8;
    expectFramesEqual(scene, cfg, 2);
}

}  // namespace
