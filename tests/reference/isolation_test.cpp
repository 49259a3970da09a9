// The reference's isolation settings (ReferenceSettings::bounceMin/Max and
// indirectClamp), which docs/accuracy.md uses to find where the GPU's missing
// indirect light goes. With one seed the paths are the same in every run, so
// a split of the first bounce's length into near and far adds up to the whole,
// pixel by pixel, and the GPU's clamp applied to the truth can only remove light.
#include "io/formats/scene_source.h"
#include "pipeline/error.h"
#include "pipeline/frame.h"
#include "reference/reference_renderer.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace vpl;

namespace {

constexpr int kSize = 32;

struct Lit {
    Scene scene = loadScene("generated:relic_room");
    Config cfg;
    FrameSetup frame;
    Lit() {
        cfg.scenePath = "generated:relic_room";
        cfg.width = cfg.height = kSize;
        LightSpec spot;
        spot.type = LightType::Spot;
        spot.position = glm::vec3(-1.4f, 2.4f, 1.2f);
        spot.target = glm::vec3(0.f, 1.05f, 0.f);
        spot.intensity = 30.f;
        spot.innerConeRad = glm::radians(25.f);
        spot.outerConeRad = glm::radians(40.f);
        cfg.lights.push_back(spot);
        frame = resolveFrame(scene, cfg, 0);
    }
    std::vector<float> render(const ref::ReferenceSettings& s) const {
        return ref::ReferenceRenderer(scene, cfg.render, s, kSize, kSize).render(frame).linearRgb;
    }
};

ref::ReferenceSettings base() {
    ref::ReferenceSettings s;
    s.samplesPerPixel = 64;
    s.seed = 5;
    return s;
}

double sum(const std::vector<float>& v) {
    double t = 0;
    for (float x : v) t += x;
    return t;
}

TEST(ReferenceIsolation, NearAndFarBouncesAddUpToTheWhole) {
    const Lit lit;
    ref::ReferenceSettings direct = base();
    direct.bounces = 0;
    const std::vector<float> d = lit.render(direct), all = lit.render(base());
    ref::ReferenceSettings near = base(), far = base();
    near.bounceMax = far.bounceMin = 0.1f;
    const std::vector<float> n = lit.render(near), f = lit.render(far);
    double worst = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
        // each image is direct + its part of the indirect light
        const double parts = double(n[i]) + f[i] - d[i];
        worst = std::max(worst, std::abs(parts - all[i]) / (std::abs(all[i]) + 1e-3));
    }
    EXPECT_LT(worst, 1e-4) << "near + far - direct should be the whole image";
    const double nearShare = (sum(n) - sum(d)) / (sum(all) - sum(d));
    std::printf("[ measured ] indirect light over first bounces shorter than 0.1 of the radius: %.3f\n", nearShare);
    EXPECT_GT(nearShare, 0.01);
    EXPECT_LT(nearShare, 0.99);
}

TEST(ReferenceIsolation, TheClampOnlyRemovesLightAndNoneChangesNothing) {
    const Lit lit;
    const std::vector<float> all = lit.render(base());
    ref::ReferenceSettings none = base();
    none.bounceMin = 0.f;
    none.indirectClamp = 0.f;
    EXPECT_EQ(lit.render(none), all) << "the defaults must change nothing";
    ref::ReferenceSettings clamped = base();
    clamped.indirectClamp = 0.2f;
    const std::vector<float> c = lit.render(clamped);
    std::size_t above = 0;
    for (std::size_t i = 0; i < all.size(); ++i) above += c[i] > all[i] * (1 + 1e-5f) + 1e-7f;
    EXPECT_EQ(above, 0u) << "a clamp weight is at most 1";
    EXPECT_LT(sum(c), 0.999 * sum(all)) << "a clamp of 0.2 of the radius should remove some light";
}

TEST(ReferenceIsolation, BadRangesAndClampsAreRefusedNamingTheOption) {
    const Lit lit;
    auto expectRefused = [&](ref::ReferenceSettings s, const char* option) {
        try {
            ref::ReferenceRenderer(lit.scene, lit.cfg.render, s, kSize, kSize);
            ADD_FAILURE() << "accepted a bad " << option;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
        }
    };
    ref::ReferenceSettings s = base();
    s.bounceMin = 0.5f, s.bounceMax = 0.5f;
    expectRefused(s, "--bounce-range");
    s = base();
    s.bounceMin = -1.f;
    expectRefused(s, "--bounce-range");
    s = base();
    s.indirectClamp = -0.1f;
    expectRefused(s, "--indirect-clamp");
}

}  // namespace
