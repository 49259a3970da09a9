#include "io/ocio_display.h"

#include "pipeline/error.h"

#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace OCIO = OCIO_NAMESPACE;

namespace vpl {

bool haveOpenColorIo() { return true; }

struct OcioDisplay::Impl {
    OCIO::ConstCPUProcessorRcPtr cpu;
};

namespace {

std::string listOf(int n, const std::function<const char*(int)>& name) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + std::string(name(i));
    return s.empty() ? "none" : s;
}

}  // namespace

OcioDisplay::OcioDisplay(const OcioSettings& s) : impl_(std::make_unique<Impl>()) {
    OCIO::ConstConfigRcPtr config;
    try {
        config = OCIO::Config::CreateFromFile(s.config.c_str());
        config->validate();
    } catch (const OCIO::Exception& e) {
        throw InputError(s.configWhere, "OpenColorIO config " + s.config + ": " + e.what());
    }
    bool displayKnown = false;
    for (int i = 0; i < config->getNumDisplays(); ++i) displayKnown |= s.display == config->getDisplay(i);
    if (!displayKnown)
        throw InputError(s.displayWhere, "OpenColorIO config " + s.config + " has no display '" + s.display +
                                             "'; it has: " +
                                             listOf(config->getNumDisplays(), [&](int i) { return config->getDisplay(i); }));
    bool viewKnown = false;
    const int views = config->getNumViews(s.display.c_str());
    for (int i = 0; i < views; ++i) viewKnown |= s.view == config->getView(s.display.c_str(), i);
    if (!viewKnown)
        throw InputError(s.viewWhere, "OpenColorIO config " + s.config + ": display '" + s.display +
                                          "' has no view '" + s.view + "'; it has: " +
                                          listOf(views, [&](int i) { return config->getView(s.display.c_str(), i); }));
    try {
        if (!config->getColorSpace(OCIO::ROLE_SCENE_LINEAR))
            throw OCIO::Exception("it defines no scene_linear role (the renderer's linear sRGB)");
        auto transform = OCIO::DisplayViewTransform::Create();
        transform->setSrc(OCIO::ROLE_SCENE_LINEAR);
        transform->setDisplay(s.display.c_str());
        transform->setView(s.view.c_str());
        impl_->cpu = config->getProcessor(transform)->getDefaultCPUProcessor();
    } catch (const OCIO::Exception& e) {
        throw InputError(s.configWhere, "OpenColorIO config " + s.config + ": " + e.what());
    }
}

OcioDisplay::~OcioDisplay() = default;

std::vector<std::uint8_t> OcioDisplay::displayRgba8(const std::vector<float>& linearRgb, float exposureEv) const {
    const float exposure = std::exp2(exposureEv);
    std::vector<float> rgb(linearRgb.size());
    for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = std::isfinite(linearRgb[i]) ? linearRgb[i] * exposure : 0.f;
    const long pixels = long(rgb.size() / 3);
    if (pixels > 0) {
        OCIO::PackedImageDesc image(rgb.data(), pixels, 1, 3);
        impl_->cpu->apply(image);
    }
    std::vector<std::uint8_t> out(std::size_t(pixels) * 4, 255);
    for (std::size_t i = 0; i < std::size_t(pixels); ++i)
        for (int c = 0; c < 3; ++c) {
            const float v = rgb[i * 3 + std::size_t(c)];
            out[i * 4 + std::size_t(c)] = std::uint8_t(std::lround(std::clamp(std::isfinite(v) ? v : 0.f, 0.f, 1.f) * 255.f));
        }
    return out;
}

}  // namespace vpl
