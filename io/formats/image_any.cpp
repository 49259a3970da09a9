#include "io/formats/image_any.h"

#include "io/sys/regular_file.h"
#include "pipeline/error.h"

#include <OpenImageIO/imageio.h>

#include <array>
#include <limits>
#include <memory>

namespace vpl {

namespace {

std::unique_ptr<OIIO::ImageInput> openImage(const std::string& path) {
    // Checked on a descriptor as every file read (io/sys/regular_file.h): OpenImageIO would wait on a FIFO.
    if (const auto problem = regularFileProblem(path, std::numeric_limits<std::uint64_t>::max())) {
        if (problem->problem == RegularFileRead::Problem::Missing) throw InputError(SourceLoc{path}, "no such image file");
        throw InputError(SourceLoc{path}, "cannot read the image: it " + problem->why);
    }
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw InputError(SourceLoc{path}, "not a readable image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
        throw InputError(SourceLoc{path}, "not a 2D image with at least one channel");
    return in;
}

// Which stored channels become R, G, B.
std::array<int, 3> rgbChannels(const OIIO::ImageSpec& spec) {
    const auto& names = spec.channelnames;
    auto find = [&](const std::string& name) {
        for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] == name) return int(i);
        return -1;
    };
    if (find("R") >= 0 && find("G") >= 0 && find("B") >= 0) return {find("R"), find("G"), find("B")};
    // Multi-layer EXRs (Blender: "ViewLayer.Combined.R"): the first layer with all three.
    for (const auto& n : names) {
        if (n.size() < 2 || n.compare(n.size() - 2, 2, ".R") != 0) continue;
        const std::string layer = n.substr(0, n.size() - 1);
        const int r = find(layer + "R"), g = find(layer + "G"), b = find(layer + "B");
        if (r >= 0 && g >= 0 && b >= 0) return {r, g, b};
    }
    if (spec.nchannels >= 3) return {0, 1, 2};
    return {0, 0, 0};
}

// The stored alpha channel (OIIO's alpha_channel, else one named A), or -1.
int alphaChannel(const OIIO::ImageSpec& spec) {
    if (spec.alpha_channel >= 0 && spec.alpha_channel < spec.nchannels) return spec.alpha_channel;
    for (std::size_t i = 0; i < spec.channelnames.size(); ++i)
        if (spec.channelnames[i] == "A") return int(i);
    return -1;
}

template <class T>
std::vector<T> readPixels(const std::string& path, OIIO::TypeDesc type, int& w, int& h, std::array<int, 3>& rgb,
                          int& nchannels, int& alpha) {
    auto in = openImage(path);
    const OIIO::ImageSpec& spec = in->spec();
    w = spec.width;
    h = spec.height;
    nchannels = spec.nchannels;
    rgb = rgbChannels(spec);
    alpha = alphaChannel(spec);
    std::vector<T> all(std::size_t(w) * h * nchannels);
    if (!in->read_image(0, 0, 0, nchannels, type, all.data()))
        throw InputError(SourceLoc{path}, "cannot read pixels: " + in->geterror());
    in->close();
    return all;
}

}  // namespace

ImageFileInfo readImageInfo(const std::string& path) {
    auto in = openImage(path);
    const OIIO::ImageSpec& spec = in->spec();
    ImageFileInfo info;
    info.width = spec.width;
    info.height = spec.height;
    info.channels = spec.nchannels;
    info.floatingPoint = spec.format.is_floating_point();
    info.format = in->format_name();
    return info;
}

ImageRgbF readImageRgbF(const std::string& path) {
    int w = 0, h = 0, n = 0, a = -1;
    std::array<int, 3> rgb{};
    const auto all = readPixels<float>(path, OIIO::TypeDesc::FLOAT, w, h, rgb, n, a);
    ImageRgbF img{w, h, std::vector<float>(std::size_t(w) * h * 3), {}};
    if (a >= 0) img.alpha.resize(std::size_t(w) * h);
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
        for (int c = 0; c < 3; ++c) img.rgb[i * 3 + c] = all[i * n + rgb[c]];
        if (a >= 0) img.alpha[i] = all[i * n + a];
    }
    return img;
}

ImageRgba8 readImageRgba8(const std::string& path) {
    int w = 0, h = 0, n = 0, a = -1;
    std::array<int, 3> rgb{};
    const auto all = readPixels<std::uint8_t>(path, OIIO::TypeDesc::UINT8, w, h, rgb, n, a);
    ImageRgba8 img{w, h, std::vector<std::uint8_t>(std::size_t(w) * h * 4, 255)};
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
        for (int c = 0; c < 3; ++c) img.rgba[i * 4 + c] = all[i * n + rgb[c]];
        if (a >= 0) img.rgba[i * 4 + 3] = all[i * n + a];
    }
    return img;
}

ImageRgbF readEnvironmentImage(const std::string& path, long long maxTexels) {
    const ImageFileInfo info = readImageInfo(path);
    if (static_cast<long long>(info.width) * info.height > maxTexels)
        throw InputError(SourceLoc{path}, "the environment image is " + std::to_string(info.width) + " x " +
                                              std::to_string(info.height) + "; at most " + std::to_string(maxTexels) +
                                              " texels are read");
    return readImageRgbF(path);
}

}  // namespace vpl
