// The config's `volumes:` list (io/formats/config_volumes.cpp): each field lands where
// it should, the two ways of giving the medium convert to one form, the
// transform is translation * rotation * scale (or the matrix), and every bad
// entry is an InputError at its line and column. A generated box needs no
// file: loadVolumes turns it into a constant Volume the renderers share.
#include "config_parse.h"
#include "io/formats/config_yaml.h"
#include "io/formats/volume_source.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <cmath>

namespace vpl {
namespace {

Config parse(const std::string& text) { return vpltest::parseConfigAs("vol.yaml", text); }
InputError parseError(const std::string& text) { return vpltest::configErrorAs("vol.yaml", text); }

}  // namespace

TEST(VolumeConfig, ParsesAVdbEntryAndABox) {
    const Config c = parse(R"(scene: generated:relic_room
volumes:
  - file: smoke/smoke.vdb
    grid: fog
    translation: [1, 2, 3]
    scale: 0.5
    scattering: 2.0
    absorption: 0.25
    anisotropy: 0.6
  - box: {min: [-1, 0, -1], max: [1, 2, 1], density: 0.5}
    albedo: 0.8
    density_scale: 4
)");
    ASSERT_EQ(c.volumes.size(), 2u);
    const VolumeSpec& a = c.volumes[0];
    EXPECT_EQ(a.kind, VolumeSpec::Kind::Vdb);
    EXPECT_EQ(a.file, "/cfg/smoke/smoke.vdb");
    EXPECT_EQ(a.grid, "fog");
    EXPECT_EQ(a.fileWhere.line, 3);
    EXPECT_EQ(a.fileWhere.column, 11);
    EXPECT_EQ(a.gridWhere.line, 4);
    EXPECT_FLOAT_EQ(a.sigmaS, 2.f);
    EXPECT_FLOAT_EQ(a.sigmaA, 0.25f);
    EXPECT_FLOAT_EQ(a.g, 0.6f);
    const glm::vec3 p(a.worldFromVolume * glm::vec4(2, 2, 2, 1));
    EXPECT_FLOAT_EQ(p.x, 2.f);
    EXPECT_FLOAT_EQ(p.y, 3.f);
    EXPECT_FLOAT_EQ(p.z, 4.f);

    const VolumeSpec& b = c.volumes[1];
    EXPECT_EQ(b.kind, VolumeSpec::Kind::Box);
    EXPECT_EQ(b.boxMin, glm::vec3(-1, 0, -1));
    EXPECT_EQ(b.boxMax, glm::vec3(1, 2, 1));
    EXPECT_FLOAT_EQ(b.boxDensity, 0.5f);
    EXPECT_FLOAT_EQ(b.sigmaS, 3.2f);  // albedo * density_scale
    EXPECT_NEAR(b.sigmaA, 0.8f, 1e-6f);
    EXPECT_FLOAT_EQ(b.g, 0.f);

    const auto vols = loadVolumes({b});
    ASSERT_EQ(vols.size(), 1u);
    EXPECT_TRUE(vols[0].constant());
    EXPECT_NEAR(densityAt(vols[0], {0.5f, 1.f, 0.f}), 0.5f, 1e-6f);
    EXPECT_EQ(densityAt(vols[0], {0.5f, 2.1f, 0.f}), 0.f);
    // Through the box along y: chord 2, extinction 4 * 0.5.
    EXPECT_NEAR(transmittance(vols, {0, -5, 0}, {0, 1, 0}, 0, 1e30f), std::exp(-4.0 * 0.5 * 2.0), 1e-6);
}

TEST(VolumeConfig, RotationAndMatrixPlaceTheVolume) {
    // A quarter turn about y: [x, y, z, w] = [0, sin 45, 0, cos 45]; then a translation.
    const Config c = parse(R"(scene: generated:relic_room
volumes:
  - box: {min: [0, 0, 0], max: [2, 1, 1]}
    translation: [0, 0, 5]
    rotation: [0, 0.70710678, 0, 0.70710678]
  - box: {}
    matrix: [2, 0, 0, 0,  0, 2, 0, 0,  0, 0, 2, 0,  1, 1, 1, 1]
)");
    const glm::vec3 p(c.volumes[0].worldFromVolume * glm::vec4(1, 0, 0, 1));
    EXPECT_NEAR(p.x, 0.f, 1e-6f);
    EXPECT_NEAR(p.z, 4.f, 1e-6f);  // +x turns to -z
    const glm::vec3 q(c.volumes[1].worldFromVolume * glm::vec4(0.5f, 0.5f, 0.5f, 1));
    EXPECT_EQ(q, glm::vec3(2, 2, 2));
    EXPECT_FLOAT_EQ(c.volumes[1].sigmaS, 1.f);  // defaults: scattering 1, absorption 0
    EXPECT_FLOAT_EQ(c.volumes[1].sigmaA, 0.f);
}

TEST(VolumeConfig, BadEntriesAreErrorsAtTheirLineAndColumn) {
    struct Case {
        const char* text;
        int line, column;
        const char* says;
    };
    const Case cases[] = {
        {"volumes: 3\n", 2, 10, "list of volumes"},
        {"volumes:\n  - grid: density\n", 3, 5, "needs file"},
        {"volumes:\n  - file: a.vdb\n    box: {}\n", 4, 5, "not both"},
        {"volumes:\n  - box: {min: [0, 0, 0], max: [1, 0, 1]}\n", 3, 32, "must exceed"},
        {"volumes:\n  - box: {density: -1}\n", 3, 20, "density"},
        {"volumes:\n  - box: {}\n    anisotropy: 1\n", 4, 17, "(-0.99, 0.99)"},
        {"volumes:\n  - box: {}\n    albedo: 0.5\n    scattering: 1\n", 4, 5, "cannot be combined"},
        {"volumes:\n  - box: {}\n    albedo: 1.5\n", 4, 13, "albedo"},
        {"volumes:\n  - box: {}\n    scale: [1, 0, 1]\n", 4, 12, "must not be 0"},
        {"volumes:\n  - box: {}\n    rotation: [0, 0, 0, 2]\n", 4, 15, "unit quaternion"},
        {"volumes:\n  - box: {}\n    matrix: [1, 2]\n", 4, 13, "16 numbers"},
        {"volumes:\n  - box: {}\n    matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n    scale: 2\n", 5, 5, "matrix"},
        {"volumes:\n  - box: {}\n    grid: density\n", 4, 5, "a box has none"},
        {"volumes:\n  - file: a.vdb\n    colour: 1\n", 4, 5, "colour"},
        {"volumes:\n  - box: {}\n    scattering: .nan\n", 4, 17, "scattering"},
    };
    for (const Case& k : cases) {
        const InputError e = parseError(std::string("scene: generated:relic_room\n") + k.text);
        EXPECT_EQ(e.where().file, "vol.yaml") << k.text;
        EXPECT_EQ(e.where().line, k.line) << k.text << " -> " << e.what();
        EXPECT_EQ(e.where().column, k.column) << k.text << " -> " << e.what();
        EXPECT_NE(std::string(e.what()).find(k.says), std::string::npos) << k.text << " -> " << e.what();
    }
}

// A box of +-1e30 or a scale of 1e30 passed the reader and stopped the render
// later as "internal error: worldFromGrid is not invertible" (the grid-to-world
// transform overflows single precision); a matrix of 1e30 was called
// "singular". Each is refused at its own value, naming the bound. So is a box
// too thin for its transform to invert in single precision.
TEST(VolumeConfig, HugeBoxesAndTransformsAreTooLargeAtTheirValue) {
    struct Case {
        const char* text;
        int line, column;
        const char* says;
    };
    const Case cases[] = {
        {"volumes:\n  - box: {min: [-1e30, 0, 0], max: [1, 1, 1]}\n", 3, 17, "too large"},
        {"volumes:\n  - box: {min: [0, 0, 0], max: [1, 1e30, 1]}\n", 3, 36, "too large"},
        {"volumes:\n  - box: {}\n    translation: [0, 1e30, 0]\n", 4, 22, "too large"},
        {"volumes:\n  - box: {}\n    scale: 1e30\n", 4, 12, "too large"},
        {"volumes:\n  - box: {}\n    scale: [1, 1, -1e30]\n", 4, 19, "too large"},
        {"volumes:\n  - box: {}\n    matrix: [1e30,0,0,0, 0,1e30,0,0, 0,0,1e30,0, 0,0,0,1]\n", 4, 14, "too large"},
        {"volumes:\n  - box: {}\n    matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,2e7,0,1]\n", 4, 43, "too large"},
        {"volumes:\n  - box: {min: [0, 0, 0], max: [1e-20, 1, 1]}\n", 3, 32, "by at least 1e-06"},
    };
    for (const Case& k : cases) {
        const InputError e = parseError(std::string("scene: generated:relic_room\n") + k.text);
        const std::string what = e.what();
        EXPECT_EQ(e.where().file, "vol.yaml") << k.text;
        EXPECT_EQ(e.where().line, k.line) << k.text << " -> " << what;
        EXPECT_EQ(e.where().column, k.column) << k.text << " -> " << what;
        EXPECT_NE(what.find(k.says), std::string::npos) << k.text << " -> " << what;
        if (std::string(k.says) == "too large") {
            EXPECT_NE(what.find("within +-1e+06"), std::string::npos) << what;
        }
        EXPECT_EQ(what.find("singular"), std::string::npos) << k.text << " -> " << what;
    }
}

// The bound's reason: the extremes it lets through give every renderer a
// grid-to-world transform that is finite and invertible in single precision
// (Volume::validate, which loadVolumes runs, is the check that failed).
TEST(VolumeConfig, TheLargestAndSmallestAcceptedVolumesStayInvertible) {
    const Config c = parse(R"(scene: generated:relic_room
volumes:
  - box: {min: [-1e6, -1e6, -1e6], max: [1e6, 1e6, 1e6]}
    translation: [1e6, -1e6, 1e6]
    scale: 1e6
  - box: {min: [-1e6, -1e6, -1e6], max: [1e6, 1e6, 1e6]}
    matrix: [1e6,0,1e6,0, 1e6,1e6,0,0, 0,1e6,1e6,0, -1e6,1e6,-1e6,1]
  - box: {min: [0, 0, 0], max: [1e-6, 1e-6, 1e-6]}
    scale: 1.5e-6
)");
    ASSERT_EQ(c.volumes.size(), 3u);
    const auto vols = loadVolumes(c.volumes);
    ASSERT_EQ(vols.size(), 3u);
    for (const Volume& v : vols) {
        const float det = glm::determinant(glm::mat3(v.worldFromGrid));
        EXPECT_TRUE(std::isfinite(det) && det != 0.f) << det;
        const glm::mat4 gridFromWorld = glm::inverse(v.worldFromGrid);
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) EXPECT_TRUE(std::isfinite(gridFromWorld[col][row]));
    }
}

TEST(VolumeConfig, NoVolumesMeansAnEmptyList) {
    EXPECT_TRUE(parse("scene: generated:relic_room\n").volumes.empty());
    EXPECT_TRUE(parse("scene: generated:relic_room\nvolumes:\n").volumes.empty());
    EXPECT_TRUE(loadVolumes({}).empty());
}

}  // namespace vpl
