// --ocio CONFIG --display D --view V and render.ocio (io/formats/ocio_display.h): an
// OpenColorIO display/view in place of the tone map. The test writes its own
// small config whose one view is a pure 1/2.2 power, so every PNG value must
// be round(255 (radiance x 2^EV)^(1/2.2)) of the EXR beside it; and the
// config's errors exit 2 naming the file, the display or the view.
#include "io/formats/image_io.h"
#include "process_util.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>

using namespace vpltest;

namespace {

constexpr const char* kConfig = R"(ocio_profile_version: 2
roles:
  default: linear
  scene_linear: linear
displays:
  test:
    - !<View> {name: gamma, colorspace: gamma22}
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: gamma22
    from_scene_reference: !<ExponentTransform> {value: 2.2, direction: inverse}
)";

constexpr const char* kScene = "scene: generated:relic_room\nresolution: [32, 32]\nframes: {start: 0, end: 0}\n";

}  // namespace

TEST(OcioCli, TheViewReplacesTheToneMapInThePngs) {
    const fs::path dir = freshTempDir("ocio");
    writeText(dir / "ocio.yaml", kConfig);
    writeText(dir / "c.yaml", std::string(kScene) + "render: {mode: direct, exposure_ev: 0.5}\n");
    const Result r = run("render " + (dir / "c.yaml").string() + " --exr --ocio " + (dir / "ocio.yaml").string() +
                         " --display test --view gamma --out " + (dir / "out").string());
    if (r.code == 2 && r.output.find("built without OpenColorIO") != std::string::npos)
        GTEST_SKIP() << "this build has no OpenColorIO: " << r.output;
    ASSERT_EQ(r.code, 0) << r.output;
    const vpl::ImageRgbF exr = vpl::readExr((dir / "out/frame_0000.exr").string());
    const vpl::ImageRgba8 png = vpl::readPng((dir / "out/frame_0000.png").string());
    int lit = 0;
    for (std::size_t i = 0; i < exr.rgb.size(); ++i) {
        const double shown = std::pow(std::clamp(exr.rgb[i] * std::exp2(0.5), 0.0, 1.0), 1.0 / 2.2);
        const int expected = int(std::lround(shown * 255.0));
        ASSERT_NEAR(png.rgba[i / 3 * 4 + i % 3], expected, 1) << "pixel " << i / 3 << " channel " << i % 3;
        lit += expected > 10;
    }
    EXPECT_GT(lit, 100);
    EXPECT_NE(slurp(dir / "out/run.json").find("\"view\": \"gamma\""), std::string::npos);

    // The same from the config, its path relative to the config's folder.
    writeText(dir / "y.yaml", std::string(kScene) +
                                  "render: {mode: direct, exposure_ev: 0.5, ocio: {config: ocio.yaml, display: test, "
                                  "view: gamma}}\n");
    const Result y = run("render " + (dir / "y.yaml").string() + " --out " + (dir / "yaml").string());
    ASSERT_EQ(y.code, 0) << y.output;
    EXPECT_EQ(slurp(dir / "yaml/frame_0000.png"), slurp(dir / "out/frame_0000.png"));
}

TEST(OcioCli, ConfigErrorsExitTwoNamingWhatIsWrong) {
    const fs::path dir = freshTempDir("ocio_bad");
    writeText(dir / "ocio.yaml", kConfig);
    writeText(dir / "broken.yaml", "ocio_profile_version: 2\nroles: [unclosed\n");
    writeText(dir / "c.yaml", std::string(kScene) + "render: {mode: direct}\n");
    const std::string base = "render " + (dir / "c.yaml").string() + " --out " + (dir / "out").string() + " ";
    const Result probe = run(base + "--ocio " + (dir / "ocio.yaml").string() + " --display test --view gamma");
    if (probe.code == 2 && probe.output.find("built without OpenColorIO") != std::string::npos)
        GTEST_SKIP() << "this build has no OpenColorIO: " << probe.output;
    const struct {
        std::string args, mentions;
    } cases[] = {
        {"--ocio " + (dir / "missing.yaml").string() + " --display test --view gamma", "missing.yaml"},
        {"--ocio " + (dir / "broken.yaml").string() + " --display test --view gamma", "broken.yaml"},
        {"--ocio " + (dir / "ocio.yaml").string() + " --display sRGB --view gamma", "--display"},
        {"--ocio " + (dir / "ocio.yaml").string() + " --display test --view Film", "--view"},
        {"--ocio " + (dir / "ocio.yaml").string() + " --display test", "--view"},
    };
    for (const auto& c : cases) {
        const Result r = run(base + c.args);
        EXPECT_EQ(r.code, 2) << c.args << ": " << r.output;
        EXPECT_NE(r.output.find(c.mentions), std::string::npos) << c.args << ": " << r.output;
    }
    // The unknown display's message lists the config's displays.
    const Result r = run(base + "--ocio " + (dir / "ocio.yaml").string() + " --display sRGB --view gamma");
    EXPECT_NE(r.output.find("it has: test"), std::string::npos) << r.output;
}

namespace {

// A config whose one view reads a LUT file (luts/curve.spi1d).
constexpr const char* kLutConfig = R"(ocio_profile_version: 2
search_path: luts
roles:
  default: linear
  scene_linear: linear
displays:
  test:
    - !<View> {name: curve, colorspace: curved}
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: curved
    from_scene_reference: !<FileTransform> {src: curve.spi1d, interpolation: linear}
)";

std::string curve(double top) {
    return "Version 1\nFrom 0.0 1.0\nLength 2\nComponents 1\n{\n0.0\n" + std::to_string(top) + "\n}\n";
}

}  // namespace

// --resume (and the farm's chunk identity) compared the config's path, not
// its contents: edit a LUT between two runs and one sequence mixed two looks.
TEST(OcioCli, AnEditedLutIsADifferentRenderForResume) {
    const fs::path dir = freshTempDir("ocio_lut");
    fs::create_directories(dir / "luts");
    writeText(dir / "ocio.yaml", kLutConfig);
    writeText(dir / "luts" / "curve.spi1d", curve(1.0));
    const std::string args = "render --scene generated:relic_room --mode direct --frames 2 --resolution 16x16 --ocio " +
                             (dir / "ocio.yaml").string() + " --display test --view curve --out " + (dir / "out").string();
    const Result first = run(args);
    if (first.code == 2 && first.output.find("built without OpenColorIO") != std::string::npos)
        GTEST_SKIP() << first.output;
    ASSERT_EQ(first.code, 0) << first.output;
    EXPECT_NE(slurp(dir / "out" / "run.json").find("\"ocio_fingerprint\""), std::string::npos);
    const Result same = run(args + " --resume");
    EXPECT_EQ(same.code, 0) << same.output;
    EXPECT_NE(same.output.find("all 2 frames"), std::string::npos) << same.output;
    writeText(dir / "luts" / "curve.spi1d", curve(0.5));
    const Result edited = run(args + " --resume");
    EXPECT_EQ(edited.code, 2) << edited.output;
    EXPECT_NE(edited.output.find("cannot resume: this folder holds a different render (ocio_fingerprint is"),
              std::string::npos)
        << edited.output;
}

// A text file named as a LUT had its content quoted in the error
// ('SECRET_TOKEN=hunter2'); docs/cli.md says messages never quote a file's
// bytes. A FIFO as the LUT is refused, not waited on.
TEST(OcioCli, LutErrorsNeverQuoteTheFilesBytesAndAFifoLutIsRefused) {
    const fs::path dir = freshTempDir("ocio_secret");
    fs::create_directories(dir / "luts");
    writeText(dir / "ocio.yaml", kLutConfig);
    writeText(dir / "luts" / "curve.spi1d", "SECRET_TOKEN=hunter2\n");
    const std::string args = "render --scene generated:relic_room --mode direct --frames 1 --resolution 16x16 --ocio " +
                             (dir / "ocio.yaml").string() + " --display test --view curve --out " + (dir / "out").string();
    const Result r = run(args);
    if (r.code == 2 && r.output.find("built without OpenColorIO") != std::string::npos) GTEST_SKIP() << r.output;
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("OpenColorIO config " + (dir / "ocio.yaml").string()), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("hunter2"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("SECRET_TOKEN"), std::string::npos) << r.output;
    fs::remove(dir / "luts" / "curve.spi1d");
    ASSERT_EQ(::mkfifo((dir / "luts" / "curve.spi1d").c_str(), 0600), 0);
    Child fifo(words(args), dir / "fifo.log");
    const std::optional<Ended> e = fifo.waitFor(60);
    ASSERT_TRUE(e) << "still running after 60 s: " << slurp(dir / "fifo.log");
    EXPECT_EQ(e->exitCode, 2) << e->output;
    EXPECT_NE(e->output.find("the LUT file " + (dir / "luts" / "curve.spi1d").string() + " it names is a FIFO"),
              std::string::npos)
        << e->output;
}

// The farm's chunks compared the OpenColorIO config's path too: a LUT edited
// between two tasks made one sequence of two looks. The merge refuses them.
TEST(OcioCli, ChunksRenderedWithAnotherLutAreNotMerged) {
    const fs::path dir = freshTempDir("ocio_farm");
    fs::create_directories(dir / "luts");
    writeText(dir / "ocio.yaml", kLutConfig);
    writeText(dir / "luts" / "curve.spi1d", curve(1.0));
    writeText(dir / "c.yaml", "scene: generated:relic_room\nresolution: [32, 32]\nframes: {start: 0, end: 1}\n"
                              "render: {mode: direct}\n");
    const Result prep = run("farm prepare c.yaml --chunk 1 --out out --job-dir job --ocio ocio.yaml --display test "
                            "--view curve",
                            dir);
    if (prep.code == 2 && prep.output.find("built without OpenColorIO") != std::string::npos) GTEST_SKIP() << prep.output;
    ASSERT_EQ(prep.code, 0) << prep.output;
    ASSERT_EQ(run("farm task job 0", dir).code, 0);
    writeText(dir / "luts" / "curve.spi1d", curve(0.5));
    ASSERT_EQ(run("farm task job 1", dir).code, 0);
    const Result merge = run("farm merge job", dir);
    EXPECT_EQ(merge.code, 1) << merge.output;
    EXPECT_NE(merge.output.find("was not rendered as the one in"), std::string::npos) << merge.output;
    EXPECT_NE(merge.output.find("(ocio_fingerprint is \""), std::string::npos) << merge.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "frame_0000.png"));
}
