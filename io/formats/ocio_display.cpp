#include "io/formats/ocio_display.h"

#include "io/sys/regular_file.h"
#include "pipeline/content_hash.h"
#include "pipeline/error.h"

#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>

namespace OCIO = OCIO_NAMESPACE;

namespace vpl {

bool haveOpenColorIo() { return true; }

struct OcioDisplay::Impl {
    OCIO::ConstCPUProcessorRcPtr cpu;
    std::string fingerprint;
};

namespace {

// A config is a YAML text; its LUTs are data files (ACES' largest are some tens of MiB).
constexpr std::uint64_t kMaxOcioConfigBytes = std::uint64_t(16) << 20;
constexpr std::uint64_t kMaxLutBytes = std::uint64_t(1) << 30;

std::string listOf(int n, const std::function<const char*(int)>& name) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + std::string(name(i));
    return s.empty() ? "none" : s;
}

// Every FileTransform's source in `t`, group members included.
void collectFileSources(const OCIO::ConstTransformRcPtr& t, std::set<std::string>& out) {
    if (!t) return;
    if (const auto file = OCIO::DynamicPtrCast<const OCIO::FileTransform>(t)) {
        if (file->getSrc() && *file->getSrc()) out.insert(file->getSrc());
    } else if (const auto group = OCIO::DynamicPtrCast<const OCIO::GroupTransform>(t)) {
        for (int i = 0; i < group->getNumTransforms(); ++i) collectFileSources(group->getTransform(i), out);
    }
}

// The LUT files any of the config's colour spaces, looks, view transforms and named
// transforms reads, resolved as OpenColorIO resolves them; a source it cannot find is left
// to OpenColorIO, which names it if the display and view use it.
std::set<std::string> lutFiles(const OCIO::ConstConfigRcPtr& config) {
    std::set<std::string> sources;
    const int spaces = config->getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL);
    for (int i = 0; i < spaces; ++i) {
        const auto cs = config->getColorSpace(
            config->getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL, i));
        if (!cs) continue;
        collectFileSources(cs->getTransform(OCIO::COLORSPACE_DIR_TO_REFERENCE), sources);
        collectFileSources(cs->getTransform(OCIO::COLORSPACE_DIR_FROM_REFERENCE), sources);
    }
    for (int i = 0; i < config->getNumLooks(); ++i)
        if (const auto look = config->getLook(config->getLookNameByIndex(i))) {
            collectFileSources(look->getTransform(), sources);
            collectFileSources(look->getInverseTransform(), sources);
        }
    for (int i = 0; i < config->getNumViewTransforms(); ++i)
        if (const auto vt = config->getViewTransform(config->getViewTransformNameByIndex(i))) {
            collectFileSources(vt->getTransform(OCIO::VIEWTRANSFORM_DIR_TO_REFERENCE), sources);
            collectFileSources(vt->getTransform(OCIO::VIEWTRANSFORM_DIR_FROM_REFERENCE), sources);
        }
    for (int i = 0; i < config->getNumNamedTransforms(OCIO::NAMEDTRANSFORM_ALL); ++i)
        if (const auto nt =
                config->getNamedTransform(config->getNamedTransformNameByIndex(OCIO::NAMEDTRANSFORM_ALL, i))) {
            collectFileSources(nt->getTransform(OCIO::TRANSFORM_DIR_FORWARD), sources);
            collectFileSources(nt->getTransform(OCIO::TRANSFORM_DIR_INVERSE), sources);
        }
    std::set<std::string> files;
    const auto context = config->getCurrentContext();
    for (const auto& src : sources) {
        try {
            files.insert(context->resolveFileLocation(src.c_str()));
        } catch (const OCIO::Exception&) {
        }
    }
    return files;
}

// OpenColorIO's parse errors quote the line they stopped at, and a file named as a LUT may
// hold anything (a token, a password): every quoted fragment of a message that a LUT file
// holds is cut out, so that messages never quote a file's bytes.
std::string withoutFileBytes(std::string message, const std::vector<std::string>& lutBytes) {
    static const std::string kCut = "(a line of the file, not shown)";
    for (const char quote : {'\'', '"'}) {
        std::size_t from = 0;
        while ((from = message.find(quote, from)) != std::string::npos) {
            const std::size_t to = message.find(quote, from + 1);
            if (to == std::string::npos) break;
            const std::string fragment = message.substr(from + 1, to - from - 1);
            bool inFile = false;
            for (const auto& bytes : lutBytes)
                inFile = inFile || (!fragment.empty() && bytes.find(fragment) != std::string::npos);
            if (!inFile) {
                from = to + 1;
                continue;
            }
            message.replace(from, to - from + 1, kCut);
            from += kCut.size();
        }
    }
    return message;
}

}  // namespace

OcioDisplay::OcioDisplay(const OcioSettings& s) : impl_(std::make_unique<Impl>()) {
    // Read here rather than by OpenColorIO, which would open a FIFO and wait for ever: a
    // regular file only, its bytes hashed, as every LUT's, for runs to compare.
    RegularFileRead text = readRegularFile(s.config, kMaxOcioConfigBytes);
    if (!text.ok()) throw InputError(s.configWhere, "OpenColorIO config " + s.config + " " + text.why);
    ContentHash hash;
    hash.add(text.bytes);
    std::vector<std::string> lutBytes;
    OCIO::ConstConfigRcPtr config;
    try {
        std::istringstream in(text.bytes);
        OCIO::ConfigRcPtr editable = OCIO::Config::CreateFromStream(in)->createEditableCopy();
        // Relative search paths resolve against the config's folder, as CreateFromFile has them.
        editable->setWorkingDir(std::filesystem::path(s.config).parent_path().string().c_str());
        config = editable;
        config->validate();
    } catch (const OCIO::Exception& e) {
        throw InputError(s.configWhere, "OpenColorIO config " + s.config + ": " + e.what());
    }
    for (const std::string& file : lutFiles(config)) {
        RegularFileRead lut = readRegularFile(file, kMaxLutBytes);
        if (!lut.ok())
            throw InputError(s.configWhere,
                             "OpenColorIO config " + s.config + ": the LUT file " + file + " it names " + lut.why);
        hash.add(file);
        hash.add(lut.bytes);
        lutBytes.push_back(std::move(lut.bytes));
    }
    impl_->fingerprint = hash.hex();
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
        throw InputError(s.configWhere, "OpenColorIO config " + s.config + ": " + withoutFileBytes(e.what(), lutBytes));
    }
}

OcioDisplay::~OcioDisplay() = default;

const std::string& OcioDisplay::fingerprint() const { return impl_->fingerprint; }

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
