// `vplpool compare A B`: image metrics (pipeline/metrics.h) between an image
// and its reference, or between two folders of frames paired by file name.
// Radiance metrics come from float images (EXR), CIEDE2000 from display images
// (PNG). Exit codes: 0 within the thresholds, 3 past one, 2 bad input.
#include "cli/commands.h"
#include "io/formats/image_any.h"
#include "io/formats/image_io.h"
#include "io/record/run_folder.h"
#include "io/sys/atomic_file.h"
#include "io/sys/folder_rules.h"
#include "pipeline/metrics.h"
#include "pipeline/sequence.h"
#include "run/batch.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

namespace vpl::cli {

namespace {

namespace fs = std::filesystem;

// Scales of the false-colour difference images: the top of the ramp.
constexpr double kDiffMaxDe00 = 10.0;
constexpr double kDiffMaxRelative = 1.0;

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// One frame's files: the radiance image (EXR) and the display image (PNG), either may be absent.
struct FramePaths {
    std::string exr, png;
};

struct FrameResult {
    std::string name;
    bool hasRadiance = false, hasDisplay = false;
    RadianceErrors radiance;
    Distribution de00;
};

void checkSameSize(const std::string& a, int aw, int ah, const std::string& b, int bw, int bh) {
    if (aw != bw || ah != bh)
        throw InputError(SourceLoc{a}, "size " + std::to_string(aw) + "x" + std::to_string(ah) + " differs from " + b +
                                           " (" + std::to_string(bw) + "x" + std::to_string(bh) + ")");
}

struct Comparison {
    std::vector<FrameResult> frames;
    RadianceErrors allRadiance;
    std::vector<float> allDe00;
    int radianceFrames = 0, displayFrames = 0;
};

// Compares one pair; writes the difference image when diffPath is set:
// per-pixel CIEDE2000 when the display images exist, else relative error.
FrameResult compareFrame(const std::string& name, const FramePaths& a, const FramePaths& b, const std::string& diffPath,
                         Comparison& all) {
    FrameResult r;
    r.name = name;
    int w = 0, h = 0;
    std::vector<float> diffValues;
    double diffScale = 0;
    if (!a.exr.empty() && !b.exr.empty()) {
        const ImageRgbF x = readImageRgbF(a.exr), y = readImageRgbF(b.exr);
        checkSameSize(a.exr, x.width, x.height, b.exr, y.width, y.height);
        r.hasRadiance = true;
        r.radiance = radianceErrors(x.rgb, y.rgb);
        all.allRadiance.merge(r.radiance);
        ++all.radianceFrames;
        w = x.width, h = x.height;
        diffValues = relativeErrorPerPixel(x.rgb, y.rgb);
        diffScale = kDiffMaxRelative;
    }
    if (!a.png.empty() && !b.png.empty()) {
        const ImageRgba8 x = readImageRgba8(a.png), y = readImageRgba8(b.png);
        checkSameSize(a.png, x.width, x.height, b.png, y.width, y.height);
        if (r.hasRadiance) checkSameSize(a.png, x.width, x.height, a.exr, w, h);
        r.hasDisplay = true;
        std::vector<float> de = deltaE00PerPixel(x.rgba, y.rgba);
        all.allDe00.insert(all.allDe00.end(), de.begin(), de.end());
        ++all.displayFrames;
        r.de00 = distributionOf(de);
        w = x.width, h = x.height;
        diffValues = std::move(de);
        diffScale = kDiffMaxDe00;
    }
    if (!diffPath.empty() && !diffValues.empty())
        writePng(diffPath, ImageRgba8{w, h, falseColourImage(diffValues, diffScale)});
    all.frames.push_back(r);
    return r;
}

// A run folder's output settings, from the output pattern its run.json records (render,
// reference and farm merge write one); nullopt for a folder that holds no run.json.
std::optional<OutputSettings> runOutputOf(const std::string& folder) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(fs::path(folder) / "run.json", ec))) return std::nullopt;
    const nlohmann::json run = nlohmann::json::parse(readRunJsonText(folder + "/run.json"), nullptr, false);
    const nlohmann::json::json_pointer at("/resolved_config/output/pattern");
    if (!run.is_object() || !run.contains(at) || !run[at].is_string())
        throw InputError(SourceLoc{folder + "/run.json"}, "records no output pattern (resolved_config.output.pattern): "
                                                          "not a run report this vplpool wrote");
    OutputSettings output;
    output.pattern = run[at].get<std::string>();
    return output;
}

// The frames of a folder by stem: for a run folder, the .exr and .png files its output pattern
// names; for any other, its .exr and .png files but difference images.
std::map<std::string, FramePaths> framesIn(const std::string& folder) {
    const std::optional<OutputSettings> run = runOutputOf(folder);
    std::map<std::string, FramePaths> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
        if (!e.is_regular_file()) continue;
        const std::string ext = lower(e.path().extension().string());
        if (ext != ".exr" && ext != ".png") continue;
        const std::string stem = e.path().stem().string();
        if (run ? frameOfFileName(*run, e.path().filename().string()) < 0
                : stem.size() > 5 && stem.compare(stem.size() - 5, 5, "_diff") == 0)
            continue;
        (ext == ".exr" ? out[stem].exr : out[stem].png) = e.path().string();
    }
    if (ec) throw InputError(SourceLoc{folder}, "cannot list the folder: " + ec.message());
    return out;
}

// "frame_0004 ... frame_0035" (or the one name), for notes.
std::string spanOf(const std::vector<std::string>& stems) {
    return stems.size() == 1 ? stems.front() : stems.front() + " ... " + stems.back();
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// The difference images must not land on an input (it would be replaced) or, for folders, in
// or around a folder compared (the next compare of it would find them among its frames): the
// rule of every folder a command writes (io/sys/folder_rules.h).
void checkDiffTarget(const std::string& diff, const std::string& a, const std::string& b, bool folders) {
    const SourceLoc where{"--diff"};
    if (folders) {
        checkFolderToWrite(FolderUse{diff, where, "difference images folder"}, {}, "",
                           {FolderUse{a, SourceLoc{a}, "folder compared"}, FolderUse{b, SourceLoc{b}, "folder compared"}});
        return;
    }
    const fs::path target = canonicalFolder(diff);
    for (const auto& input : {a, b})
        if (target == canonicalFolder(input))
            throw InputError(where, "'" + diff + "' is the input " + input + ": difference images go to a path of their own");
}

void printRow(const std::string& name, bool radiance, const RadianceErrors& e, bool display, const Distribution& d) {
    const std::string nonFinite = radiance ? std::to_string(e.nonFiniteImagePixels) + "/" +
                                                 std::to_string(e.nonFiniteReferencePixels)
                                           : "-";
    std::printf("%-24s %12s %12s %12s %10s %10s %14s\n", name.c_str(), radiance ? fmt(e.relMse()).c_str() : "-",
                radiance ? fmt(e.rmse()).c_str() : "-", radiance ? fmt(e.maxAbs).c_str() : "-",
                display ? fmt(d.mean).c_str() : "-", display ? fmt(d.p95).c_str() : "-", nonFinite.c_str());
}

}  // namespace

int runCompare(const CompareOptions& o) {
    if (o.maxRelMse && !(*o.maxRelMse >= 0)) throw InputError(SourceLoc{"--max-relmse"}, "must be >= 0");
    if (o.maxDe00 && !(*o.maxDe00 >= 0)) throw InputError(SourceLoc{"--max-de00"}, "must be >= 0");
    std::error_code ec;
    for (const auto& p : {o.image, o.reference})
        if (!fs::exists(p, ec)) throw InputError(SourceLoc{p}, "no such file or folder");
    const bool dirA = fs::is_directory(o.image, ec), dirB = fs::is_directory(o.reference, ec);
    if (dirA != dirB)
        throw InputError(SourceLoc{dirA ? o.reference : o.image},
                         "is " + std::string(dirA ? "a file" : "a folder") + " but " + (dirA ? o.image : o.reference) +
                             " is " + (dirA ? "a folder" : "a file") + ": compare two images or two folders");

    if (!o.diff.empty()) checkDiffTarget(o.diff, o.image, o.reference, dirA);

    Comparison all;
    std::vector<std::string> notes;
    if (!dirA) {
        // Two images: float samples are radiance, integer samples display-referred.
        const ImageFileInfo ia = readImageInfo(o.image), ib = readImageInfo(o.reference);
        if (ia.floatingPoint != ib.floatingPoint)
            throw InputError(SourceLoc{o.image}, std::string("holds ") + (ia.floatingPoint ? "float" : "integer") +
                                                     " samples but " + o.reference + " holds " +
                                                     (ib.floatingPoint ? "float" : "integer") +
                                                     " ones: compare radiance with radiance, display with display");
        FramePaths a, b;
        (ia.floatingPoint ? a.exr : a.png) = o.image;
        (ib.floatingPoint ? b.exr : b.png) = o.reference;
        if (!o.diff.empty()) {
            const auto parent = fs::path(fs::absolute(o.diff)).parent_path();
            ensureWritableFolder(parent.string());
        }
        compareFrame(fs::path(o.image).filename().string(), a, b, o.diff, all);
    } else {
        const auto fa = framesIn(o.image), fb = framesIn(o.reference);
        if (fa.empty() && fb.empty()) throw InputError(SourceLoc{o.image}, "no .exr or .png frames in either folder");
        int exrOnlyOneSide = 0, pngOnlyOneSide = 0;
        // The frames both hold are compared; one side's alone are counted (--strict refuses them).
        std::vector<std::string> onlyA, onlyB;
        for (const auto& [stem, a] : fa)
            if (!fb.count(stem)) {
                if (o.strict)
                    throw InputError(SourceLoc{(fs::path(o.reference) / stem).string() + (a.exr.empty() ? ".png" : ".exr")},
                                     "missing: " + o.image + " has frame '" + stem + "' (--strict)");
                onlyA.push_back(stem);
            }
        for (const auto& [stem, b] : fb)
            if (!fa.count(stem)) {
                if (o.strict)
                    throw InputError(SourceLoc{(fs::path(o.image) / stem).string() + (b.exr.empty() ? ".png" : ".exr")},
                                     "missing: " + o.reference + " has frame '" + stem + "' (--strict)");
                onlyB.push_back(stem);
            }
        if (onlyA.size() == fa.size())
            throw InputError(SourceLoc{o.image}, "no frame is in both folders (" + o.image + " holds " + spanOf(onlyA) +
                                                     ", " + o.reference + " " + (onlyB.empty() ? "none" : spanOf(onlyB)) + ")");
        for (const auto& [only, side] : {std::pair{&onlyA, &o.image}, std::pair{&onlyB, &o.reference}})
            if (!only->empty())
                notes.push_back(std::to_string(only->size()) + " frame(s) only in " + *side + " (" + spanOf(*only) +
                                "): not compared (--strict refuses them)");
        if (!o.diff.empty()) ensureWritableFolder(fs::absolute(o.diff).string());
        for (const auto& [stem, a] : fa) {
            if (!fb.count(stem)) continue;
            const FramePaths& b = fb.at(stem);
            const bool exr = !a.exr.empty() && !b.exr.empty(), png = !a.png.empty() && !b.png.empty();
            if (!exr && !png)
                throw InputError(SourceLoc{a.exr.empty() ? a.png : a.exr},
                                 "has no counterpart of the same kind in " + o.reference +
                                     " (radiance needs .exr on both sides, CIEDE2000 .png on both)");
            exrOnlyOneSide += !exr && (!a.exr.empty() || !b.exr.empty());
            pngOnlyOneSide += !png && (!a.png.empty() || !b.png.empty());
            const std::string diffPath = o.diff.empty() ? "" : (fs::absolute(o.diff) / (stem + "_diff.png")).string();
            compareFrame(stem, a, b, diffPath, all);
        }
        if (exrOnlyOneSide)
            notes.push_back(std::to_string(exrOnlyOneSide) + " frame(s) have an .exr on one side only: no radiance metrics for them");
        if (pngOnlyOneSide)
            notes.push_back(std::to_string(pngOnlyOneSide) + " frame(s) have a .png on one side only: no CIEDE2000 for them");
    }
    if (o.maxRelMse && all.radianceFrames == 0)
        throw InputError(SourceLoc{"--max-relmse"}, "needs float images (.exr) on both sides; none were paired");
    if (o.maxDe00 && all.displayFrames == 0)
        throw InputError(SourceLoc{"--max-de00"}, "needs display images (.png) on both sides; none were paired");

    std::printf("%-24s %12s %12s %12s %10s %10s %14s\n", "frame", "relMSE", "RMSE", "max|d|", "dE00 mean", "dE00 p95",
                "non-finite A/B");
    for (const auto& f : all.frames) printRow(f.name, f.hasRadiance, f.radiance, f.hasDisplay, f.de00);
    if (all.frames.size() > 1)
        printRow("all (" + std::to_string(all.frames.size()) + " frames)", all.radianceFrames > 0, all.allRadiance,
                 all.displayFrames > 0, distributionOf(all.allDe00));
    for (const auto& n : notes) std::fprintf(stderr, "vplpool: note: %s\n", n.c_str());
    if (all.allRadiance.skipped)
        std::fprintf(stderr, "vplpool: note: %llu non-finite radiance values skipped\n",
                     static_cast<unsigned long long>(all.allRadiance.skipped));
    for (const auto& [count, side] : {std::pair{all.allRadiance.nonFiniteImagePixels, o.image.c_str()},
                                      std::pair{all.allRadiance.nonFiniteReferencePixels, o.reference.c_str()}})
        if (count)
            std::fprintf(stderr, "vplpool: warning: %llu pixel(s) of %s are NaN or Inf%s\n",
                         static_cast<unsigned long long>(count), side,
                         o.maxRelMse || o.maxDe00 ? ": their frames fail the thresholds" : "");
    if (!o.diff.empty())
        std::fprintf(stderr, "vplpool: difference images in %s: CIEDE2000 0..%g (ramp top) where PNGs exist, "
                             "else relative error 0..%g\n", o.diff.c_str(), kDiffMaxDe00, kDiffMaxRelative);

    int failed = 0;
    for (const auto& f : all.frames) {
        // Metrics skip non-finite values, so they alone would pass an all-NaN image.
        if ((o.maxRelMse || o.maxDe00) && f.hasRadiance) {
            const std::uint64_t bad[2] = {f.radiance.nonFiniteImagePixels, f.radiance.nonFiniteReferencePixels};
            for (int side = 0; side < 2; ++side)
                if (bad[side]) {
                    std::printf("FAIL %s: %llu non-finite pixel(s) (NaN or Inf) in the %s\n", f.name.c_str(),
                                static_cast<unsigned long long>(bad[side]), side == 0 ? "image" : "reference");
                    ++failed;
                }
        }
        if (o.maxRelMse && f.hasRadiance && f.radiance.relMse() > *o.maxRelMse) {
            std::printf("FAIL %s: relMSE %s > %s\n", f.name.c_str(), fmt(f.radiance.relMse()).c_str(), fmt(*o.maxRelMse).c_str());
            ++failed;
        }
        if (o.maxDe00 && f.hasDisplay && f.de00.mean > *o.maxDe00) {
            std::printf("FAIL %s: mean dE00 %s > %s\n", f.name.c_str(), fmt(f.de00.mean).c_str(), fmt(*o.maxDe00).c_str());
            ++failed;
        }
    }
    // main flushes stdout and checks it: the table and the verdict are the result.
    return failed ? kExitPastThreshold : 0;
}

}  // namespace vpl::cli
