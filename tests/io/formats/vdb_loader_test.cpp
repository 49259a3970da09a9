// Reading OpenVDB fog grids (io/formats/vdb_loader.cpp). The good grid is written here
// with OpenVDB itself: a 16^3 block filled with active tiles (how fog volumes
// store their interior, which voxel iteration alone would miss), voxel size
// 0.1, moved by a translation; its dense copy must give the closed-form
// transmittance of a 1.6-unit box. The bad files (not VDB, truncated, an old
// format, missing grid, vector grid, level set, empty grid, non-zero
// background, a transform that overflows float, an active box too wide for
// 32-bit sizes, magic then garbage, lengths that OpenVDB 10 would trust) are
// written here too, each refused as an InputError at the config's place
// naming the file and the reason, with nothing from OpenVDB on stdout or
// stderr. ../shared/scenes/vdb/smoke.vdb is read where present.
#include "io/formats/vdb_loader.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#if VPLPOOL_TEST_HAVE_OPENVDB
#include <openvdb/io/Stream.h>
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

std::string readAll(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeAll(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary) << bytes;
}

// What the process wrote to fd 1 and fd 2 while f ran. OpenVDB's log4cplus
// console (Debian's build has one) writes to stdout; the fallback macros of
// its headers write to stderr.
template <typename F>
std::string consoleOutputOf(F&& f) {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    FILE* sink = std::tmpfile();
    EXPECT_NE(sink, nullptr);
    if (!sink) return "";
    struct Redirect {
        int savedOut = dup(1), savedErr = dup(2);
        explicit Redirect(int to) {
            dup2(to, 1);
            dup2(to, 2);
        }
        ~Redirect() {  // also when f throws: the test's own output must reach the console again
            std::cout.flush();
            std::cerr.flush();
            std::fflush(nullptr);
            dup2(savedOut, 1);
            dup2(savedErr, 2);
            close(savedOut);
            close(savedErr);
        }
    };
    {
        Redirect redirect(fileno(sink));
        f();
    }
    std::rewind(sink);
    std::string text;
    for (int c; (c = std::fgetc(sink)) != EOF;) text += char(c);
    std::fclose(sink);
    return text;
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

// The block with a few thousand single voxels of varying density beside it:
// leaves whose values are stored one by one, not only tiles.
openvdb::FloatGrid::Ptr blockAndVoxels(const std::string& name) {
    auto g = block(name, 0.5f);
    for (int i = 0; i < 3000; ++i)
        g->tree().setValueOn(openvdb::Coord(20 + i % 17, (3 * i) % 53, i % 31), 0.05f * float(1 + i % 13));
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
    const std::string cut = refusal(specFor(dir / "truncated.vdb", "smoke"), 7);
    EXPECT_NE(cut.find("truncated"), std::string::npos) << cut;

    {
        // Format version 221, before node mask compression: older than the checks know.
        std::string old = readAll(dir / "good.vdb");
        old[8] = char(221);
        writeAll(dir / "old.vdb", old);
    }
    const std::string old = refusal(specFor(dir / "old.vdb", "smoke"), 7);
    EXPECT_NE(old.find("format version is 221; this reader reads versions 222 to 224"), std::string::npos) << old;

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
// coordinate: growing the box by one there overflowed. Found by
// fuzz/vdb_fuzzer.cpp, the range is narrower: OpenVDB's copyToDense splits its
// box for TBB at (min + max) >> 1 and steps to a node's max + 1 in int32,
// which overflow for a box beyond +-2^30 (a voxel at 2^31 - 4097 crashed the
// loader, SIGSEGV). A voxel just inside loads.
TEST(VdbLoader, ActiveVoxelsBeyondTheDenseCopysIndexRangeAreRefused) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    for (const int x : {INT_MAX, INT_MIN, INT_MAX - 4096, (1 << 30) - 1, -(1 << 30)}) {
        auto g = openvdb::FloatGrid::create(0.f);
        g->setName("density");
        g->tree().setValueOn(openvdb::Coord(x, 0, 0), 1.f);
        write(dir / "edge.vdb", {g});
        const std::string why = refusal(specFor(dir / "edge.vdb"), 8);
        EXPECT_NE(why.find("x = " + std::to_string(x) + ", beyond +-2^30"), std::string::npos) << why;
    }
    for (const int x : {(1 << 30) - 2, -(1 << 30) + 1}) {
        auto g = openvdb::FloatGrid::create(0.f);
        g->setName("density");
        g->tree().setValueOn(openvdb::Coord(x, 0, 0), 1.f);
        write(dir / "inside.vdb", {g});
        EXPECT_FLOAT_EQ(loadVdbVolume(specFor(dir / "inside.vdb")).maxDensity(), 1.f) << x;
    }
}

// Cut copies of a file, every 5 % of its length and a few bytes short of
// the end, each refused as truncated; the whole file loads. One file holds
// the density grid alone (a cut lands in it), another a temperature grid
// after it (a cut lands in a grid not read), as simulation caches do; the
// third is written by io::Stream, whose files carry no grid offsets.
TEST(VdbLoader, EveryTruncationIsRefusedAndTheWholeFileLoads) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    write(dir / "alone.vdb", {blockAndVoxels("density")});
    write(dir / "two.vdb", {blockAndVoxels("density"), blockAndVoxels("temperature")});
    {
        std::ofstream out(dir / "stream.vdb", std::ios::binary);
        openvdb::io::Stream(out).write({blockAndVoxels("density")});
    }
    for (const char* name : {"alone.vdb", "two.vdb", "stream.vdb"}) {
        const std::string whole = readAll(dir / name);
        ASSERT_GT(whole.size(), 20000u) << name;
        const Volume v = loadVdbVolume(specFor(dir / name));
        EXPECT_EQ(v.nx * v.ny * v.nz, 39 * 55 * 33) << name;  // x -1..37, y -1..53, z -1..31
        EXPECT_FLOAT_EQ(v.maxDensity(), 0.65f) << name;

        std::vector<std::size_t> lengths;
        for (int percent = 5; percent < 100; percent += 5) lengths.push_back(whole.size() * percent / 100);
        for (std::size_t shortBy : {64, 8, 4, 1}) lengths.push_back(whole.size() - shortBy);
        for (const std::size_t n : lengths) {
            writeAll(dir / "cut.vdb", whole.substr(0, n));
            const std::string why = refusal(specFor(dir / "cut.vdb"), 7);
            EXPECT_NE(why.find("truncated"), std::string::npos) << name << " cut to " << n << " bytes: " << why;
        }
    }
}

// The second repro: the magic number, then bytes that are no VDB
// file. It was "has no grid named 'density'; grids in the file: none" after
// OpenVDB's own coloured warning ("unsupported VDB file format").
TEST(VdbLoader, MagicThenGarbageIsUnreadableAndOpenVdbPrintsNothing) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    std::minstd_rand random(7);
    std::string garbage(300, '\0');
    for (char& c : garbage) c = char(random() & 0xff);
    const std::string magic("\x20\x42\x44\x56\0\0\0\0", 8);
    write(dir / "good.vdb", {blockAndVoxels("density")});
    // The header (magic, versions, flags, uuid) of a real file, then garbage.
    const std::string header = readAll(dir / "good.vdb").substr(0, 57);
    writeAll(dir / "magic_garbage.vdb", magic + garbage);
    writeAll(dir / "header_garbage.vdb", header + garbage);
    for (const char* name : {"magic_garbage.vdb", "header_garbage.vdb"}) {
        std::string why;
        int line = 0;
        // The checks run outside the capture: a failing EXPECT prints at once.
        const std::string printed = consoleOutputOf([&] {
            try {
                loadVdbVolume(specFor(dir / name));
            } catch (const InputError& e) {
                why = e.message();
                line = e.where().line;
            }
        });
        EXPECT_EQ(printed, "") << name;
        ASSERT_FALSE(why.empty()) << name << " loaded";
        EXPECT_EQ(line, 7) << name << ": the file is at fault, not the grid: " << why;
        EXPECT_NE(why.find("this reader can read"), std::string::npos) << name << ": " << why;
        EXPECT_EQ(why.find("no grid named"), std::string::npos) << name << ": " << why;
        EXPECT_EQ(why.find("Error"), std::string::npos) << name << ": OpenVDB's exception text: " << why;
        for (const char c : why) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << name << ": a file byte quoted: " << why;
    }
}

// OpenVDB 10 trusts a file's lengths. A string's length is allocated and
// filled before the string is read: a grid name said to be 4 GiB long had
// OpenVDB allocate and fill 4 GiB, then fail.
TEST(VdbLoader, AGridNameLongerThanTheFileIsRefusedBeforeAnythingIsAllocated) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    write(dir / "good.vdb", {block("density", 1.f)});
    std::string bytes = readAll(dir / "good.vdb");
    // The first descriptor's name ("density", 7 bytes) follows the header and the file's empty metadata.
    const std::size_t name = bytes.find(std::string("\7\0\0\0density", 11));
    ASSERT_NE(name, std::string::npos);
    bytes.replace(name, 4, std::string("\xf0\xff\xff\xff", 4));
    writeAll(dir / "long_name.vdb", bytes);
    const std::string why = refusal(specFor(dir / "long_name.vdb"), 7);
    EXPECT_NE(why.find("truncated or damaged (it ends, at byte"), std::string::npos) << why;
    EXPECT_NE(why.find("inside a grid's name"), std::string::npos) << why;
}

// A chunk stored uncompressed (a negative length) is read by OpenVDB 10 at the
// length the file gives, into the node's buffer, before the two are compared:
// a leaf's 2048 bytes said to be 4096 wrote 2 kB past the buffer (OpenVDB 11
// compares first). Leaves of noise do not deflate, so zip stores them so; the
// first is lengthened, and a second follows it to be read into the overflow.
TEST(VdbLoader, AChunkLongerThanItsNodeIsRefusedBeforeOpenVdbReadsIt) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    auto g = openvdb::FloatGrid::create(0.f);
    g->setName("density");
    std::minstd_rand random(3);
    for (int i = 0; i < 1024; ++i) {
        // Random bits with bit 30 clear: an exponent below 128, so finite, and 31 bits of entropy.
        const std::uint32_t bits = std::uint32_t(random() ^ random() << 16) & 0xbfffffffu;
        float value;
        std::memcpy(&value, &bits, sizeof value);
        g->tree().setValueOn(openvdb::Coord(i % 8, i / 8 % 8, i / 64), value);  // z 0..15: two leaves
    }
    {
        openvdb::io::File file((dir / "noise.vdb").string());
        file.setCompression(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
        file.write({g});
    }
    EXPECT_NO_THROW(loadVdbVolume(specFor(dir / "noise.vdb")));
    std::string bytes = readAll(dir / "noise.vdb");
    const std::string minus2048("\x00\xf8\xff\xff\xff\xff\xff\xff", 8), minus4096("\x00\xf0\xff\xff\xff\xff\xff\xff", 8);
    const std::size_t chunk = bytes.find(minus2048);
    ASSERT_NE(chunk, std::string::npos) << "the leaf's values were compressed after all";
    bytes.replace(chunk, 8, minus4096);
    writeAll(dir / "long_chunk.vdb", bytes);
    const std::string why = refusal(specFor(dir / "long_chunk.vdb"), 7);
    EXPECT_NE(why.find("stored values are 4096 bytes where its masks give 2048"), std::string::npos) << why;
}

// The delayed-load index in every grid's metadata ("file_delayed_load", type
// "__delayedload") serves OpenVDB's lazy reading only; its OpenVDB 10 parser
// reads a Blosc header of 16 bytes from a chunk the file says is 1 byte long.
// Damaged, it is stepped over, and the grid loads.
TEST(VdbLoader, ADamagedDelayedLoadIndexIsSteppedOver) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    write(dir / "good.vdb", {blockAndVoxels("density")});
    std::string bytes = readAll(dir / "good.vdb");
    const std::string type = "__delayedload";
    const std::size_t at = bytes.find(type);
    ASSERT_NE(at, std::string::npos);
    // After the type: the value's size, then the index's leaf count and its mask's compressed length.
    const std::size_t maskLength = at + type.size() + 8;
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + maskLength, 4);
    ASSERT_GT(length, 16u) << "the index's mask was not Blosc-compressed";
    length = 1;
    std::memcpy(bytes.data() + maskLength, &length, 4);
    writeAll(dir / "bad_index.vdb", bytes);
    const Volume v = loadVdbVolume(specFor(dir / "bad_index.vdb"));
    EXPECT_FLOAT_EQ(v.maxDensity(), 0.65f);
}

// Found by fuzz/vdb_fuzzer.cpp: whether values are stored as halves is what
// the grid's metadata says once OpenVDB has read it, not the descriptor's
// "_HalfFloat" suffix. A half grid whose flag's name was garbled passed the
// check as halves and was read by OpenVDB as floats (it asked for 8.6 GB).
// Either way round, the check now reads as OpenVDB will and refuses the
// values that do not fit.
TEST(VdbLoader, TheHalfFloatFlagIsTakenFromTheGridsMetadataAsOpenVdbDoes) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    auto half = blockAndVoxels("density");
    half->setSaveFloatAsHalf(true);
    write(dir / "half.vdb", {half});
    auto floats = blockAndVoxels("density");
    floats->setSaveFloatAsHalf(false);  // the flag written, as false
    write(dir / "float.vdb", {floats});
    EXPECT_NO_THROW(loadVdbVolume(specFor(dir / "half.vdb")));
    const std::string flag = "is_saved_as_half_float";
    std::string noFlag = readAll(dir / "half.vdb");
    const std::size_t at = noFlag.find(flag);
    ASSERT_NE(at, std::string::npos);
    noFlag[at + flag.size() - 1] = 'T';  // another name: no flag, so floats
    writeAll(dir / "half_without_flag.vdb", noFlag);
    std::string flagged = readAll(dir / "float.vdb");
    // The flag's entry: name, type "bool", the value's size (1), the value.
    const std::size_t value = flagged.find(flag + std::string("\4\0\0\0bool\1\0\0\0", 12));
    ASSERT_NE(value, std::string::npos);
    ASSERT_EQ(flagged[value + flag.size() + 12], '\0');
    flagged[value + flag.size() + 12] = 1;  // halves
    writeAll(dir / "float_flagged_half.vdb", flagged);
    for (const char* name : {"half_without_flag.vdb", "float_flagged_half.vdb"}) {
        // Refused by the check, which says where; not after OpenVDB has misread it.
        const std::string why = refusal(specFor(dir / name), 7);
        EXPECT_NE(why.find("this reader can read: it is"), std::string::npos) << name << ": " << why;
        EXPECT_EQ(why.find("cannot parse it"), std::string::npos) << name << ": " << why;
    }
}

// A tree claiming two buffers makes OpenVDB warn ("multi-buffer trees are no
// longer supported") and read on; the grid is fine, so it loads, silently.
TEST(VdbLoader, OpenVdbWarningsAboutAFileStayOffTheConsole) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    auto g = block("density", 1.f);
    write(dir / "good.vdb", {g});
    std::string bytes = readAll(dir / "good.vdb");
    // The tree's buffer count (int32 1) follows the grid's transform.
    std::ostringstream xf;
    g->transform().write(xf);
    const std::size_t at = bytes.find(xf.str());
    ASSERT_NE(at, std::string::npos);
    const std::size_t count = at + xf.str().size();
    ASSERT_EQ(bytes.substr(count, 4), std::string("\1\0\0\0", 4));
    bytes[count] = 2;
    writeAll(dir / "two_buffers.vdb", bytes);
    Volume v;
    const std::string printed = consoleOutputOf([&] { v = loadVdbVolume(specFor(dir / "two_buffers.vdb")); });
    EXPECT_EQ(printed, "");
    EXPECT_FLOAT_EQ(v.maxDensity(), 1.f);
}

// Found by fuzz/vdb_fuzzer.cpp: a scale map with a 0 on one axis reads (its
// read inverts nothing), then OpenVDB's getAffineMap threw ArithmeticError
// out of the loader, which ended the process.
TEST(VdbLoader, ATransformWithAZeroScaleIsRefusedAsSingular) {
    const fs::path dir = vpltest::freshTempDir("vdb");
    auto g = block("density", 1.f);
    g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    write(dir / "good.vdb", {g});
    std::string bytes = readAll(dir / "good.vdb");
    // UniformScaleMap stores its scale first: three doubles after the type's name.
    const std::string type = "UniformScaleMap";
    const std::size_t at = bytes.find(type);
    ASSERT_NE(at, std::string::npos);
    double scale = 0;
    std::memcpy(&scale, bytes.data() + at + type.size(), sizeof scale);
    ASSERT_DOUBLE_EQ(scale, 0.1);
    scale = 0;
    std::memcpy(bytes.data() + at + type.size(), &scale, sizeof scale);
    writeAll(dir / "zero_scale.vdb", bytes);
    const std::string why = refusal(specFor(dir / "zero_scale.vdb"), 8);
    EXPECT_NE(why.find("singular transform"), std::string::npos) << why;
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
