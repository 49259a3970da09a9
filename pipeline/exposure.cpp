#include "pipeline/exposure.h"

#include <algorithm>
#include <cmath>

namespace vpl {

std::optional<float> meteredExposureEv(const std::vector<float>& linearRgb, const std::vector<float>& coverageXyzw) {
    const std::size_t n = linearRgb.size() / 3;
    const bool everyPixel = coverageXyzw.size() != n * 4;
    std::vector<float> lum;
    lum.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (!everyPixel && !(coverageXyzw[i * 4 + 3] > 0.f)) continue;
        const float y = 0.2126f * linearRgb[i * 3] + 0.7152f * linearRgb[i * 3 + 1] + 0.0722f * linearRgb[i * 3 + 2];
        if (std::isfinite(y) && y >= 0.f) lum.push_back(y);
    }
    if (lum.empty()) return std::nullopt;
    // Nearest rank: the ceil(0.99 n)-th smallest (less a hair, so 0.99 x 100 is 99, not 100).
    const auto rank = std::max<std::size_t>(
        1, std::size_t(std::ceil(kMeteredPercentile * double(lum.size()) - 1e-9))) - 1;
    std::nth_element(lum.begin(), lum.begin() + std::ptrdiff_t(rank), lum.end());
    const double bright = lum[rank];
    if (!(bright > 0.0)) return std::nullopt;  // the object is unlit (or lit on under 1% of it)
    return float(std::clamp(std::log2(1.0 / bright), -64.0, 64.0));
}

}  // namespace vpl
