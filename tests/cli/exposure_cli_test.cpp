// `exposure_ev: auto` from the command line: the shared scans rendered with
// --scene alone (the automatic key light, metered exposure) come out well
// exposed, the metered EV is in run.json, and --exposure / --tonemap and the
// config's `exposure_ev: auto` are read as documented (docs/config.md).
#include "io/formats/image_io.h"
#include "process_util.h"
#include "shared_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

using namespace vpltest;

namespace {

struct Exposed {
    double meanDisplay = 0;   // mean sRGB value (0..1) over the pixels showing the object
    double clipped = 0;       // share of them with a channel at 255
    double whiteClipped = 0;  // share of them whose luminance (x 2^EV) is past white
    int objectPixels = 0;
};

// The object's pixels are those whose radiance differs from the background's (0).
Exposed measure(const fs::path& dir, double ev) {
    const vpl::ImageRgbF exr = vpl::readExr((dir / "frame_0000.exr").string());
    const double scale = std::exp2(ev);
    const vpl::ImageRgba8 png = vpl::readPng((dir / "frame_0000.png").string());
    Exposed e;
    for (std::size_t i = 0; i < std::size_t(exr.width) * exr.height; ++i) {
        if (exr.rgb[i * 3] == 0.f && exr.rgb[i * 3 + 1] == 0.f && exr.rgb[i * 3 + 2] == 0.f) continue;
        ++e.objectPixels;
        const std::uint8_t* p = &png.rgba[i * 4];
        e.meanDisplay += (p[0] + p[1] + p[2]) / (3.0 * 255.0);
        e.clipped += (p[0] == 255 || p[1] == 255 || p[2] == 255) ? 1.0 : 0.0;
        const double y = 0.2126 * exr.rgb[i * 3] + 0.7152 * exr.rgb[i * 3 + 1] + 0.0722 * exr.rgb[i * 3 + 2];
        e.whiteClipped += y * scale >= 1.0 ? 1.0 : 0.0;
    }
    if (e.objectPixels) {
        e.meanDisplay /= e.objectPixels;
        e.clipped /= e.objectPixels;
        e.whiteClipped /= e.objectPixels;
    }
    return e;
}

nlohmann::json renderJson(const fs::path& dir) {
    return nlohmann::json::parse(slurp(dir / "run.json"))["resolved_config"]["render"];
}

}  // namespace

// Each scan that --scene alone lights with auto_key or its own lights, at
// 64x64 in direct mode (the exposure rule does not depend on the mode): the
// object's mean display value lies in [0.3, 0.8], at most 3% of its pixels are
// past white in luminance (the rule sends 1% of the luminance past white), and
// at most 10% show a channel at 255 (saturated colours and emitters reach a
// channel's limit sooner: the engine's cyan caps, lit from the camera's side,
// 7.2%).
TEST(ExposureCli, SharedScansRenderedAloneAreWellExposed) {
    VPL_REQUIRE_SCENES(scenes);
    for (const char* scan : {"statue_bust_man_wreath/BustManWreath.glb", "stanford_bunny/bun_zipper.glb",
                             "cesium_milk_truck/CesiumMilkTruck.gltf", "cornell_box/CornellBox_spot.glb",
                             "draco_2cylinder_engine/2CylinderEngine.gltf"}) {
        SCOPED_TRACE(scan);
        const fs::path out = freshTempDir("exposure") / fs::path(scan).stem();
        const Result r = run("render --scene " + scenes + "/" + scan + " --frames 1 --resolution 64x64 --mode direct --exr --out " +
                             out.string());
        ASSERT_EQ(r.code, 0) << r.output;
        EXPECT_NE(r.output.find("exposure auto: EV"), std::string::npos) << r.output;
        const auto render = renderJson(out);
        EXPECT_EQ(render["exposure"], "auto");
        const Exposed e = measure(out, render["exposure_ev"].get<double>());
        ASSERT_GT(e.objectPixels, 64) << "the object is hardly in view";
        std::printf("[ measured ] %s: EV %+.2f, mean display %.3f, past white %.4f, a channel clipped %.4f\n", scan,
                    render["exposure_ev"].get<double>(), e.meanDisplay, e.whiteClipped, e.clipped);
        EXPECT_GE(e.meanDisplay, 0.3);
        EXPECT_LE(e.meanDisplay, 0.8);
        EXPECT_LE(e.whiteClipped, 0.03);
        EXPECT_LE(e.clipped, 0.10);
    }
}

// A config keeps its fixed EV; --exposure auto meters it, --exposure 1.5 fixes
// it, --tonemap picks the curve; bad values are refused with exit 2 naming the option.
TEST(ExposureCli, ConfigsKeepFixedEvAndTheOptionsOverrideIt) {
    const fs::path dir = freshTempDir("exposure_opts");
    writeText(dir / "c.yaml", "scene: generated:relic_room\nresolution: [32, 32]\nframes: {start: 0, end: 0}\n"
                              "render: {mode: direct, exposure_ev: 0.5}\n");
    Result r = run("render " + (dir / "c.yaml").string() + " --out " + (dir / "fixed").string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(renderJson(dir / "fixed")["exposure"], "fixed");
    EXPECT_EQ(renderJson(dir / "fixed")["exposure_ev"], 0.5);
    EXPECT_EQ(renderJson(dir / "fixed")["tonemap"], "clamp");
    r = run("render " + (dir / "c.yaml").string() + " --exposure auto --tonemap pbr_neutral --out " +
            (dir / "auto").string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(renderJson(dir / "auto")["exposure"], "auto");
    EXPECT_NE(renderJson(dir / "auto")["exposure_ev"], 0.5);
    EXPECT_EQ(renderJson(dir / "auto")["tonemap"], "pbr_neutral");
    r = run("render " + (dir / "c.yaml").string() + " --exposure 1.5 --out " + (dir / "ev").string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(renderJson(dir / "ev")["exposure_ev"], 1.5);
    writeText(dir / "a.yaml", "scene: generated:relic_room\nresolution: [32, 32]\nframes: {start: 0, end: 0}\n"
                              "render: {mode: direct, exposure_ev: auto}\n");
    r = run("render " + (dir / "a.yaml").string() + " --out " + (dir / "yaml_auto").string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(renderJson(dir / "yaml_auto")["exposure"], "auto");
    for (const char* bad : {"--exposure bright", "--exposure 99", "--tonemap filmic"}) {
        r = run("render " + (dir / "c.yaml").string() + " " + bad + " --out " + (dir / "bad").string());
        EXPECT_EQ(r.code, 2) << bad << ": " << r.output;
        EXPECT_NE(r.output.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << r.output;
    }
}
