// Keyframe tracks and glTF samplers: exact at keys, continuous, clamped,
// jumps at duplicated times, glTF cubic-spline and slerp semantics.
#include "pipeline/keyframes.h"

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <limits>

namespace vpl {
namespace {

constexpr float kPi = 3.14159265358979f;

Track<float> floatTrack(Interpolation interp, std::vector<float> t, std::vector<float> v) {
    Track<float> track;
    track.interpolation = interp;
    track.timesSec = std::move(t);
    track.values = std::move(v);
    return track;
}

// Uneven spacing and a non-monotonic shape, so Catmull-Rom tangents differ
// from a uniform-parameter version and overshoot paths are exercised.
Track<float> unevenTrack(Interpolation interp) {
    return floatTrack(interp, {0.f, 0.5f, 2.f, 2.25f, 4.f}, {1.f, 3.f, -2.f, 0.5f, 4.f});
}

const Interpolation kOneValueKinds[] = {Interpolation::Step, Interpolation::Linear, Interpolation::CatmullRom};

TEST(Keyframes, ExactAtKeys) {
    for (Interpolation interp : kOneValueKinds) {
        Track<float> track = unevenTrack(interp);
        for (std::size_t i = 0; i < track.timesSec.size(); ++i)
            EXPECT_FLOAT_EQ(track.eval(track.timesSec[i]), track.values[i]) << "interp " << int(interp) << " key " << i;
    }
}

TEST(Keyframes, ContinuousNearKeysExceptStep) {
    for (Interpolation interp : {Interpolation::Linear, Interpolation::CatmullRom}) {
        Track<float> track = unevenTrack(interp);
        for (std::size_t i = 1; i + 1 < track.timesSec.size(); ++i) {
            float t = track.timesSec[i];
            EXPECT_NEAR(track.eval(t - 1e-4f), track.values[i], 5e-3f) << "before key " << i;
            EXPECT_NEAR(track.eval(t + 1e-4f), track.values[i], 5e-3f) << "after key " << i;
        }
    }
}

TEST(Keyframes, StepHoldsUntilNextKey) {
    Track<float> track = unevenTrack(Interpolation::Step);
    EXPECT_FLOAT_EQ(track.eval(0.49f), 1.f);
    EXPECT_FLOAT_EQ(track.eval(0.5f), 3.f);
    EXPECT_FLOAT_EQ(track.eval(1.99f), 3.f);
}

TEST(Keyframes, LinearMidpoint) {
    Track<float> track = unevenTrack(Interpolation::Linear);
    EXPECT_FLOAT_EQ(track.eval(0.25f), 2.f);
    EXPECT_FLOAT_EQ(track.eval(1.25f), 0.5f);
}

TEST(Keyframes, ClampedOutsideRange) {
    for (Interpolation interp : kOneValueKinds) {
        Track<float> track = unevenTrack(interp);
        EXPECT_FLOAT_EQ(track.eval(-10.f), 1.f);
        EXPECT_FLOAT_EQ(track.eval(100.f), 4.f);
        EXPECT_FLOAT_EQ(track.eval(std::numeric_limits<float>::infinity()), 4.f);
        EXPECT_FLOAT_EQ(track.eval(-std::numeric_limits<float>::infinity()), 1.f);
    }
}

TEST(Keyframes, SingleKeyIsConstant) {
    for (Interpolation interp : {Interpolation::Step, Interpolation::Linear, Interpolation::CatmullRom,
                                 Interpolation::CubicSpline}) {
        Track<float> track = floatTrack(interp, {1.f}, {7.f});
        for (float t : {-1.f, 0.f, 1.f, 5.f}) EXPECT_FLOAT_EQ(track.eval(t), 7.f);
    }
}

// A duplicated time is a jump: just before it the curve approaches the first
// value, at and after it the later key wins. Nothing may divide by the zero gap.
TEST(Keyframes, DuplicateTimesJump) {
    for (Interpolation interp : kOneValueKinds) {
        Track<float> track = floatTrack(interp, {0.f, 1.f, 1.f, 2.f}, {0.f, 1.f, 10.f, 11.f});
        float before = track.eval(1.f - 1e-4f);
        EXPECT_TRUE(std::isfinite(before));
        if (interp != Interpolation::Step) {
            EXPECT_NEAR(before, 1.f, 1e-2f) << int(interp);
        }
        EXPECT_FLOAT_EQ(track.eval(1.f), 10.f) << int(interp);
        float after = track.eval(1.5f);
        EXPECT_TRUE(std::isfinite(after));
        if (interp == Interpolation::Linear) {
            EXPECT_FLOAT_EQ(after, 10.5f);
        }
        // Catmull-Rom must not look across the jump: the segment after it is the straight line 10 -> 11.
        if (interp == Interpolation::CatmullRom) {
            EXPECT_NEAR(after, 10.5f, 1e-5f);
        }
    }
    // Duplicates at both ends.
    Track<float> ends = floatTrack(Interpolation::CatmullRom, {0.f, 0.f, 1.f, 1.f}, {1.f, 2.f, 3.f, 4.f});
    EXPECT_FLOAT_EQ(ends.eval(-1.f), 1.f);
    EXPECT_FLOAT_EQ(ends.eval(0.f), 2.f);
    EXPECT_FLOAT_EQ(ends.eval(1.f), 4.f);
    EXPECT_TRUE(std::isfinite(ends.eval(0.5f)));
    // All keys at one time.
    Track<float> same = floatTrack(Interpolation::CatmullRom, {2.f, 2.f, 2.f}, {1.f, 2.f, 3.f});
    EXPECT_FLOAT_EQ(same.eval(1.f), 1.f);
    EXPECT_FLOAT_EQ(same.eval(2.f), 3.f);
}

// On collinear, evenly moving keys the cardinal spline is the straight line,
// even with non-uniform key spacing (that is what time-aware tangents buy).
TEST(Keyframes, CatmullRomReproducesUniformMotion) {
    Track<glm::vec3> track;
    track.interpolation = Interpolation::CatmullRom;
    track.timesSec = {0.f, 0.3f, 1.f, 2.5f};
    for (float t : track.timesSec) track.values.push_back(glm::vec3(2.f * t, -t, 1.f));
    for (float t = 0.f; t <= 2.5f; t += 0.05f) {
        glm::vec3 v = track.eval(t);
        EXPECT_NEAR(v.x, 2.f * t, 1e-4f) << t;
        EXPECT_NEAR(v.y, -t, 1e-4f) << t;
        EXPECT_NEAR(v.z, 1.f, 1e-6f) << t;
    }
}

TEST(Keyframes, CatmullRomTangentIsCentralDifference) {
    Track<float> track = unevenTrack(Interpolation::CatmullRom);
    // At key 1 (t=0.5) the slope is (p2-p0)/(t2-t0) = (-2-1)/2 = -1.5.
    float h = 1e-3f;
    float slope = (track.eval(0.5f + h) - track.eval(0.5f - h)) / (2.f * h);
    EXPECT_NEAR(slope, -1.5f, 2e-2f);
    // At the first key the slope is one-sided: (3-1)/0.5 = 4.
    float first = (track.eval(h) - track.eval(0.f)) / h;
    EXPECT_NEAR(first, 4.f, 2e-2f);
}

// glTF CUBICSPLINE: triplets (in-tangent a, value v, out-tangent b), tangents
// per second scaled by the key interval. A 2 s interval makes a missing dt
// factor visible; the unused tangents (a0, b1) are huge so using them shows.
// The expected values are the glTF spec's Hermite formula written out.
TEST(Keyframes, CubicSplineGltfSemantics) {
    Track<float> track;
    track.interpolation = Interpolation::CubicSpline;
    track.timesSec = {1.f, 3.f};
    track.values = {/*a0*/ 100.f, /*v0*/ 0.f, /*b0*/ 0.5f, /*a1*/ -0.25f, /*v1*/ 1.f, /*b1*/ 100.f};
    EXPECT_FLOAT_EQ(track.eval(1.f), 0.f);
    EXPECT_FLOAT_EQ(track.eval(3.f), 1.f);
    EXPECT_FLOAT_EQ(track.eval(0.f), 0.f);   // clamped: the in-tangent of key 0 is unused
    EXPECT_FLOAT_EQ(track.eval(9.f), 1.f);
    float dt = 2.f;
    for (float s : {0.25f, 0.5f, 0.8f}) {
        float s2 = s * s, s3 = s2 * s;
        float expected = (2 * s3 - 3 * s2 + 1) * 0.f + (s3 - 2 * s2 + s) * dt * 0.5f + (-2 * s3 + 3 * s2) * 1.f +
                         (s3 - s2) * dt * -0.25f;
        EXPECT_NEAR(track.eval(1.f + s * dt), expected, 1e-6f) << s;
    }
    // Slope at the start equals the out-tangent b0 (per second).
    float h = 1e-3f;
    EXPECT_NEAR((track.eval(1.f + h) - track.eval(1.f)) / h, 0.5f, 1e-2f);
}

AnimationSampler rotationSampler(Interpolation interp, std::vector<float> times, std::vector<glm::vec4> values) {
    AnimationSampler s;
    s.interpolation = interp;
    s.timesSec = std::move(times);
    s.values = std::move(values);
    return s;
}

glm::vec4 axisAngleXyzw(glm::vec3 axis, float angle) {
    glm::vec3 a = glm::normalize(axis) * std::sin(angle * 0.5f);
    return {a.x, a.y, a.z, std::cos(angle * 0.5f)};
}

TEST(Keyframes, SlerpIsNormalizedAndConstantSpeed) {
    // 0 -> 120 degrees about Y: a plain lerp would shrink the midpoint and bend the speed.
    AnimationSampler s = rotationSampler(Interpolation::Linear, {0.f, 1.f},
                                         {axisAngleXyzw({0, 1, 0}, 0.f), axisAngleXyzw({0, 1, 0}, 2.f * kPi / 3.f)});
    for (float t : {0.f, 0.25f, 0.5f, 0.75f, 1.f}) {
        glm::vec4 q = evalSampler(s, t, true);
        EXPECT_NEAR(glm::length(q), 1.f, 1e-5f) << t;
        glm::vec4 expected = axisAngleXyzw({0, 1, 0}, t * 2.f * kPi / 3.f);
        EXPECT_NEAR(q.y, expected.y, 1e-5f) << t;
        EXPECT_NEAR(q.w, expected.w, 1e-5f) << t;
    }
}

TEST(Keyframes, SlerpTakesShortestArcAndNormalizesInputs) {
    // The second key is the same rotation with flipped sign and a non-unit length.
    glm::vec4 a = axisAngleXyzw({1, 0, 0}, 0.2f);
    glm::vec4 b = -3.f * axisAngleXyzw({1, 0, 0}, 0.4f);
    AnimationSampler s = rotationSampler(Interpolation::Linear, {0.f, 1.f}, {a, b});
    glm::vec4 mid = evalSampler(s, 0.5f, true);
    EXPECT_NEAR(glm::length(mid), 1.f, 1e-5f);
    glm::vec4 expected = axisAngleXyzw({1, 0, 0}, 0.3f);
    EXPECT_NEAR(std::fabs(glm::dot(mid, expected)), 1.f, 1e-5f);
    EXPECT_NEAR(glm::length(evalSampler(s, 1.f, true)), 1.f, 1e-6f);
}

TEST(Keyframes, CubicSplineRotationIsNormalized) {
    glm::vec4 zero(0.f);
    AnimationSampler s = rotationSampler(
        Interpolation::CubicSpline, {0.f, 1.f},
        {zero, axisAngleXyzw({0, 0, 1}, 0.f), zero, zero, axisAngleXyzw({0, 0, 1}, 1.5f), zero});
    for (float t : {0.f, 0.3f, 0.5f, 1.f}) EXPECT_NEAR(glm::length(evalSampler(s, t, true)), 1.f, 1e-5f) << t;
}

TEST(Keyframes, EmptyAndDegenerateSamplersAreFinite) {
    AnimationSampler empty;
    glm::vec4 q = evalSampler(empty, 1.f, true);
    EXPECT_EQ(q, glm::vec4(0, 0, 0, 1));
    EXPECT_EQ(evalSampler(empty, 1.f, false), glm::vec4(0.f));
    // A zero quaternion key normalizes to identity rather than NaN.
    AnimationSampler zeroKey = rotationSampler(Interpolation::Linear, {0.f}, {glm::vec4(0.f)});
    EXPECT_EQ(evalSampler(zeroKey, 0.f, true), glm::vec4(0, 0, 0, 1));
    // Fewer values than times: only complete keys are used.
    AnimationSampler ragged = rotationSampler(Interpolation::Linear, {0.f, 1.f, 2.f}, {glm::vec4(0, 0, 0, 1)});
    EXPECT_EQ(evalSampler(ragged, 1.5f, true), glm::vec4(0, 0, 0, 1));
}

TEST(Keyframes, TranslationSamplerLinear) {
    AnimationSampler s;
    s.interpolation = Interpolation::Linear;
    s.timesSec = {0.f, 2.f};
    s.values = {glm::vec4(0, 0, 0, 0), glm::vec4(4, 2, 0, 0)};
    EXPECT_EQ(evalSampler(s, 1.f, false), glm::vec4(2, 1, 0, 0));
    EXPECT_EQ(evalSampler(s, 5.f, false), glm::vec4(4, 2, 0, 0));
}

TEST(Keyframes, LocalFromNodeRestIsTrs) {
    Node n;
    n.translation = {1, 2, 3};
    n.rotation = glm::angleAxis(kPi / 2.f, glm::vec3(0, 1, 0));
    n.scale = {2, 2, 2};
    glm::vec4 p = localFromNodeRest(n) * glm::vec4(1, 0, 0, 1);
    // Scale to (2,0,0), rotate +90 deg about Y to (0,0,-2), translate.
    EXPECT_NEAR(p.x, 1.f, 1e-5f);
    EXPECT_NEAR(p.y, 2.f, 1e-5f);
    EXPECT_NEAR(p.z, 1.f, 1e-5f);
    Node m;
    m.hasMatrix = true;
    m.matrix = glm::translate(glm::mat4(1.f), glm::vec3(5, 0, 0));
    m.translation = {100, 100, 100};  // ignored when a matrix is given
    EXPECT_EQ(localFromNodeRest(m), m.matrix);
}

// A parent animated in translation and a child animated in rotation by two
// separate animations of different lengths: both play, each clamped to its own range.
// A non-unit quaternion (hand-built scenes; the glTF loader normalises) is a
// rotation, not a rotation times a scale; a zero one is no rotation.
TEST(Keyframes, LocalFromNodeRestNormalisesTheRotation) {
    Node unit, tripled, zero;
    unit.rotation = glm::normalize(glm::quat(0.9f, 0.3f, 0.1f, -0.2f));
    tripled.rotation = unit.rotation * 3.f;
    zero.rotation = glm::quat(0.f, 0.f, 0.f, 0.f);
    const glm::mat4 a = localFromNodeRest(unit), b = localFromNodeRest(tripled);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(a[c][r], b[c][r], 1e-5f) << c << "," << r;
    EXPECT_EQ(localFromNodeRest(zero), glm::mat4(1.f));
}

TEST(Keyframes, WorldFromNodeAppliesAllAnimationsToAncestors) {
    Scene scene;
    scene.nodes.resize(2);
    scene.nodes[0].name = "parent";
    scene.nodes[0].children = {1};
    scene.nodes[1].name = "child";
    scene.nodes[1].parent = 0;
    scene.nodes[1].translation = {0, 0, -1};

    Animation move;
    move.samplers.push_back(AnimationSampler{Interpolation::Linear, {0.f, 1.f}, {glm::vec4(0.f), glm::vec4(10, 0, 0, 0)}});
    move.channels.push_back(AnimationChannel{0, 0, AnimationPath::Translation});
    Animation turn;
    turn.samplers.push_back(AnimationSampler{Interpolation::Linear, {0.f, 4.f},
                                             {axisAngleXyzw({0, 1, 0}, 0.f), axisAngleXyzw({0, 1, 0}, 0.75f * kPi)}});
    turn.channels.push_back(AnimationChannel{0, 1, AnimationPath::Rotation});
    scene.animations = {move, turn};

    glm::vec3 origin0 = glm::vec3(worldFromNode(scene, 1, 0.f)[3]);
    EXPECT_NEAR(glm::distance(origin0, glm::vec3(0, 0, -1)), 0.f, 1e-5f);
    // At t=2 the parent has stopped at x=10 (clamped), the child has turned 67.5 degrees.
    glm::mat4 w = worldFromNode(scene, 1, 2.f);
    EXPECT_NEAR(glm::distance(glm::vec3(w[3]), glm::vec3(10, 0, -1)), 0.f, 1e-5f);
    float angle = 0.375f * kPi;
    glm::vec3 forward = -glm::vec3(w[2]);
    EXPECT_NEAR(glm::distance(forward, glm::vec3(-std::sin(angle), 0, -std::cos(angle))), 0.f, 1e-5f);
    // Past its end (4 s) the turn holds at 135 degrees.
    glm::vec3 late = -glm::vec3(worldFromNode(scene, 1, 9.f)[2]);
    EXPECT_NEAR(glm::distance(late, glm::vec3(-std::sin(0.75f * kPi), 0, -std::cos(0.75f * kPi))), 0.f, 1e-5f);
    // Rest transforms ignore animation.
    EXPECT_EQ(localFromNodeRest(scene.nodes[0]), glm::mat4(1.f));
}

}  // namespace
}  // namespace vpl
