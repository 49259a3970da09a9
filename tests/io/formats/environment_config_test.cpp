// The config's `environment:` (io/formats/config_yaml.cpp) and its loading
// (io/formats/environment_source.h): every form lands where it should, the
// environment is seen behind the scene unless render.background says
// otherwise, render.environment_lights and the sweep's axis parse, and every
// bad value is an InputError at its line and column (a file at its `file:`).
#include "config_parse.h"
#include "io/formats/config_yaml.h"
#include "io/formats/environment_source.h"
#include "pipeline/error.h"

#include <gtest/gtest.h>

namespace vpl {
namespace {

Config parse(const std::string& text) { return vpltest::parseConfigAs("env.yaml", text); }
InputError parseError(const std::string& text) { return vpltest::configErrorAs("env.yaml", text); }

}  // namespace

TEST(EnvironmentConfig, ParsesEveryForm) {
    const Config file = parse("scene: a.glb\nenvironment: studio.hdr\n");
    EXPECT_TRUE(file.environment.present);
    EXPECT_EQ(file.environment.file, "/cfg/studio.hdr");
    EXPECT_EQ(file.environment.fileWhere.line, 2);
    EXPECT_TRUE(file.render.environmentBackground) << "seen behind the scene by default";
    const Config full = parse(R"(scene: a.glb
environment:
  file: hdr/sky.exr
  intensity: 2.5
  rotation_deg: 90
render: {environment_lights: 64}
)");
    EXPECT_EQ(full.environment.file, "/cfg/hdr/sky.exr");
    EXPECT_EQ(full.environment.fileWhere.line, 3);
    EXPECT_EQ(full.environment.fileWhere.column, 9);
    EXPECT_FLOAT_EQ(full.environment.intensity, 2.5f);
    EXPECT_FLOAT_EQ(full.environment.rotationDeg, 90.f);
    EXPECT_EQ(full.render.environmentLights, 64);
    const Config uniform = parse("scene: a.glb\nenvironment: {color: [0.2, 0.3, 0.4]}\nrender: {background: [0, 0, 0]}\n");
    EXPECT_TRUE(uniform.environment.file.empty());
    EXPECT_EQ(uniform.environment.color, glm::vec3(0.2f, 0.3f, 0.4f));
    EXPECT_FALSE(uniform.render.environmentBackground) << "a background given is kept";
    EXPECT_EQ(parse("scene: a.glb\nenvironment: generated:sky\n").environment.file, "generated:sky");
    // Not chosen: the config's environment gets kDefaultEnvironmentLights, the studio rig's kStudioEnvironmentLights.
    const Config plain = parse("scene: a.glb\n");
    EXPECT_EQ(plain.render.environmentLightsFor(false), kDefaultEnvironmentLights);
    EXPECT_EQ(plain.render.environmentLightsFor(true), kStudioEnvironmentLights);
    EXPECT_EQ(full.render.environmentLightsFor(true), 64);  // chosen: every environment's
    EXPECT_FALSE(parse("scene: a.glb\n").environment.present);
    const Config sweep = parse("scene: a.glb\nsweep: {environment_lights: [8, 32]}\n");
    EXPECT_EQ(sweep.sweep.environmentLights, (std::vector<int>{8, 32}));
}

TEST(EnvironmentConfig, BadValuesNameTheirPlace) {
    auto expectAt = [](const std::string& text, int line, int column, const std::string& words) {
        const InputError e = parseError(text);
        EXPECT_EQ(e.where().line, line) << text;
        EXPECT_EQ(e.where().column, column) << text;
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    };
    expectAt("scene: a.glb\nenvironment: {file: a.hdr, color: [1, 1, 1]}\n", 2, 35, "not both");
    expectAt("scene: a.glb\nenvironment: {intensity: 2}\n", 2, 14, "needs `file`");
    expectAt("scene: a.glb\nenvironment: {color: [1, -1, 1]}\n", 2, 26, "");
    expectAt("scene: a.glb\nenvironment: generated:sea\n", 2, 14, "known: generated:sky");
    expectAt("scene: a.glb\nenvironment: {file: a.hdr, rotation: 3}\n", 2, 28, "rotation");
    expectAt("scene: a.glb\nenvironment: [1, 2]\n", 2, 14, "expected a file");
    expectAt("scene: a.glb\nrender: {environment_lights: 0}\n", 2, 30, "");
    expectAt("scene: a.glb\nrender: {background: environment}\n", 2, 22, "needs an `environment:`");
    expectAt("scene: a.glb\nrender: {background: sky}\n", 2, 22, "transparent, environment or [r, g, b]");
}

TEST(EnvironmentSource, LoadsEachKindAndNamesABadFile) {
    EnvironmentSpec spec;
    EXPECT_EQ(loadEnvironment(spec), nullptr);
    spec.present = true;
    spec.color = glm::vec3(0.5f);
    spec.intensity = 2.f;
    const auto uniform = loadEnvironment(spec);
    ASSERT_TRUE(uniform);
    EXPECT_TRUE(uniform->isUniform());
    EXPECT_EQ(uniform->uniformRadiance(), glm::vec3(1.f));
    spec.file = "generated:sky";
    const auto sky = loadEnvironment(spec);
    EXPECT_EQ(sky->width(), kGeneratedSkyWidth);
    EXPECT_EQ(sky->source, "generated:sky");
    EXPECT_NEAR(sky->power().y, 2.0 * skyEnvironment(kGeneratedSkyWidth, kGeneratedSkyHeight).power().y, 1e-3);
    spec.file = "/nonexistent/studio.hdr";
    spec.fileWhere = SourceLoc{"c.yaml", 4, 9, {}};
    try {
        loadEnvironment(spec);
        ADD_FAILURE() << "a missing file loads";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 4);
        EXPECT_NE(std::string(e.what()).find("/nonexistent/studio.hdr"), std::string::npos) << e.what();
    }
}

}  // namespace vpl
