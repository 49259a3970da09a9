// --ocio CONFIG --display D --view V and render.ocio (io/ocio_display.h): an
// OpenColorIO display/view in place of the tone map. The test writes its own
// small config whose one view is a pure 1/2.2 power, so every PNG value must
// be round(255 (radiance x 2^EV)^(1/2.2)) of the EXR beside it; and the
// config's errors exit 2 naming the file, the display or the view.
#include "io/image_io.h"
#include "process_util.h"

#include <gtest/gtest.h>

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
