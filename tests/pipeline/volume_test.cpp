// The volume model (pipeline/volume.h) against closed forms: a constant box's
// transmittance is exp(-sigma_t * density * chord) for chords known from the
// geometry (axis, diagonal, 45 degrees, starting or ending inside, a rotated
// box); a linear density ramp's optical depth is a trapezoid the midpoint rule
// integrates exactly when its kinks fall on step boundaries; the
// Henyey-Greenstein phase integrates to 1 over the sphere for any g and is
// 1/(4 pi) for g = 0.
#include "pipeline/volume.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace vpl;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A [0,2] x [0,1] x [0,3] box of density 0.7, sigma_s 0.5, sigma_a 0.3 (sigma_t 0.8).
Volume testBox(const glm::mat4& worldFromBox = glm::mat4(1.f)) {
    Volume v = makeBoxVolume({0, 0, 0}, {2, 1, 3}, 0.7f, worldFromBox);
    v.sigmaS = 0.5f;
    v.sigmaA = 0.3f;
    v.validate();
    return v;
}

double expected(double chord) { return std::exp(-0.8 * 0.7 * chord); }

}  // namespace

TEST(Volume, ConstantBoxTransmittanceIsExpOfExtinctionTimesChord) {
    const Volume v = testBox();
    constexpr float kFar = 1e30f;
    // Along x through the middle: the chord is the box's width, 2.
    EXPECT_NEAR(transmittance(v, {-5, 0.5f, 1.5f}, {1, 0, 0}, 0, kFar), expected(2.0), 1e-6);
    // Corner to corner: sqrt(2^2 + 1^2 + 3^2).
    const glm::vec3 diag = glm::normalize(glm::vec3(2, 1, 3));
    EXPECT_NEAR(transmittance(v, -diag, diag, 0, kFar), expected(std::sqrt(14.0)), 1e-6);
    // 45 degrees in xz, entering the x = 0 face at z = 0.5, leaving x = 2 at z = 2.5: 2 sqrt 2.
    const glm::vec3 d45 = glm::normalize(glm::vec3(1, 0, 1));
    EXPECT_NEAR(transmittance(v, {-1, 0.5f, -0.5f}, d45, 0, kFar), expected(2.0 * std::sqrt(2.0)), 1e-6);
    // Starting inside at the centre, leaving through y = 1: 0.5.
    EXPECT_NEAR(transmittance(v, {1, 0.5f, 1.5f}, {0, 1, 0}, 0, kFar), expected(0.5), 1e-6);
    // Ending inside: from outside to the centre along z, 1.5 inside.
    EXPECT_NEAR(transmittance(v, {1, 0.5f, -4}, {0, 0, 1}, 0, 5.5f), expected(1.5), 1e-6);
    // Missing the box, or a segment wholly before it: nothing is absorbed.
    EXPECT_EQ(transmittance(v, {-5, 2, 1.5f}, {1, 0, 0}, 0, kFar), 1.f);
    EXPECT_EQ(transmittance(v, {-5, 0.5f, 1.5f}, {1, 0, 0}, 0, 4.f), 1.f);
    // The same chord, 1, from a ray that leaves the box backwards (t < 0 is not part of the segment).
    EXPECT_NEAR(transmittance(v, {1, 0.5f, 1.5f}, {-1, 0, 0}, 0, kFar), expected(1.0), 1e-6);
}

TEST(Volume, RotatedAndTranslatedBoxKeepsItsChords) {
    // Turned 90 degrees about z and moved: the box's x side (2) now lies along world y.
    const glm::mat4 m = glm::rotate(glm::translate(glm::mat4(1.f), glm::vec3(10, -3, 4)), float(kPi / 2), {0, 0, 1});
    const Volume v = testBox(m);
    const glm::vec3 centre(m * glm::vec4(1, 0.5f, 1.5f, 1));
    EXPECT_NEAR(transmittance(v, centre - glm::vec3(0, 9, 0), {0, 1, 0}, 0, 1e30f), expected(2.0), 1e-5);
    EXPECT_NEAR(transmittance(v, centre - glm::vec3(9, 0, 0), {1, 0, 0}, 0, 1e30f), expected(1.0), 1e-5);
    glm::vec3 lo, hi;
    v.worldBounds(lo, hi);
    EXPECT_NEAR(hi.y - lo.y, 2.f, 1e-5f);
    EXPECT_NEAR(hi.x - lo.x, 1.f, 1e-5f);
    EXPECT_NEAR(densityAt(v, centre), 0.7f, 1e-6f);
}

TEST(Volume, LinearRampOpticalDepthMatchesTheTrapezoid) {
    // 8 voxels along x holding a*(i+0.5): trilinear is a*x between the first and
    // last centres, and clamped (constant) in the half voxel at each end.
    Volume v;
    v.name = "ramp";
    v.nx = 8;
    v.ny = v.nz = 1;
    const float a = 0.25f;
    for (int i = 0; i < 8; ++i) v.density.push_back(a * (float(i) + 0.5f));
    v.sigmaS = 1.f;
    v.sigmaA = 0.f;
    v.validate();
    EXPECT_FALSE(v.constant());
    const double depth = 0.5 * (0.5 * a) + a * (7.5 * 7.5 - 0.5 * 0.5) / 2 + 0.5 * (7.5 * a);
    EXPECT_NEAR(transmittance(v, {-1, 0.5f, 0.5f}, {1, 0, 0}, 0, 1e30f, 0.5f), std::exp(-depth), 1e-5);
    // Voxel centres return their values; between two centres, the mean.
    EXPECT_FLOAT_EQ(densityAtGrid(v, {3.5f, 0.5f, 0.5f}), a * 3.5f);
    EXPECT_FLOAT_EQ(densityAtGrid(v, {4.0f, 0.2f, 0.9f}), a * 4.0f);
    EXPECT_EQ(densityAtGrid(v, {8.01f, 0.5f, 0.5f}), 0.f);
    EXPECT_EQ(densityAtGrid(v, {4.f, -0.01f, 0.5f}), 0.f);
    EXPECT_FLOAT_EQ(v.majorant(), a * 7.5f);
}

TEST(Volume, HenyeyGreensteinIntegratesToOneOverTheSphere) {
    for (float g : {-0.9f, -0.5f, 0.f, 0.3f, 0.8f, 0.95f}) {
        // 2 pi * integral over cos theta in [-1, 1], midpoint rule.
        const int n = 400000;
        double sum = 0;
        for (int i = 0; i < n; ++i) sum += hgPhase(float(-1.0 + (i + 0.5) * 2.0 / n), g);
        EXPECT_NEAR(2 * kPi * sum * 2.0 / n, 1.0, 1e-3) << "g = " << g;
    }
    for (float c : {-1.f, -0.3f, 0.f, 0.7f, 1.f}) EXPECT_NEAR(hgPhase(c, 0.f), 1.0 / (4 * kPi), 1e-7);
    // Positive g scatters forward: more at cos = 1 than at cos = -1.
    EXPECT_GT(hgPhase(1.f, 0.5f), hgPhase(-1.f, 0.5f));
}

TEST(Volume, AlbedoAndDensityScaleBecomeCoefficients) {
    float s, a;
    coefficientsFromAlbedo(0.8f, 2.5f, s, a);
    EXPECT_FLOAT_EQ(s, 2.f);
    EXPECT_NEAR(a, 0.5f, 1e-6f);
}

TEST(Volume, ValidateRefusesWhatBreaksTheRules) {
    Volume ok = testBox();
    EXPECT_NO_THROW(ok.validate());
    Volume v = ok;
    v.density = {-1.f};
    EXPECT_THROW(v.validate(), std::invalid_argument);
    v = ok;
    v.density = {std::nanf("")};
    EXPECT_THROW(v.validate(), std::invalid_argument);
    v = ok;
    v.g = 1.f;
    EXPECT_THROW(v.validate(), std::invalid_argument);
    v = ok;
    v.worldFromGrid[2] = glm::vec4(0.f);
    EXPECT_THROW(v.validate(), std::invalid_argument);
    v = ok;
    v.density.push_back(1.f);
    EXPECT_THROW(v.validate(), std::invalid_argument);
    v = ok;
    v.sigmaA = -0.1f;
    EXPECT_THROW(v.validate(), std::invalid_argument);
}
