// Reading OpenVDB fog grids (io/vdb_loader.cpp). The good grid is written here
// with OpenVDB itself: a 16^3 block filled with active tiles (how fog volumes
// store their interior, which voxel iteration alone would miss), voxel size
// 0.1, moved by a translation; its dense copy must give the closed-form
// transmittance of a 1.6-unit box. The bad files (not VDB, truncated, missing
// grid, vector grid, level set, empty grid, non-zero background, a transform
// that overflows float, an active box too wide for 32-bit sizes) are written
// here too, each refused as an InputError at the config's place naming the
// file and the reason. ../shared/scenes/vdb/smoke.vdb is read where present.
#include "io/vdb_loader.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>

#if VPLPOOL_TEST_HAVE_OPENVDB
#include <openvdb/openvdb.h>
#endif

namespace vpl {
namespace {

namespace fs = std::filesystem;

VolumeSpec specFor(const fs::path& file, const std::string& grid = "density") {
    VolumeSpec s;
    s.kind = VolumeSpec::Kind::Vdb;
    s.file = file.string();
    s.grid = grid;
    s.fileWhere = SourceLoc{"scene.yaml", 7, 11, {}};
    s.gridWhere = SourceLoc{"scene.yaml", 8, 11, {}};
    s.sigmaS = 2.f;
    s.sigmaA = 0.5f;
    return s;
}

// The InputError loadVdbVolume throws; checks it names the file and the place.
std::string refusal(const VolumeSpec& spec, int line) {
    try {
        loadVdbVolume(spec);
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, "scene.yaml");
        EXPECT_EQ(e.where().line, line) << e.what();
        EXPECT_NE(e.message().find(spec.file), std::string::npos) << e.what();
        return e.message();
    }
    ADD_FAILURE() << "expected an InputError for " << spec.file;
    return "";
}

#if VPLPOOL_TEST_HAVE_OPENVDB
void write(const fs::path& file, openvdb::GridPtrVec grids) {
    openvdb::initialize();
    openvdb::io::File(file.string()).write(grids);
}

openvdb::FloatGrid::Ptr block(const std::string& name, float value) {
    auto g = openvdb::FloatGrid::create(0.f);
    g->setName(name);
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    g->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), value, true);
    auto xf = openvdb::math::Transform::createLinearTransform(0.1);
    xf->postTranslate(openvdb::Vec3d(1.0, 2.0, 3.0));
    g->setTransform(xf);
    return g;
}
#endif

}  // namespace

#if VPLPOOL_TEST_HAVE_OPENVDB

TEST(VdbLoader, FogBlockOfTilesGivesTheClosedFormTransmittance) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    auto g = block("density", 0.75f);
    ASSERT_GT(g->tree().activeTileCount(), 0u) << "the test grid should hold its interior as tiles";
    write(dir / "block.vdb", {g});
    const Volume v = loadVdbVolume(specFor(dir / "block.vdb"));
    EXPECT_NO_THROW(v.validate());
    EXPECT_EQ(v.nx, 18);  // 16 voxels and one of background each side
    EXPECT_EQ(v.ny, 18);
    EXPECT_EQ(v.nz, 18);
    EXPECT_FLOAT_EQ(v.maxDensity(), 0.75f);
    EXPECT_FLOAT_EQ(v.sigmaS, 2.f);
    EXPECT_FLOAT_EQ(v.sigmaA, 0.5f);
    // Index voxel (i,j,k) has its centre at world (1,2,3) + 0.1 (i,j,k).
    EXPECT_NEAR(densityAt(v, {1.0f + 0.1f * 7.5f, 2.0f + 0.1f * 3, 3.0f + 0.1f * 12}), 0.75f, 1e-5f);
    EXPECT_NEAR(densityAt(v, {1.0f - 0.1f * 1.2f, 2.5f, 3.5f}), 0.f, 1e-6f);
    // The density ramps to 0 over one voxel at each face, so a ray crossing
    // the block sees the same optical depth as a hard box 16 voxels (1.6) wide.
    const float t = transmittance(v, {0.f, 2.0f + 0.1f * 7.f, 3.0f + 0.1f * 7.f}, {1, 0, 0}, 0, 1e30f);
    EXPECT_NEAR(t, std::exp(-2.5 * 0.75 * 1.6), 1e-4);
}

TEST(VdbLoader, ConfigTransformIsAppliedAfterTheFiles) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    write(dir / "block.vdb", {block("density", 1.f)});
    VolumeSpec s = specFor(dir / "block.vdb");
    s.worldFromVolume = glm::mat4(1.f);
    s.worldFromVolume[0][0] = s.worldFromVolume[1][1] = s.worldFromVolume[2][2] = 2.f;  // scale 2
    glm::vec3 lo, hi;
    loadVdbVolume(s).worldBounds(lo, hi);
    // Index -1.5 .. 16.5 (the padded box) at voxel 0.1 from (1,2,3), then doubled.
    EXPECT_NEAR(lo.x, 2.f * (1.0f - 0.15f), 1e-5f);
    EXPECT_NEAR(hi.z, 2.f * (3.0f + 1.65f), 1e-5f);
}

TEST(VdbLoader, BadFilesAreRefusedWithTheFileAndTheReason) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    {
        std::ofstream(dir / "text.vdb") << "this is not a volume\n";
    }
    EXPECT_NE(refusal(specFor(dir / "text.vdb"), 7).find("not an OpenVDB file"), std::string::npos);
    EXPECT_NE(refusal(specFor(dir / "absent.vdb"), 7).find("not found"), std::string::npos);

    write(dir / "good.vdb", {block("smoke", 1.f), block("temperature", 1.f)});
    {
        // The first 200 bytes of a real file: the header, then nothing.
        std::ifstream in(dir / "good.vdb", std::ios::binary);
        std::string head(200, '\0');
        in.read(head.data(), 200);
        std::ofstream(dir / "truncated.vdb", std::ios::binary) << head;
    }
    const std::string cut = refusal(specFor(dir / "truncated.vdb", "smoke"), 0 + 7);
    EXPECT_FALSE(cut.empty());

    const std::string missing = refusal(specFor(dir / "good.vdb", "density"), 8);
    EXPECT_NE(missing.find("no grid named 'density'"), std::string::npos) << missing;
    EXPECT_NE(missing.find("'smoke', 'temperature'"), std::string::npos) << missing;

    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("density");
    vec->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1.f));
    write(dir / "vector.vdb", {vec});
    EXPECT_NE(refusal(specFor(dir / "vector.vdb"), 8).find("vec3s values"), std::string::npos);

    auto sdf = block("density", 1.f);
    sdf->setGridClass(openvdb::GRID_LEVEL_SET);
    write(dir / "levelset.vdb", {sdf});
    EXPECT_NE(refusal(specFor(dir / "levelset.vdb"), 8).find("level set"), std::string::npos);

    auto empty = openvdb::FloatGrid::create(0.f);
    empty->setName("density");
    write(dir / "empty.vdb", {empty});
    EXPECT_NE(refusal(specFor(dir / "empty.vdb"), 8).find("empty"), std::string::npos);

    auto fogged = block("density", 1.f);
    fogged->tree().root().setBackground(0.5f, true);
    write(dir / "background.vdb", {fogged});
    EXPECT_NE(refusal(specFor(dir / "background.vdb"), 8).find("background"), std::string::npos);

    // OpenVDB refuses to build a NaN transform, so the non-finite one is a
    // voxel size finite in double and infinite in the renderers' float.
    auto huge = block("density", 1.f);
    huge->setTransform(openvdb::math::Transform::createLinearTransform(1e300));
    write(dir / "huge.vdb", {huge});
    EXPECT_NE(refusal(specFor(dir / "huge.vdb"), 8).find("non-finite transform"), std::string::npos);
}

// The repro: active voxels at -(2^30 - 1) and 2^30 - 2 on every axis.
// The padded box is 2^31 voxels a side, one more than Coord::dim()'s int32
// holds: the 32-bit count wrapped to 0, passed the cap, and copyToDense wrote
// into an empty buffer (SIGSEGV).
TEST(VdbLoader, ActiveBoxTooWideForThirtyTwoBitSizesIsRefusedBeforeAnyCopy) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    auto g = openvdb::FloatGrid::create(0.f);
    g->setName("density");
    g->tree().setValueOn(openvdb::Coord(-1073741823), 1.f);
    g->tree().setValueOn(openvdb::Coord(1073741822), 1.f);
    write(dir / "wide.vdb", {g});
    const std::string why = refusal(specFor(dir / "wide.vdb"), 8);
    EXPECT_NE(why.find("2147483648x2147483648x2147483648"), std::string::npos) << why;
    EXPECT_NE(why.find("above the limit"), std::string::npos) << why;

    // One axis long enough to pass the cap alone when counted modulo 2^32.
    auto thin = openvdb::FloatGrid::create(0.f);
    thin->setName("density");
    thin->tree().setValueOn(openvdb::Coord(-2147483000, 0, 0), 1.f);
    thin->tree().setValueOn(openvdb::Coord(2147483000, 0, 0), 1.f);
    write(dir / "thin.vdb", {thin});
    EXPECT_NE(refusal(specFor(dir / "thin.vdb"), 8).find("above the limit"), std::string::npos);
}

// The padding voxel beyond index INT32_MAX (or below INT32_MIN) has no 32-bit
// coordinate: growing the box by one there overflowed.
TEST(VdbLoader, ActiveVoxelsAtTheEdgeOfTheIndexRangeAreRefused) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    for (const int edge : {INT_MAX, INT_MIN}) {
        auto g = openvdb::FloatGrid::create(0.f);
        g->setName("density");
        g->tree().setValueOn(openvdb::Coord(edge, 0, 0), 1.f);
        write(dir / "edge.vdb", {g});
        const std::string why = refusal(specFor(dir / "edge.vdb"), 8);
        EXPECT_NE(why.find("edge of OpenVDB's index range"), std::string::npos) << why;
    }
}

TEST(VdbLoader, SharedSmokeLoads) {
    VPL_REQUIRE_SCENES(scenes);
    const fs::path file = fs::path(scenes) / "vdb" / "smoke.vdb";
    if (!fs::exists(file)) GTEST_SKIP() << file << " not found";
    const Volume v = loadVdbVolume(specFor(file));
    EXPECT_NO_THROW(v.validate());
    EXPECT_GT(v.maxDensity(), 0.f);
    EXPECT_FALSE(v.constant());
    glm::vec3 lo, hi;
    v.worldBounds(lo, hi);
    std::cout << "smoke.vdb: " << v.nx << "x" << v.ny << "x" << v.nz << " voxels, max density " << v.maxDensity()
              << ", world bounds [" << lo.x << "," << lo.y << "," << lo.z << "] .. [" << hi.x << "," << hi.y << ","
              << hi.z << "], voxel " << v.voxelSizeWorld() << "\n";
}

#else

TEST(VdbLoader, WithoutOpenVdbEveryVdbVolumeIsRefusedNamingThePackages) {
    EXPECT_FALSE(haveOpenVdb());
    const std::string why = refusal(specFor("/nowhere/smoke.vdb"), 7);
    EXPECT_NE(why.find("libopenvdb-dev"), std::string::npos) << why;
}

#endif

}  // namespace vpl
