// The config's `ground:` (io/formats/config_ground.h, docs/config.md "Ground"):
// its forms, and errors at the value's line and column.
#include "config_parse.h"

#include <gtest/gtest.h>

using namespace vpl;

namespace {

Config parseConfigText(const std::string& text) { return vpltest::parseConfigAs("ground.yaml", text); }

void expectConfigError(const std::string& text, int line, int column, const std::string& mentions) {
    const InputError e = vpltest::configErrorAs("ground.yaml", text);
    EXPECT_EQ(e.where().line, line) << e.message();
    EXPECT_EQ(e.where().column, column) << e.message();
    EXPECT_NE(e.message().find(mentions), std::string::npos) << e.message();
}

}  // namespace

TEST(GroundConfig, TheFormsAUserWrites) {
    EXPECT_FALSE(parseConfigText("scene: a.glb\n").ground.present);
    const Config visible = parseConfigText("scene: a.glb\nground: true\n");
    EXPECT_TRUE(visible.ground.present);
    EXPECT_FALSE(visible.ground.shadowCatcher);
    EXPECT_FALSE(visible.ground.height);
    EXPECT_FALSE(visible.ground.radius);
    EXPECT_EQ(visible.ground.color, glm::vec3(0.8f));
    EXPECT_FALSE(parseConfigText("scene: a.glb\nground: false\n").ground.present);
    const Config catcher = parseConfigText("scene: a.glb\nground: shadow_catcher\n");
    EXPECT_TRUE(catcher.ground.present && catcher.ground.shadowCatcher);
    const Config full = parseConfigText(
        "scene: a.glb\nground: {height: -0.25, radius: 4, color: [0.5, 0.4, 0.3], shadow_catcher: true}\n");
    EXPECT_TRUE(full.ground.present && full.ground.shadowCatcher);
    EXPECT_FLOAT_EQ(*full.ground.height, -0.25f);
    EXPECT_FLOAT_EQ(*full.ground.radius, 4.f);
    EXPECT_EQ(full.ground.color, glm::vec3(0.5f, 0.4f, 0.3f));
    EXPECT_EQ(full.ground.where.line, 2);
}

TEST(GroundConfig, MistakesAreErrorsWhereTheyAre) {
    expectConfigError("scene: a.glb\nground: {radius: 0}\n", 2, 18, "radius");
    expectConfigError("scene: a.glb\nground: {color: [1.2, 0, 0]}\n", 2, 17, "albedo");
    expectConfigError("scene: a.glb\nground: {shadow: true}\n", 2, 10, "shadow");
    expectConfigError("scene: a.glb\nground: [1, 2]\n", 2, 9, "shadow_catcher");
    expectConfigError("scene: a.glb\nground: maybe\n", 2, 9, "maybe");
}
