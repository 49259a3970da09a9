// The environment light's model: directions, the median cut (power kept,
// count, where the lights stand) and the reference's importance sampling
// (density consistent with the draws, integrating to one).
#include "pipeline/environment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace vpl {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Environment, DirectionsAndImageCoordinatesAreInverse) {
    EXPECT_NEAR(Environment::uvOf({0, 0, -1}).x, 0.5f, 1e-6f);
    EXPECT_NEAR(Environment::uvOf({1, 0, 0}).x, 0.75f, 1e-6f);
    EXPECT_NEAR(Environment::uvOf({0, 1, 0}).y, 0.f, 1e-6f);
    EXPECT_NEAR(Environment::uvOf({0, -1, 0}).y, 1.f, 1e-6f);
    for (float u : {0.1f, 0.4f, 0.6f, 0.9f})
        for (float v : {0.2f, 0.5f, 0.8f}) {
            const glm::vec2 uv = Environment::uvOf(Environment::dirOf(u, v));
            EXPECT_NEAR(uv.x, u, 1e-5f);
            EXPECT_NEAR(uv.y, v, 1e-5f);
        }
}

TEST(Environment, RefusesBadImages) {
    EXPECT_THROW(Environment::image(0, 1, {}, 1.f), std::invalid_argument);
    EXPECT_THROW(Environment::image(2, 1, {1, 1, 1}, 1.f), std::invalid_argument);
    EXPECT_THROW(Environment::image(1, 1, {1, -1, 1}, 1.f), std::invalid_argument);
    EXPECT_THROW(Environment::image(1, 1, {1, NAN, 1}, 1.f), std::invalid_argument);
}

TEST(Environment, UniformPowerIsFourPiL) {
    const Environment e = Environment::uniform({0.5f, 1.f, 2.f});
    EXPECT_NEAR(e.power().y, 4.0 * kPi, 1e-9);
    // An image of one value holds the same power: the texels' solid angles sum to 4 pi.
    const Environment img = Environment::image(37, 19, std::vector<float>(37 * 19 * 3, 1.f), 1.f);
    EXPECT_NEAR(img.power().x, 4.0 * kPi, 1e-6);
}

// The lights carry the environment's whole power, for any count.
TEST(EnvironmentLights, KeepThePowerAndTheCount) {
    const Environment sky = skyEnvironment(256, 128);
    const glm::dvec3 power = sky.power();
    for (int n : {1, 2, 5, 16, 64}) {
        const auto lights = environmentLights(sky, n);
        EXPECT_EQ(int(lights.size()), n);
        glm::dvec3 sum(0.0);
        for (const auto& l : lights) {
            sum += glm::dvec3(l.irradiance);
            EXPECT_NEAR(glm::length(l.fromDir), 1.f, 1e-5f);
        }
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c], power[c], 1e-4 * power[c]) << n << " lights";
    }
}

// The sun holds most of the sky's power: the light of most power stands on it.
TEST(EnvironmentLights, TheBrightestStandsOnTheSun) {
    const Environment sky = skyEnvironment(256, 128, 35.f, 20.f);
    const auto lights = environmentLights(sky, 16);
    const EnvironmentLight* best = &lights.front();
    for (const auto& l : lights)
        if (l.irradiance.x > best->irradiance.x) best = &l;
    const float e = 35.f * float(kPi) / 180.f;
    EXPECT_GT(glm::dot(best->fromDir, glm::vec3(std::cos(e), std::sin(e), 0.f)), std::cos(0.1f));
}

// A uniform environment cut in many lights lights a diffuse sphere evenly:
// sum_i E_i max(0, n.d_i) / pi approaches L (the white furnace on the GPU).
TEST(EnvironmentLights, UniformCutApproachesTheFurnace) {
    const Environment e = Environment::uniform(glm::vec3(1.f));
    const int counts[4] = {8, 16, 32, 64};
    double worst[4] = {0, 0, 0, 0};
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (int k = 0; k < 200; ++k) {
        const glm::vec3 n = Environment::dirOf(u(rng), std::acos(1.f - 2.f * u(rng)) / float(kPi));
        for (int c = 0; c < 4; ++c) {
            double r = 0;
            for (const auto& l : environmentLights(e, counts[c]))
                r += l.irradiance.x * std::max(0.f, glm::dot(n, l.fromDir)) / kPi;
            worst[c] = std::max(worst[c], std::abs(r - 1.0));
        }
    }
    std::printf("furnace by the cut: worst |E/pi - L| / L at 8, 16, 32, 64 lights: %.4f %.4f %.4f %.4f\n", worst[0],
                worst[1], worst[2], worst[3]);
    // Measured: 0.1756, 0.1923, 0.0744, 0.0305 (the greedy cut of 8 happens to fall better than 16).
    for (int c = 2; c < 4; ++c) EXPECT_LT(worst[c], worst[c - 1]) << counts[c] << " lights";
    EXPECT_LT(worst[3], 0.1);
}

TEST(EnvironmentLights, ABlackEnvironmentGivesNone) {
    EXPECT_TRUE(environmentLights(Environment::uniform(glm::vec3(0.f)), 8).empty());
}

// The sampler's density integrates to one and matches the density of its draws:
// E[f / pdf] over draws equals the integral of f, for f = L (the power).
TEST(EnvironmentSampler, EstimatesThePowerWithoutBias) {
    const Environment sky = skyEnvironment(128, 64, 35.f, 5.f);
    const EnvironmentSampler s(sky);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    double est = 0, pdfSum = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        float pdf = 0;
        const glm::vec3 d = s.sample(u(rng), u(rng), pdf);
        ASSERT_GT(pdf, 0.f);
        EXPECT_NEAR(s.pdf(d), pdf, 1e-3f * pdf);
        est += sky.radiance(d).y / pdf;
    }
    EXPECT_NEAR(est / n, sky.power().y, 0.01 * sky.power().y);
    // The density is constant over each texel: its integral, texel by texel, is one.
    for (int y = 0; y < 64; ++y) {
        const double omega = 2.0 * kPi / 128 * (std::cos(kPi * y / 64) - std::cos(kPi * (y + 1) / 64));
        for (int x = 0; x < 128; ++x) pdfSum += s.pdf(Environment::dirOf((x + 0.5f) / 128, (y + 0.5f) / 64)) * omega;
    }
    EXPECT_NEAR(pdfSum, 1.0, 1e-4);
}

}  // namespace
}  // namespace vpl
