// The config's `sweep:` section: lists or single values, checked like the
// render section, with file:line:column on every error.
#include "io/formats/config_yaml.h"

#include <gtest/gtest.h>

using namespace vpl;

namespace {

Config parse(const std::string& text) { return parseConfigText(text, "sweep.yaml", "/tmp"); }

TEST(SweepConfig, ListsAndSingleValues) {
    const Config c = parse(
        "scene: generated:two_rooms\n"
        "sweep:\n"
        "  modes: [rsm, pooled]\n"
        "  vpls: [64, 256]\n"
        "  pool_max_added: 8\n"
        "  indirect_clamp: [0.01, 0.05]\n"
        "  tiled: [true, false]\n"
        "  near_field_rays: [0, 8]\n"
        "  reference_spp: 512\n");
    ASSERT_TRUE(c.sweep.present);
    EXPECT_EQ(c.sweep.modes, (std::vector<RenderMode>{RenderMode::Rsm, RenderMode::Pooled}));
    EXPECT_EQ(c.sweep.vpls, (std::vector<int>{64, 256}));
    EXPECT_EQ(c.sweep.poolMaxAdded, (std::vector<int>{8}));
    EXPECT_EQ(c.sweep.indirectClamp, (std::vector<float>{0.01f, 0.05f}));
    EXPECT_EQ(c.sweep.tiled, (std::vector<bool>{true, false}));
    EXPECT_EQ(c.sweep.nearFieldRays, (std::vector<int>{0, 8}));
    EXPECT_TRUE(c.sweep.rsmSize.empty());
    EXPECT_EQ(c.sweep.referenceSpp, 512);
    EXPECT_EQ(c.sweep.referenceBounces, 1);
    EXPECT_EQ(c.sweep.where.line, 3);  // where the section's map starts
}

TEST(SweepConfig, AbsentOrEmptySectionKeepsTheDefaults) {
    EXPECT_FALSE(parse("scene: generated:two_rooms\n").sweep.present);
    const Config c = parse("scene: generated:two_rooms\nsweep:\n");
    EXPECT_TRUE(c.sweep.present);
    EXPECT_TRUE(c.sweep.modes.empty());
}

struct BadCase {
    const char* name;
    const char* yaml;
    const char* where;    // "line:col" expected in the message
    const char* message;  // part of the message
};

TEST(SweepConfig, ErrorsNameTheKeyAndThePlace) {
    const BadCase cases[] = {
        {"unknown key", "scene: a.glb\nsweep:\n  vlps: [1]\n", "3:3", "unknown key 'vlps'"},
        {"unknown mode", "scene: a.glb\nsweep:\n  modes: [pooled, fast]\n", "3:19", "unknown mode 'fast'"},
        {"vpls out of range", "scene: a.glb\nsweep:\n  vpls: [64, 0]\n", "3:14", "sweep.vpls[1]: must be in 1..4096"},
        {"empty list", "scene: a.glb\nsweep:\n  rsm_size: []\n", "3:13", "expected at least one value"},
        {"clamp not a number", "scene: a.glb\nsweep:\n  indirect_clamp: [big]\n", "3:20", "sweep.indirect_clamp[0]"},
        {"tiled not a bool", "scene: a.glb\nsweep:\n  tiled: [maybe]\n", "3:11", "expected true or false"},
        {"spp zero", "scene: a.glb\nsweep:\n  reference_spp: 0\n", "3:18", "sweep.reference_spp: must be in 1.."},
    };
    for (const BadCase& c : cases) {
        try {
            parse(c.yaml);
            ADD_FAILURE() << c.name << ": no error";
        } catch (const InputError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(std::string("sweep.yaml:") + c.where), std::string::npos) << c.name << ": " << what;
            EXPECT_NE(what.find(c.message), std::string::npos) << c.name << ": " << what;
        }
    }
}

}  // namespace
