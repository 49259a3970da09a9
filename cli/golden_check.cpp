#include "cli/golden_check.h"

#include "io/formats/image_io.h"
#include "io/sys/atomic_file.h"
#include "io/sys/regular_file.h"
#include "pipeline/error.h"
#include "pipeline/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace vpl::cli {

namespace {

namespace fs = std::filesystem;

// The top of the heat map's ramp, and the difference image's gain.
constexpr double kHeatMaxDe00 = 10.0;
constexpr int kDiffGain = 8;
// How many of the worst frames the summary names.
constexpr std::size_t kWorstNamed = 3;

struct FrameCheck {
    std::string stem;
    double de00 = 0;         // mean CIEDE2000 of the PNGs
    double relMse = -1;      // of the EXRs; -1 where not compared
    std::string problem;     // why it failed; "" = passed
};

// A frame this run wrote, for --update-goldens to copy (a regular file, as every file read).
std::vector<std::uint8_t> readBytes(const std::string& path) {
    std::vector<std::uint8_t> bytes;
    const RegularFileRead r = readRegularFile(path, std::uint64_t(4) << 30, &bytes);
    if (!r.ok()) throw RuntimeFailure("cannot read " + path + ": it " + r.why);
    return bytes;
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// |frame - golden| per channel, times kDiffGain, opaque.
ImageRgba8 differenceImage(const ImageRgba8& a, const ImageRgba8& b) {
    ImageRgba8 d{a.width, a.height, std::vector<std::uint8_t>(a.rgba.size(), 255)};
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        if (i % 4 == 3) continue;
        d.rgba[i] = std::uint8_t(std::min(255, kDiffGain * std::abs(int(a.rgba[i]) - int(b.rgba[i]))));
    }
    return d;
}

FrameCheck checkFrame(const std::string& outFolder, const std::string& stem, bool exr, const GoldenCheck& check) {
    FrameCheck r;
    r.stem = stem;
    const std::string png = outFolder + "/" + stem + ".png", goldenPng = check.folder + "/" + stem + ".png";
    std::error_code ec;
    if (!fs::is_regular_file(goldenPng, ec)) {
        r.problem = "no golden " + goldenPng;
        return r;
    }
    const ImageRgba8 image = readPng(png), golden = readPng(goldenPng);
    if (image.width != golden.width || image.height != golden.height) {
        r.problem = "is " + std::to_string(image.width) + "x" + std::to_string(image.height) + ", its golden " +
                    std::to_string(golden.width) + "x" + std::to_string(golden.height);
        return r;
    }
    const std::vector<float> de = deltaE00PerPixel(image.rgba, golden.rgba);
    r.de00 = distributionOf(de).mean;
    const double maxDe00 = check.maxDe00.value_or(kDefaultMaxDe00);
    if (!(r.de00 <= maxDe00)) r.problem = "mean dE00 " + number(r.de00) + " > " + number(maxDe00);
    const std::string goldenExr = check.folder + "/" + stem + ".exr";
    if (exr && fs::is_regular_file(goldenExr, ec)) {
        const ImageRgbF a = readExr(outFolder + "/" + stem + ".exr"), b = readExr(goldenExr);
        if (a.rgb.size() == b.rgb.size()) {
            const RadianceErrors e = radianceErrors(a.rgb, b.rgb);
            const bool nonFinite = e.nonFiniteImagePixels > 0 || e.nonFiniteReferencePixels > 0;
            r.relMse = nonFinite ? std::numeric_limits<double>::infinity() : e.relMse();
            const double maxRelMse = check.maxRelMse.value_or(kDefaultMaxRelMse);
            if (!(r.relMse <= maxRelMse))
                r.problem += (r.problem.empty() ? "" : ", ") + std::string("rel. MSE ") + number(r.relMse) + " > " +
                             number(maxRelMse);
        }
    }
    if (!r.problem.empty()) {
        writePng(outFolder + "/" + stem + "_diff.png", differenceImage(image, golden));
        writePng(outFolder + "/" + stem + "_heat.png",
                 ImageRgba8{image.width, image.height, falseColourImage(de, kHeatMaxDe00)});
    }
    return r;
}

}  // namespace

bool checkAgainstGoldens(const std::string& outFolder, const std::vector<std::string>& stems, bool exr,
                         const GoldenCheck& check) {
    if (check.update) {
        ensureWritableFolder(check.folder);
        for (const auto& stem : stems)
            for (const char* ext : {".png", ".exr"}) {
                if (std::string(ext) == ".exr" && !exr) continue;
                writeFileAtomic(check.folder + "/" + stem + ext, readBytes(outFolder + "/" + stem + ext));
            }
        std::fprintf(stderr, "vplpool: wrote %zu golden frame%s to %s\n", stems.size(), stems.size() == 1 ? "" : "s",
                     check.folder.c_str());
        return true;
    }
    std::vector<FrameCheck> results;
    for (const auto& stem : stems) results.push_back(checkFrame(outFolder, stem, exr, check));
    std::vector<const FrameCheck*> failed;
    bool missing = false;
    for (const auto& r : results)
        if (!r.problem.empty()) {
            failed.push_back(&r);
            missing = missing || r.problem.rfind("no golden", 0) == 0;
        }
    std::fprintf(stderr, "vplpool: check against %s: %zu of %zu frames pass\n", check.folder.c_str(),
                 results.size() - failed.size(), results.size());
    for (const FrameCheck* r : failed) std::fprintf(stderr, "  %s: %s\n", r->stem.c_str(), r->problem.c_str());
    if (!failed.empty() && !missing)
        std::fprintf(stderr, "  difference images and heat maps: %s/<frame>_diff.png, <frame>_heat.png\n",
                     outFolder.c_str());
    if (missing)
        std::fprintf(stderr, "  to accept this run's frames as golden: the same command with --update-goldens\n");
    std::vector<const FrameCheck*> worst;
    for (const auto& r : results) worst.push_back(&r);
    std::sort(worst.begin(), worst.end(), [](const FrameCheck* a, const FrameCheck* b) { return a->de00 > b->de00; });
    if (worst.size() > kWorstNamed) worst.resize(kWorstNamed);
    std::string line;
    for (const FrameCheck* r : worst) {
        line += (line.empty() ? "" : ", ") + r->stem + " " + number(r->de00);
        if (r->relMse >= 0) line += " (rel. MSE " + number(r->relMse) + ")";
    }
    std::fprintf(stderr, "  worst mean dE00: %s\n", line.c_str());
    return failed.empty();
}

}  // namespace vpl::cli
