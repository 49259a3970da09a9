// exposure_ev: auto's metering rule (pipeline/exposure.h) on hand-made frames
// whose 99th-percentile luminance is known.
#include "pipeline/exposure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace vpl;

namespace {

// n grey pixels of radiance 0.01, 0.02, ... n/100, every one covered.
std::vector<float> ramp(int n) {
    std::vector<float> rgb;
    for (int i = 1; i <= n; ++i) rgb.insert(rgb.end(), 3, 0.01f * float(i));
    return rgb;
}

std::vector<float> covered(int n, int uncoveredFrom = -1) {
    std::vector<float> xyzw(std::size_t(n) * 4, 0.f);
    for (int i = 0; i < n; ++i) xyzw[std::size_t(i) * 4 + 3] = (uncoveredFrom < 0 || i < uncoveredFrom) ? 1.f : 0.f;
    return xyzw;
}

}  // namespace

// 100 pixels 0.01..1.00: the 99th smallest is 0.99, exposed to 1.0.
TEST(Exposure, The99thPercentileIsExposedToOne) {
    const auto ev = meteredExposureEv(ramp(100), covered(100));
    ASSERT_TRUE(ev);
    EXPECT_NEAR(*ev, std::log2(1.f / 0.99f), 1e-5f);
    // Four times the light: two stops less.
    auto brighter = ramp(100);
    for (float& v : brighter) v *= 4.f;
    EXPECT_NEAR(*meteredExposureEv(brighter, covered(100)), *ev - 2.f, 1e-5f);
}

// The background does not count: 100 covered pixels as above, then 100
// uncovered ones far brighter; with no coverage given, every pixel counts.
TEST(Exposure, OnlyCoveredPixelsAreMetered) {
    auto rgb = ramp(100);
    for (int i = 0; i < 100; ++i) rgb.insert(rgb.end(), 3, 50.f);
    EXPECT_NEAR(*meteredExposureEv(rgb, covered(200, 100)), std::log2(1.f / 0.99f), 1e-5f);
    EXPECT_NEAR(*meteredExposureEv(rgb, {}), std::log2(1.f / 50.f), 1e-5f);
}

TEST(Exposure, NothingToMeterGivesNoValueAndNonFiniteIsSkipped) {
    EXPECT_FALSE(meteredExposureEv(ramp(10), covered(10, 0)));                     // nothing covered
    EXPECT_FALSE(meteredExposureEv(std::vector<float>(30, 0.f), covered(10)));     // nothing lit
    auto rgb = ramp(100);
    rgb[0] = std::numeric_limits<float>::quiet_NaN();
    rgb[3] = std::numeric_limits<float>::infinity();
    const auto ev = meteredExposureEv(rgb, covered(100));
    ASSERT_TRUE(ev);
    EXPECT_TRUE(std::isfinite(*ev));
    // Clamped to the config's range.
    EXPECT_EQ(*meteredExposureEv(std::vector<float>(3, 1e-30f), {}), 64.f);
}
