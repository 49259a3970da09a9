#include "io/formats/environment_source.h"

#include "pipeline/error.h"

#include <filesystem>
#include <stdexcept>

namespace vpl {

namespace {

EnvironmentImageReader gReader = nullptr;

}  // namespace

void setEnvironmentImageReader(EnvironmentImageReader reader) { gReader = reader; }

std::shared_ptr<const Environment> loadEnvironment(const EnvironmentSpec& spec) {
    if (!spec.present) return nullptr;
    if (spec.file.empty()) {
        Environment e = Environment::uniform(spec.color * spec.intensity);
        return std::make_shared<const Environment>(std::move(e));
    }
    if (spec.file == kGeneratedSky) {
        Environment sky = skyEnvironment(kGeneratedSkyWidth, kGeneratedSkyHeight);
        if (spec.intensity == 1.f) return std::make_shared<const Environment>(std::move(sky));
        Environment e = Environment::image(sky.width(), sky.height(), sky.texels(), spec.intensity);
        e.source = sky.source;
        return std::make_shared<const Environment>(std::move(e));
    }
    std::error_code ec;
    const auto status = std::filesystem::status(spec.file, ec);
    if (!std::filesystem::exists(status)) throw InputError(spec.fileWhere, "environment image not found: " + spec.file);
    if (std::filesystem::is_directory(status))
        throw InputError(spec.fileWhere, "environment " + spec.file + " is a folder, not an image (.exr, .hdr)");
    if (!gReader)
        throw InputError(spec.fileWhere, "environment " + spec.file +
                                             ": this program reads no image files (it is built without "
                                             "OpenImageIO); use generated:sky or a color");
    ImageRgbF img = gReader(spec.file, kMaxEnvironmentTexels);
    try {
        Environment e = Environment::image(img.width, img.height, std::move(img.rgb), spec.intensity);
        e.source = spec.file;
        return std::make_shared<const Environment>(std::move(e));
    } catch (const std::invalid_argument& err) {
        throw InputError(spec.fileWhere, "environment " + spec.file + ": " + err.what());
    }
}

}  // namespace vpl
