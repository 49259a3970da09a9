#include "io/formats/vdb_loader.h"

#include "io/formats/vdb_file_check.h"
#include "pipeline/error.h"
#include "pipeline/text.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/io.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <streambuf>
#include <string>
#include <vector>

namespace vpl {

namespace {

using vdb::NotAVolume;
using vdb::Unreadable;

// OpenVDB files start with this 64-bit magic number (little-endian on disk).
constexpr unsigned char kVdbMagic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};

std::string listNames(const std::vector<std::string>& names) {
    if (names.empty()) return "none";
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "'" : ", '") + printableName(n) + "'";
    return s;
}

// OpenVDB tells of a damaged file on the console as well as by exception: its
// library through log4cplus, which Debian's build has, on stdout in ANSI colours
// ("WARN: unsupported VDB file format"); the code of its headers compiled into
// a program through std::cerr ("WARNING: multi-buffer trees are no longer
// supported"). openvdb::logging::setLevel reaches neither (OpenVDB's CMake
// module does not see the system's log4cplus, so this build compiles its stub).
// The loader says what is wrong itself, so both streams discard while OpenVDB
// reads; vplpool loads volumes on its one thread, before it renders.
class ConsoleMuted {
public:
    ConsoleMuted() : out_(std::cout.rdbuf(&discard_)), err_(std::cerr.rdbuf(&discard_)) {}
    ~ConsoleMuted() {
        std::cout.rdbuf(out_);
        std::cerr.rdbuf(err_);
    }
    ConsoleMuted(const ConsoleMuted&) = delete;
    ConsoleMuted& operator=(const ConsoleMuted&) = delete;

private:
    struct Discard : std::streambuf {
        int overflow(int c) override { return traits_type::not_eof(c); }
    };
    Discard discard_;  // declared first: the streams point at it from out_'s initialiser on
    std::streambuf* out_;
    std::streambuf* err_;
};

// One grid out of a .vdb file through io::Archive, the base of OpenVDB's File
// and Stream, whose protected members read a file's parts. io::File never looks
// at its stream's state: a read past the end leaves the values as they were and
// reading goes on, so a cut file loaded as a grid (smoke.vdb cut anywhere from
// 5 % of its length to 4 bytes short did). Here the stream throws at the first
// short read; every grid descriptor's offsets must lie in order within the
// file, which also catches a cut inside a grid that is skipped, not read; and
// no part reaches OpenVDB before io/formats/vdb_file_check.h has walked it.
class GridReader : public openvdb::io::Archive {
public:
    struct Found {
        openvdb::GridBase::Ptr grid;     // null when no grid has the name; not read unless it is float
        std::vector<std::string> names;  // every grid's, in file order
    };

    // `in` must throw on a short read (exceptions(failbit | badbit)).
    Found read(std::istream& in, std::int64_t sizeBytes, const std::string& name) {
        readHeader(in);
        // Tag the stream with the header's versions and compression, as io::File::open does.
        auto streamMeta = std::make_shared<openvdb::io::StreamMetadata>();
        openvdb::io::setStreamMetadataPtr(in, streamMeta, /*transfer=*/false);
        setFormatVersion(in);
        setLibraryVersion(in);
        setDataCompression(in);
        vdb::skipMetadata(in, sizeBytes);  // the file's own metadata: not needed
        const std::int32_t count = readGridCount(in);
        // A descriptor takes at least 36 bytes (three string lengths, three offsets).
        if (count < 0 || std::int64_t(count) * 36 > sizeBytes - std::int64_t(in.tellg()))
            throw Unreadable{"it is truncated or damaged (it claims " + std::to_string(count) + " grids)"};

        Found out;
        std::vector<Record> records;
        for (std::int32_t i = 0; i < count; ++i) {
            vdb::checkDescriptorStrings(in, sizeBytes);
            openvdb::io::GridDescriptor gd;
            gd.read(in);
            out.names.push_back(gd.gridName());
            if (inputHasGridOffsets()) {
                checkOffsets(gd, in.tellg(), sizeBytes);
                records.push_back(Record{gd, gd.getGridPos(), gd.getEndPos()});
                gd.seekToEnd(in);
            } else {
                // io::Stream's files have no offsets: the next descriptor follows the record.
                if (!isFloat(gd))
                    throw Unreadable{"it has no grid offsets (io::Stream's format), and grid '" +
                                     printableName(gd.gridName()) + "' is not a float grid, which this reader cannot "
                                     "step over"};
                const std::int64_t start = in.tellg();
                vdb::checkFloatGridRecord(in, sizeBytes, gd);
                records.push_back(Record{gd, start, std::int64_t(in.tellg())});
            }
        }
        if (const std::int64_t end = in.tellg(); end != sizeBytes)
            throw Unreadable{"it is damaged (" + std::to_string(sizeBytes - end) + " bytes follow its last grid)"};

        auto find = [&](const std::string& key, bool byGridName) {
            return std::find_if(records.begin(), records.end(), [&](const Record& r) {
                return (byGridName ? r.gd.gridName() : r.gd.uniqueName()) == key;
            });
        };
        const auto wanted = find(name, true);
        if (wanted == records.end()) return out;
        // Only a float grid can be a volume: the others are refused by type, unread.
        if (!isFloat(wanted->gd)) {
            out.grid = createGrid(wanted->gd);
            return out;
        }
        out.grid = readRecord(in, sizeBytes, *wanted);
        // An instance shares another grid's tree; its own record holds only metadata and transform.
        if (wanted->gd.isInstance()) {
            const auto parent = find(wanted->gd.instanceParentName(), false);
            if (parent == records.end() || parent == wanted || !isFloat(parent->gd) || parent->gd.isInstance())
                throw Unreadable{"it is damaged (grid '" + printableName(wanted->gd.gridName()) +
                                 "' shares the tree of a float grid it does not hold)"};
            out.grid->setTree(readRecord(in, sizeBytes, *parent)->baseTreePtr());
        }
        return out;
    }

private:
    struct Record {
        openvdb::io::GridDescriptor gd;
        std::int64_t start, end;  // the grid's bytes: compression flags to the end of its tree
    };

    static bool isFloat(const openvdb::io::GridDescriptor& gd) {
        return createGrid(gd)->isType<openvdb::FloatGrid>();
    }

    static openvdb::GridBase::Ptr createGrid(const openvdb::io::GridDescriptor& gd) {
        // GridDescriptor::read has already refused a type that is not registered.
        openvdb::GridBase::Ptr grid = openvdb::GridBase::createGrid(gd.gridType());
        grid->setSaveFloatAsHalf(gd.saveFloatAsHalf());
        return grid;
    }

    static void checkOffsets(const openvdb::io::GridDescriptor& gd, std::int64_t here, std::int64_t sizeBytes) {
        const std::string grid = "grid '" + printableName(gd.gridName()) + "'";
        // An instance has no blocks of its own: its block offset stays 0.
        const bool blocksInOrder =
            gd.isInstance() || (gd.getGridPos() <= gd.getBlockPos() && gd.getBlockPos() <= gd.getEndPos());
        if (!(here <= gd.getGridPos() && gd.getGridPos() <= gd.getEndPos() && blocksInOrder))
            throw Unreadable{"it is damaged (" + grid + ": its offsets are out of order)"};
        if (gd.getEndPos() > sizeBytes)
            throw Unreadable{"it is truncated (" + grid + " ends at byte " + std::to_string(gd.getEndPos()) +
                             ", past the end of the file at byte " + std::to_string(sizeBytes) + ")"};
    }

    // Checks a float grid's record, then lets OpenVDB read it.
    static openvdb::GridBase::Ptr readRecord(std::istream& in, std::int64_t sizeBytes, const Record& r) {
        const std::string grid = "grid '" + printableName(r.gd.gridName()) + "'";
        in.seekg(r.start);
        vdb::checkFloatGridRecord(in, sizeBytes, r.gd);
        // A record that does not end where its descriptor says would be misread: its values cannot be trusted.
        if (std::int64_t(in.tellg()) != r.end)
            throw Unreadable{"it is damaged (" + grid + " does not end where its descriptor says)"};
        const openvdb::GridBase::Ptr out = createGrid(r.gd);
        in.seekg(r.start);
        Archive::readGrid(out, r.gd, in);
        if (std::int64_t(in.tellg()) != r.end)
            throw Unreadable{"it is damaged (OpenVDB read " + grid + " to another end than its check)"};
        return out;
    }
};

}  // namespace

bool haveOpenVdb() { return true; }

Volume loadVdbVolume(const VolumeSpec& spec) {
    const std::string& path = spec.file;
    auto fail = [&](const SourceLoc& where, const std::string& why) -> InputError {
        return InputError(where, "volume " + path + ": " + why);
    };
    const std::string unreadable = "is not an OpenVDB file this reader can read: ";
    const std::string openvdbName = std::string("OpenVDB ") + openvdb::getLibraryVersionString();
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw fail(spec.fileWhere, "file not found");
    if (!std::filesystem::is_regular_file(status)) throw fail(spec.fileWhere, "is not a regular file");
    const std::uintmax_t sizeBytes = std::filesystem::file_size(path, ec);
    if (ec) throw fail(spec.fileWhere, "cannot be read (" + ec.message() + ")");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw fail(spec.fileWhere, "cannot be opened for reading");
    {
        // The magic number and the format version, checked here: OpenVDB would
        // warn of a version above its own and read on into the garbage.
        unsigned char head[12] = {};
        in.read(reinterpret_cast<char*>(head), sizeof head);
        if (in.gcount() < 8 || std::memcmp(head, kVdbMagic, 8) != 0)
            throw fail(spec.fileWhere, "is not an OpenVDB file (no VDB magic number at its start)");
        if (in.gcount() < 12) throw fail(spec.fileWhere, unreadable + "it is truncated (inside its header)");
        std::uint32_t version = 0;
        std::memcpy(&version, head + 8, 4);
        if (version > openvdb::OPENVDB_FILE_VERSION || version < vdb::kOldestCheckedFileVersion)
            throw fail(spec.fileWhere, unreadable + "its format version is " + std::to_string(version) +
                                           "; this reader reads versions " +
                                           std::to_string(vdb::kOldestCheckedFileVersion) + " to " +
                                           std::to_string(openvdb::OPENVDB_FILE_VERSION) + " (" + openvdbName + ")");
        in.seekg(0);
    }

    GridReader::Found found;
    {
        ConsoleMuted muted;
        static std::once_flag once;
        std::call_once(once, vdb::initializeOpenVdb);
        in.exceptions(std::ios::failbit | std::ios::badbit);
        try {
            found = GridReader().read(in, std::int64_t(sizeBytes), spec.grid);
        } catch (const Unreadable& u) {
            throw fail(spec.fileWhere, unreadable + u.why);
        } catch (const NotAVolume& n) {
            throw fail(spec.gridWhere, "grid '" + spec.grid + "' " + n.why);
        } catch (const std::exception&) {
            // OpenVDB's text may quote the file's bytes; what it ran into is said here instead.
            if (in.eof())
                throw fail(spec.fileWhere, unreadable + "it is truncated or damaged (its data runs past the end of "
                                                        "the file at byte " +
                                               std::to_string(sizeBytes) + ")");
            throw fail(spec.fileWhere, unreadable + "it is damaged (" + openvdbName + " cannot parse it)");
        }
    }
    if (!found.grid)
        throw fail(spec.gridWhere,
                   "has no grid named '" + spec.grid + "'; grids in the file: " + listNames(found.names));
    const openvdb::GridBase::Ptr base = found.grid;
    const std::string gridDesc = "grid '" + spec.grid + "'";
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid)
        throw fail(spec.gridWhere, gridDesc + " holds " + printableName(base->valueType()) +
                                       " values; a volume needs a float fog (density) grid");
    if (grid->getGridClass() == openvdb::GRID_LEVEL_SET)
        throw fail(spec.gridWhere, gridDesc + " is a level set (a surface), not a fog volume; convert it to fog "
                                              "first (e.g. OpenVDB's tools::sdfToFogVolume): vplpool renders "
                                              "only fog (density) grids as media");
    if (grid->activeVoxelCount() == 0) throw fail(spec.gridWhere, gridDesc + " is empty (no active voxels)");
    if (grid->background() != 0.f)
        throw fail(spec.gridWhere, gridDesc + " has background " + std::to_string(grid->background()) +
                                       "; a fog volume's background (density outside it) must be 0");
    const openvdb::math::Transform& xf = grid->transform();
    if (!xf.isLinear())
        throw fail(spec.gridWhere, gridDesc + " has a non-linear (" + xf.mapType() +
                                       ") transform; only linear (affine) transforms are supported");
    // A map read from the file inverts nothing; its affine form does, and throws where it is singular.
    openvdb::Mat4d m;
    try {
        m = xf.baseMap()->getAffineMap()->getMat4();
    } catch (const openvdb::ArithmeticError&) {
        throw fail(spec.gridWhere, gridDesc + " has a singular transform (OpenVDB cannot invert it)");
    }
    // OpenVDB maps row vectors (world = index * M): M's row i is glm's column i.
    glm::dmat4 worldFromIndex(1.0);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            if (!std::isfinite(m(i, j))) throw fail(spec.gridWhere, gridDesc + " has a non-finite transform");
            worldFromIndex[i][j] = m(i, j);
        }
    const double det = glm::determinant(glm::dmat3(worldFromIndex));
    if (!std::isfinite(det)) throw fail(spec.gridWhere, gridDesc + " has a non-finite transform (its volume overflows)");
    if (std::abs(det) < 1e-30)
        throw fail(spec.gridWhere, gridDesc + " has a singular transform (voxel size 0)");

    // The active box grown by one voxel of background, sized in 64 bits from its
    // corners: it can span the whole 32-bit index range, where Coord::dim() and
    // expand(1) overflow int32 (a count that wrapped to 0 once passed the cap).
    const openvdb::CoordBBox active = grid->evalActiveVoxelBoundingBox();
    std::int64_t lo[3], hi[3];
    std::uint64_t dim[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::int64_t(active.min()[a]) - 1;
        hi[a] = std::int64_t(active.max()[a]) + 1;
        dim[a] = std::uint64_t(hi[a] - lo[a] + 1);
    }
    std::uint64_t voxels = 0;
    const bool overflows =
        __builtin_mul_overflow(dim[0], dim[1], &voxels) || __builtin_mul_overflow(voxels, dim[2], &voxels);
    if (overflows || voxels > kMaxVolumeVoxels)
        throw fail(spec.gridWhere, gridDesc + " needs a dense copy of " + std::to_string(dim[0]) + "x" +
                                       std::to_string(dim[1]) + "x" + std::to_string(dim[2]) + " voxels (" +
                                       (overflows ? std::string("more than 2^64") : std::to_string(voxels)) +
                                       "), above the limit of " + std::to_string(kMaxVolumeVoxels) +
                                       " (256 MiB of floats)");
    // OpenVDB's copyToDense splits its box for TBB at (min + max) >> 1 and steps to
    // a node's max + 1 in int32: both overflow for a box beyond +-2^30 (a voxel at
    // 2^31 - 4097 crashed it), and the padding voxel beyond INT32_MAX has no index.
    constexpr std::int64_t kIndexMin = -(std::int64_t(1) << 30);
    constexpr std::int64_t kIndexMax = (std::int64_t(1) << 30) - 1;
    for (int a = 0; a < 3; ++a)
        if (lo[a] < kIndexMin || hi[a] > kIndexMax)
            throw fail(spec.gridWhere,
                       gridDesc + " has active voxels too far from the index origin (" + "xyz"[a] + " = " +
                           std::to_string(lo[a] < kIndexMin ? lo[a] + 1 : hi[a] - 1) +
                           ", beyond +-2^30, where OpenVDB's dense copy overflows its 32-bit indices)");
    const openvdb::CoordBBox box{openvdb::Coord(int(lo[0]), int(lo[1]), int(lo[2])),
                                 openvdb::Coord(int(hi[0]), int(hi[1]), int(hi[2]))};
    Volume v;
    v.name = path + ":" + spec.grid;
    v.nx = int(dim[0]);
    v.ny = int(dim[1]);
    v.nz = int(dim[2]);
    v.density.assign(std::size_t(voxels), 0.f);
    {
        // LayoutXYZ: x fastest, then y, then z, as pipeline/volume.h rule 1 stores voxels.
        openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(box, v.density.data());
        openvdb::tools::copyToDense(*grid, dense);
    }
    for (float& d : v.density) {
        if (!std::isfinite(d)) throw fail(spec.gridWhere, gridDesc + " holds non-finite values");
        d = std::max(d, 0.f);
    }
    // Dense voxel i sits at VDB index box.min + i, whose centre is grid-space i + 0.5.
    const glm::dmat4 indexFromGrid =
        glm::translate(glm::dmat4(1.0), glm::dvec3(double(lo[0]), double(lo[1]), double(lo[2])) - glm::dvec3(0.5));
    v.worldFromGrid = glm::mat4(glm::dmat4(spec.worldFromVolume) * worldFromIndex * indexFromGrid);
    // What the renderers use is single precision: a transform finite in double may not be.
    bool finite = true;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) finite = finite && std::isfinite(v.worldFromGrid[c][r]);
    const float detF = glm::determinant(glm::mat3(v.worldFromGrid));
    if (!finite || !std::isfinite(detF))
        throw fail(spec.gridWhere, gridDesc + " has a non-finite transform in single precision (with the config's "
                                              "transform applied)");
    if (detF == 0.f) throw fail(spec.gridWhere, gridDesc + " has a singular transform in single precision");
    v.sigmaS = spec.sigmaS;
    v.sigmaA = spec.sigmaA;
    v.g = spec.g;
    return v;
}

}  // namespace vpl
