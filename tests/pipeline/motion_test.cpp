// Meshes that animations move (pipeline/motion.h): which primitives move, their
// motion from the rest pose, the posed scene both renderers draw, and the
// bounds over the animation.
#include "pipeline/frame.h"
#include "pipeline/motion.h"
#include "two_bone_skin.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

using namespace vpl;

namespace {

// A unit triangle on node 1 (a child of node 0, which sits at x = 2), a second
// one on node 2, unanimated; an animation slides node 0 along +z by 4 over 2 s.
Scene slidingScene() {
    Scene s;
    s.nodes.resize(3);
    s.nodes[0].translation = {2, 0, 0};
    s.nodes[0].children = {1};
    s.nodes[1].parent = 0;
    s.nodes[1].mesh = 0;
    s.nodes[2].mesh = 1;
    s.rootNodes = {0, 2};
    for (int n : {1, 2}) {
        Primitive p;
        p.node = n;
        const glm::vec3 at = n == 1 ? glm::vec3(2, 0, 0) : glm::vec3(-5, 0, 0);  // baked at rest
        p.positions = {at, at + glm::vec3(1, 0, 0), at + glm::vec3(0, 1, 0)};
        p.normals.assign(3, glm::vec3(0, 0, 1));
        p.tangents.assign(3, glm::vec4(1, 0, 0, 1));
        p.indices = {0, 1, 2};
        for (const auto& v : p.positions) p.bounds.extend(v);
        s.bounds.extend(p.bounds);
        s.primitives.push_back(p);
    }
    Animation a;
    AnimationSampler sampler;
    sampler.timesSec = {0.f, 2.f};
    sampler.values = {glm::vec4(2, 0, 0, 0), glm::vec4(2, 0, 4, 0)};
    a.samplers.push_back(sampler);
    a.channels.push_back(AnimationChannel{0, 0, AnimationPath::Translation});
    a.durationSec = 2.f;
    s.animations.push_back(a);
    return s;
}

TEST(Motion, AnAnimatedAncestorMovesItsMeshesAndNoOther) {
    const Scene s = slidingScene();
    EXPECT_EQ(primitivesMoved(s), (std::vector<bool>{true, false}));
    const std::vector<glm::mat4> half = primitiveMotion(s, 1.f);
    ASSERT_EQ(half.size(), 2u);
    EXPECT_EQ(half[1], glm::mat4(1.f));
    const glm::vec3 moved(half[0] * glm::vec4(2, 0, 0, 1));
    EXPECT_NEAR(glm::length(moved - glm::vec3(2, 0, 2)), 0.f, 1e-6f);
    // At rest (t = 0) the motion is the identity, to rounding.
    const glm::mat4 rest = primitiveMotion(s, 0.f)[0];
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(glm::length(rest[c] - glm::mat4(1.f)[c]), 0.f, 1e-6f);
}

TEST(Motion, AStillSceneHasNoMotionAndItsFramesNone) {
    Scene s = slidingScene();
    s.animations.clear();
    EXPECT_TRUE(primitiveMotion(s, 1.f).empty());
    Config cfg;
    cfg.width = cfg.height = 8;
    EXPECT_TRUE(resolveFrame(s, cfg, 3).pose.empty());
    EXPECT_EQ(posedScene(s, GeometryPose{}).primitives[0].positions, s.primitives[0].positions);
}

TEST(Motion, SkinnedOrSingularNodesStayAtRest) {
    Scene skinned = slidingScene();
    skinned.nodes[1].skin = 0;
    EXPECT_EQ(primitivesMoved(skinned), (std::vector<bool>{false, false}));
    Scene flat = slidingScene();
    flat.nodes[1].scale = {0, 1, 1};
    EXPECT_EQ(primitivesMoved(flat), (std::vector<bool>{false, false}));
}

TEST(Motion, ThePosedSceneMovesPositionsNormalsTangentsAndBounds) {
    Scene s = slidingScene();
    // Turn node 0 a quarter about +y at t = 2 as well.
    AnimationSampler turn;
    turn.timesSec = {0.f, 2.f};
    const glm::quat q = glm::angleAxis(glm::radians(90.f), glm::vec3(0, 1, 0));
    turn.values = {glm::vec4(0, 0, 0, 1), glm::vec4(q.x, q.y, q.z, q.w)};
    s.animations[0].samplers.push_back(turn);
    s.animations[0].channels.push_back(AnimationChannel{1, 0, AnimationPath::Rotation});
    const Scene posed = posedScene(s, geometryPose(s, 2.f));
    const Primitive& p = posed.primitives[0];
    // Node 0 at (2, 0, 4), turned: local +x becomes -z, local +z becomes +x.
    EXPECT_NEAR(glm::length(p.positions[0] - glm::vec3(2, 0, 4)), 0.f, 1e-5f);
    EXPECT_NEAR(glm::length(p.positions[1] - glm::vec3(2, 0, 3)), 0.f, 1e-5f);
    EXPECT_NEAR(glm::length(p.normals[0] - glm::vec3(1, 0, 0)), 0.f, 1e-5f);
    EXPECT_NEAR(glm::length(glm::vec3(p.tangents[0]) - glm::vec3(0, 0, -1)), 0.f, 1e-5f);
    EXPECT_NEAR(p.bounds.max.z, 4.f, 1e-5f);
    EXPECT_EQ(posed.primitives[1].positions, s.primitives[1].positions);
    EXPECT_EQ(posed.bounds.min, s.bounds.min) << "the scene's bounds are kept";
    GeometryPose wrong;
    wrong.motion.resize(1);
    EXPECT_THROW(posedScene(s, wrong), std::invalid_argument);
}

TEST(Motion, TheBoundsOverTheAnimationHoldEveryPose) {
    const Scene s = slidingScene();
    const Bounds b = boundsOverMotion(s);
    ASSERT_FALSE(b.empty());
    for (float t : {0.f, 0.3f, 1.f, 1.7f, 2.f, 5.f}) {
        const Scene posed = posedScene(s, geometryPose(s, t));
        for (const auto& v : posed.primitives[0].positions) {
            EXPECT_TRUE(glm::all(glm::greaterThanEqual(v, b.min)) && glm::all(glm::lessThanEqual(v, b.max))) << t;
        }
    }
    EXPECT_GE(b.max.z, 4.f);
    EXPECT_LT(b.max.z, 4.2f) << "padded by a few percent, no more";
}

// A bar along +x skinned to two joints: joint 0 at the origin, joint 1 at x = 1
// (its child), which turns a quarter about +z over 1 s. The mesh's node sits at
// x = 100, which a skin ignores (glTF).
Scene twoBoneBar() {
    Scene s;
    vpltest::addTwoBoneRig(s, 90.f);
    s.nodes[0].translation = {100, 0, 0};
    Primitive p;
    p.node = 0;
    p.skin = 0;
    p.bindPositions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    p.bindNormals.assign(3, glm::vec3(0, 1, 0));
    p.influences = 4;
    p.jointIndices = {0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0};
    p.jointWeights = {1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0};
    p.indices = {0, 1, 2};
    deformVertices(p, {}, skinMatrices(s, 0.f, true)[0], p.positions, p.normals, p.tangents);
    for (const auto& v : p.positions) p.bounds.extend(v);
    s.bounds = p.bounds;
    s.primitives.push_back(p);
    return s;
}

TEST(Motion, ATwoBoneSkinBendsABarToItsAnalyticPose) {
    const Scene s = twoBoneBar();
    // At rest the skin leaves the bar where its mesh space has it (the node's x = 100 ignored).
    EXPECT_EQ(s.primitives[0].positions, s.primitives[0].bindPositions);
    EXPECT_FALSE(primitivesMoved(s)[0]) << "a skinned primitive is deformed, not moved";
    const GeometryPose bent = geometryPose(s, 1.f);
    ASSERT_EQ(bent.skinning.size(), 1u);
    EXPECT_TRUE(bent.motion.empty());
    const Scene posed = posedScene(s, bent);
    const Primitive& p = posed.primitives[0];
    const auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-5f; };
    EXPECT_TRUE(near(p.positions[0], {0, 0, 0}));
    EXPECT_TRUE(near(p.positions[1], {1, 0, 0})) << "the joint itself, half on each bone";
    EXPECT_TRUE(near(p.positions[2], {1, 1, 0})) << "the far end, turned a quarter about the joint";
    EXPECT_TRUE(near(p.normals[2], {-1, 0, 0}));
    EXPECT_TRUE(near(p.normals[1], glm::normalize(glm::vec3(-1, 1, 0)))) << "half way";
    const Bounds b = boundsOverMotion(s);
    EXPECT_GE(b.max.y, 1.f);
    EXPECT_FALSE(geometryPose(s, 0.f) == bent);
}

}  // namespace

namespace {

// A unit quad on node 0 (at rest at the origin, facing +z), baked as the loader
// bakes an unskinned morphed primitive: its bind shape in world space. Target 0
// lifts the right edge (x = 1) by +1 z and turns its normals toward -x; target 1
// moves every vertex by +2 y. An animation drives the weights from (0, 0) to
// (1, 0.5) over 1 s (`interpolation`) and, with `slides`, moves node 0 by +3 x.
Scene morphedQuad(Interpolation interpolation, bool slides) {
    Scene s;
    s.nodes.resize(1);
    s.nodes[0].mesh = 0;
    s.rootNodes = {0};
    Primitive p;
    p.node = 0;
    p.bindPositions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    p.bindNormals.assign(4, glm::vec3(0, 0, 1));
    p.indices = {0, 1, 2, 0, 2, 3};
    MorphTarget lift, up;
    lift.positions = {{0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 0}};
    lift.normals = {{0, 0, 0}, {-1, 0, 0}, {-1, 0, 0}, {0, 0, 0}};
    up.positions.assign(4, glm::vec3(0, 2, 0));
    p.morphTargets = {lift, up};
    p.morphWeights = {0.f, 0.f};
    p.positions = p.bindPositions;
    p.normals = p.bindNormals;
    for (const auto& v : p.positions) p.bounds.extend(v);
    s.bounds = p.bounds;
    s.primitives.push_back(p);
    Animation a;
    AnimationSampler w;
    w.interpolation = interpolation;
    w.timesSec = {0.f, 1.f};
    w.weightCount = 2;
    if (interpolation == Interpolation::CubicSpline)
        w.weights = {0, 0, 0, 0, 0, 0, /* key 1: */ 0, 0, 1, 0.5f, 0, 0};  // zero tangents
    else
        w.weights = {0, 0, 1, 0.5f};
    a.samplers.push_back(w);
    a.morphChannels.push_back(MorphChannel{0, 0});
    if (slides) {
        AnimationSampler t;
        t.timesSec = {0.f, 1.f};
        t.values = {glm::vec4(0), glm::vec4(3, 0, 0, 0)};
        a.samplers.push_back(t);
        a.channels.push_back(AnimationChannel{1, 0, AnimationPath::Translation});
    }
    a.durationSec = 1.f;
    s.animations.push_back(a);
    return s;
}

}  // namespace

// A morph target at weight 0.5 puts each vertex halfway; normals follow their displacements, normalised.
TEST(Motion, AMorphTargetAtHalfWeightPutsEachVertexHalfway) {
    const Scene s = morphedQuad(Interpolation::Linear, false);
    const Primitive& p = s.primitives[0];
    EXPECT_TRUE(p.deforms());
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec4> tangents;
    deformVertices(p, {0.5f, 0.f}, {}, positions, normals, tangents);
    ASSERT_EQ(positions.size(), 4u);
    for (std::size_t v = 0; v < 4; ++v)
        EXPECT_EQ(positions[v], p.bindPositions[v] + 0.5f * p.morphTargets[0].positions[v]) << v;
    EXPECT_NEAR(glm::length(normals[1] - glm::normalize(glm::vec3(-0.5f, 0, 1))), 0.f, 1e-6f);
    EXPECT_EQ(normals[0], glm::vec3(0, 0, 1));
    deformVertices(p, {0.5f, 0.25f}, {}, positions, normals, tangents);
    EXPECT_EQ(positions[3], glm::vec3(0, 1.5f, 0)) << "the targets add";
    deformVertices(p, {}, {}, positions, normals, tangents);
    EXPECT_EQ(positions, p.bindPositions) << "no weights given: the weights at rest (0)";
}

// The weights channel drives the weights in each of glTF's interpolations.
TEST(Motion, MorphWeightsFollowTheirChannel) {
    const std::vector<float> half = primitiveMorphWeights(morphedQuad(Interpolation::Linear, false), 0.5f).at(0);
    ASSERT_EQ(half.size(), 2u);
    EXPECT_FLOAT_EQ(half[0], 0.5f);
    EXPECT_FLOAT_EQ(half[1], 0.25f);
    const auto step = primitiveMorphWeights(morphedQuad(Interpolation::Step, false), 0.99f).at(0);
    EXPECT_EQ(step, (std::vector<float>{0.f, 0.f}));
    // Cubic Hermite with zero tangents: smoothstep, 0.5 at the middle and 0.15625 at a quarter.
    const auto cubic = primitiveMorphWeights(morphedQuad(Interpolation::CubicSpline, false), 0.25f).at(0);
    EXPECT_NEAR(cubic[0], 0.15625f, 1e-6f);
    EXPECT_NEAR(cubic[1], 0.078125f, 1e-6f);
    EXPECT_EQ(primitiveMorphWeights(morphedQuad(Interpolation::Linear, false), 7.f).at(0),
              (std::vector<float>{1.f, 0.5f}))
        << "clamped after the last key";
    Scene still = morphedQuad(Interpolation::Linear, false);
    still.animations.clear();
    EXPECT_TRUE(primitiveMorphWeights(still, 0.5f).empty());
    EXPECT_TRUE(geometryPose(still, 0.5f).empty()) << "a morph without an animation is still";
    EXPECT_EQ(primitivesMorphed(morphedQuad(Interpolation::Linear, false)), std::vector<bool>{true});
}

// The posed scene morphs first, then moves the morphed shape by the node's motion; the bounds hold every pose.
TEST(Motion, APosedMorphIsMorphedThenMoved) {
    const Scene s = morphedQuad(Interpolation::Linear, true);
    const GeometryPose pose = geometryPose(s, 1.f);
    ASSERT_EQ(pose.morphWeights.size(), 1u);
    const Scene posed = posedScene(s, pose);
    const Primitive& p = posed.primitives[0];
    EXPECT_EQ(p.positions[0], glm::vec3(3, 1, 0)) << "+1 y (half of target 1), then +3 x";
    EXPECT_EQ(p.positions[2], glm::vec3(4, 2, 1)) << "lifted, raised, moved";
    EXPECT_EQ(p.bounds.max, glm::vec3(4, 2, 1));
    const Bounds over = boundsOverMotion(s);
    for (float t : {0.f, 0.3f, 0.7f, 1.f}) {
        const Scene at = posedScene(s, geometryPose(s, t));
        for (const auto& v : at.primitives[0].positions)
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(over.min[c], v[c]) << t;
                EXPECT_GE(over.max[c], v[c]) << t;
            }
    }
    GeometryPose wrong = pose;
    wrong.morphWeights.push_back({});
    EXPECT_THROW(posedScene(s, wrong), std::invalid_argument);
}
