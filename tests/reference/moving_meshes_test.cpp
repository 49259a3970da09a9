// Meshes that the file's animations move (pipeline/motion.h), on the GPU and
// in the reference: each frame draws the pose the reference traces (the GPU
// moving the rest-pose vertices in its vertex shaders, the reference tracing
// the posed scene), and the pooled mode follows a moving occluder: its VPLs
// are validated against the moved geometry and every shadow map is drawn
// again, so a pooled sequence under a sliding box is as close to the reference
// at its end as the same sequence with the box standing at its last place.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "pipeline/frame.h"
#include "pipeline/metrics.h"
#include "pipeline/motion.h"
#include "reference/reference_renderer.h"
#include "hard/hard_util.h"
#include "two_bone_skin.h"

using namespace vpl;
using namespace vplhard;

namespace {

constexpr int kPx = 64;
constexpr int kFrames = 12;

// A floor and a back wall, a spot that lights the wall alone (the floor sees only
// the wall's bounce), and a box on node 0 in front of the wall that slides along
// +x from x = -1.2 to x = 1.2 over the sequence (still: it stands at x = 1.2
// throughout), its shadow in the bounce moving with it.
Scene slidingBox(bool slides) {
    Scene s;
    s.sourcePath = "test:sliding_box";
    const int grey = addMaterial(s, glm::vec3(0.8f), "grey");
    addMesh(s, makeQuad({-3, 0, 3}, {6, 0, 0}, {0, 0, -6}), grey, "floor");
    addMesh(s, makeQuad({-3, 0, -2}, {6, 0, 0}, {0, 3, 0}), grey, "wall");
    const int red = addMaterial(s, glm::vec3(0.8f, 0.2f, 0.1f), "box");
    const float x0 = slides ? -1.2f : 1.2f;
    Primitive& box = addMesh(s, makeBox({x0 - 0.4f, 0.f, -1.5f}, {x0 + 0.4f, 1.f, -0.9f}), red, "box");
    box.node = 0;
    s.nodes.resize(1);
    s.nodes[0].mesh = 0;
    s.nodes[0].translation = {x0, 0, 0};
    s.rootNodes = {0};
    // Its vertices are baked at rest, where the node stands (x0), as the loader bakes them.
    Animation a;
    AnimationSampler sampler;
    const float end = float(kFrames - 1) / 24.f;
    sampler.timesSec = {0.f, end};
    sampler.values = {glm::vec4(x0, 0, 0, 0), glm::vec4(1.2f, 0, 0, 0)};
    a.samplers.push_back(sampler);
    a.channels.push_back(AnimationChannel{0, 0, AnimationPath::Translation});
    a.durationSec = end;
    s.animations.push_back(a);
    s.bounds.extend(boundsOverMotion(s));
    return s;
}

// `wallOnly`: the spot lights the back wall alone; else it lights the floor and the box from above.
Config config(RenderMode mode, bool wallOnly) {
    Config cfg = lookAtConfig({0, 4.f, 3.5f}, {0, 0.3f, -0.3f}, 60.f);
    cfg.width = cfg.height = kPx;
    cfg.frames.fps = 24.f;
    cfg.lights.push_back(wallOnly ? spotLight({0.f, 2.5f, 2.f}, {0, 1.5f, -2.f}, 200.f, 10.f, 15.f)
                                  : spotLight({0.f, 3.f, 1.5f}, {0, 0, -0.5f}, 40.f, 50.f, 70.f));
    cfg.render = smallIndirect(cfg.render, mode);
    return cfg;
}

std::vector<float> reference(const Scene& scene, const FrameSetup& setup, const Config& cfg) {
    ref::ReferenceSettings rs;
    rs.samplesPerPixel = 16;
    rs.bounces = 1;
    rs.jitter = false;
    rs.threads = 1;
    const ref::ReferenceRenderer r(scene, cfg.render, rs, cfg.width, cfg.height);
    return r.render(setup).linearRgb;
}

class MovingMeshes : public vpltest::DefaultBackendTest<::testing::Test> {};

TEST_F(MovingMeshes, EachFrameDrawsThePoseTheReferenceTraces) {
    const Scene scene = slidingBox(true);
    const Config cfg = config(RenderMode::Direct, false);
    const FrameSetup first = resolveFrame(scene, cfg, 0), last = resolveFrame(scene, cfg, kFrames - 1);
    ASSERT_EQ(last.pose.motion.size(), scene.primitives.size());
    gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
    const gpu::RenderedFrame atFirst = r.render(first), atLast = r.render(last);
    EXPECT_GT(relativeL1(atFirst, atLast), 0.01) << "the box should have moved, and its shadow with it";
    // The same pose, drawn from the posed scene at rest: the vertex shaders' motion is the CPU's.
    const Scene posed = posedScene(scene, last.pose);
    FrameSetup still = last;
    still.pose = GeometryPose{};
    gpu::Renderer p(posed, cfg.render, cfg.width, cfg.height);
    EXPECT_LT(relativeL1(atLast, p.render(still)), 1e-4);
    // And the GPU agrees with the reference as well at the last pose as at the first.
    const double errFirst = radianceErrors(atFirst.linearRgb, reference(scene, first, cfg)).relMse();
    const double errLast = radianceErrors(atLast.linearRgb, reference(scene, last, cfg)).relMse();
    EXPECT_LT(errLast, 1.5 * errFirst + 1e-3) << "first " << errFirst << ", last " << errLast;
    EXPECT_NE(reference(scene, first, cfg), reference(scene, last, cfg));
}

TEST_F(MovingMeshes, APooledSequenceFollowsASlidingOccluder) {
    const Config cfg = config(RenderMode::Pooled, true);
    // The light on the floor where the box started (and its bounce shadow was), summed
    // over the region (the reference's noise averages out), against the reference's: a
    // shadow map kept from an earlier pose would still darken it.
    double err[2] = {};
    for (int slides = 0; slides < 2; ++slides) {
        const Scene scene = slidingBox(slides == 1);
        gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
        gpu::RenderedFrame f;
        for (int k = 0; k < kFrames; ++k) f = r.render(resolveFrame(scene, cfg, k));
        ASSERT_TRUE(allFinite(f.linearRgb));
        const std::vector<float> positions = r.readWorldPositions();
        const std::vector<float> ref = reference(scene, resolveFrame(scene, cfg, kFrames - 1), cfg);
        double sum = 0, gsum = 0;
        int pixels = 0;
        for (int i = 0; i < kPx * kPx; ++i) {
            const float* p = &positions[std::size_t(i) * 4];
            if (p[3] == 0.f || std::abs(p[1]) > 1e-3f || p[0] < -2.f || p[0] > -0.4f || p[2] < -1.f || p[2] > 0.5f)
                continue;
            ++pixels;
            for (int c = 0; c < 3; ++c) {
                sum += ref[std::size_t(i) * 3 + c];
                gsum += f.linearRgb[std::size_t(i) * 3 + c];
            }
        }
        ASSERT_GT(pixels, 50);
        err[slides] = std::abs(gsum - sum) / sum;
    }
    std::printf("pooled |sum - reference's| / reference's where the box started, at the last frame: box still %.4f, "
                "box sliding %.4f\n",
                err[0], err[1]);
    EXPECT_LT(err[1], 1.25 * err[0] + 0.01);
}

// A panel skinned to two joints (x = 0..2, y = 0..1 at z = 0, facing the camera),
// its right half bending a third of a turn about z over one second.
Scene skinnedPanel() {
    Scene s;
    s.sourcePath = "test:skinned_panel";
    const int grey = addMaterial(s, glm::vec3(0.8f), "grey");
    addMesh(s, makeQuad({-3, -1, -1}, {6, 0, 0}, {0, 4, 0}), grey, "wall");
    vpltest::addTwoBoneRig(s, 120.f);
    Primitive p;
    p.name = "panel";
    p.node = 0;
    p.skin = 0;
    p.material = grey;
    p.influences = 4;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) {
            p.bindPositions.push_back(glm::vec3(float(x), float(y), 0.f));
            p.bindNormals.push_back(glm::vec3(0, 0, 1));
            const float w1 = x == 0 ? 0.f : x == 1 ? 0.5f : 1.f;
            p.jointIndices.insert(p.jointIndices.end(), {0, 1, 0, 0});
            p.jointWeights.insert(p.jointWeights.end(), {1.f - w1, w1, 0.f, 0.f});
        }
    p.indices = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
    deformVertices(p, {}, skinMatrices(s, 0.f, true)[0], p.positions, p.normals, p.tangents);
    s.primitives.push_back(p);
    recomputeBounds(s);
    s.bounds.extend(boundsOverMotion(s));
    return s;
}

// A panel the animation deforms by frame 24 (one second at 24 fps), seen from
// in front under a point light: the GPU draws it where its posed scene is
// (pooled after the change: within 2% of a first frame of the pose; direct: to
// rounding), and is as close to the reference deformed as at rest.
void expectDrawnInThePoseOfEachFrame(const Scene& scene, const char* what) {
    SCOPED_TRACE(what);
    Config cfg = lookAtConfig({1.f, 0.8f, 4.f}, {1.f, 0.8f, 0.f}, 60.f);
    cfg.width = cfg.height = kPx;
    cfg.frames.fps = 24.f;
    cfg.lights.push_back(pointLight({1.f, 1.5f, 2.5f}, 8.f));
    cfg.render = smallIndirect(cfg.render, RenderMode::Pooled);
    const FrameSetup rest = resolveFrame(scene, cfg, 0), moved = resolveFrame(scene, cfg, 24);
    ASSERT_FALSE(moved.pose.empty());
    gpu::Renderer r(scene, cfg.render, cfg.width, cfg.height);
    const gpu::RenderedFrame atRest = r.render(rest), atMoved = r.render(moved);
    EXPECT_GT(relativeL1(atRest, atMoved), 0.01) << "the panel should have changed shape";
    FrameSetup still = moved;
    still.pose = GeometryPose{};
    const Scene posedPanel = posedScene(scene, moved.pose);  // a renderer holds its scene: it must outlive it
    gpu::Renderer p(posedPanel, cfg.render, cfg.width, cfg.height);
    EXPECT_LT(relativeL1(atMoved, p.render(still)), 0.02) << "the pooled frame after the change, against a first frame of the pose";
    // Direct light alone has no history: the two agree to rounding.
    cfg.render.mode = RenderMode::Direct;
    gpu::Renderer d(scene, cfg.render, cfg.width, cfg.height), dp(posedPanel, cfg.render, cfg.width, cfg.height);
    EXPECT_LT(relativeL1(d.render(moved), dp.render(still)), 1e-4);
    const double errRest = radianceErrors(d.render(rest).linearRgb, reference(scene, rest, cfg)).relMse();
    const double errMoved = radianceErrors(d.render(moved).linearRgb, reference(scene, moved, cfg)).relMse();
    EXPECT_LT(errMoved, 1.5 * errRest + 1e-3) << "rest " << errRest << ", deformed " << errMoved;
}

TEST_F(MovingMeshes, ASkinnedMeshIsDrawnWhereItsSkinPutsIt) {
    const Scene scene = skinnedPanel();
    ASSERT_EQ(geometryPose(scene, 1.f).skinning.size(), 1u);
    expectDrawnInThePoseOfEachFrame(scene, "skinned");
}

// A panel (x = 0..2, y = 0..1 at z = 0, facing the camera) whose morph target
// folds its right edge toward the camera and whose node slides it by +0.5 x,
// both over one second: the loader's form of an unskinned morphed primitive,
// its bind shape in world space.
Scene morphedPanel() {
    Scene s;
    s.sourcePath = "test:morphed_panel";
    const int grey = addMaterial(s, glm::vec3(0.8f), "grey");
    addMesh(s, makeQuad({-3, -1, -1}, {6, 0, 0}, {0, 4, 0}), grey, "wall");
    s.nodes.resize(1);
    s.nodes[0].mesh = 0;
    s.rootNodes = {0};
    Primitive p;
    p.name = "panel";
    p.node = 0;
    p.material = grey;
    MorphTarget fold;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) {
            p.bindPositions.push_back(glm::vec3(float(x), float(y), 0.f));
            p.bindNormals.push_back(glm::vec3(0, 0, 1));
            fold.positions.push_back(x == 2 ? glm::vec3(-0.5f, 0, 1.2f) : glm::vec3(0.f));
        }
    p.morphTargets = {fold};
    p.morphWeights = {0.f};
    p.indices = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
    p.positions = p.bindPositions;
    p.normals = p.bindNormals;
    s.primitives.push_back(p);
    Animation a;
    AnimationSampler weights, slide;
    weights.timesSec = slide.timesSec = {0.f, 1.f};
    weights.weightCount = 1;
    weights.weights = {0.f, 1.f};
    slide.values = {glm::vec4(0), glm::vec4(0.5f, 0, 0, 0)};
    a.samplers = {weights, slide};
    a.morphChannels.push_back(MorphChannel{0, 0});
    a.channels.push_back(AnimationChannel{1, 0, AnimationPath::Translation});
    a.durationSec = 1.f;
    s.animations.push_back(a);
    recomputeBounds(s);
    s.bounds.extend(boundsOverMotion(s));
    return s;
}

// The morphed panel, as the skinned one: each frame draws the pose the reference traces.
TEST_F(MovingMeshes, AMorphedMeshIsDrawnInTheShapeItsWeightsGive) {
    const Scene scene = morphedPanel();
    ASSERT_EQ(geometryPose(scene, 1.f).morphWeights.size(), scene.primitives.size());
    expectDrawnInThePoseOfEachFrame(scene, "morphed");
}

// The near field traces a BVH of the meshes at rest: with moving meshes it is refused, naming the setting.
TEST_F(MovingMeshes, TheNearFieldIsRefusedForMovingMeshes) {
    Config cfg = config(RenderMode::Pooled, false);
    cfg.render.nearFieldRays = 16;
    const Scene sliding = slidingBox(true);
    try {
        gpu::Renderer r(sliding, cfg.render, cfg.width, cfg.height);
        ADD_FAILURE() << "a near field over moving meshes should be refused";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, "render.near_field_rays");
    }
    Scene still = slidingBox(false);
    still.animations.clear();
    EXPECT_NO_THROW(gpu::Renderer(still, cfg.render, cfg.width, cfg.height));
}

}  // namespace
