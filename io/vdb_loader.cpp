#include "io/vdb_loader.h"

#include "pipeline/error.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>

namespace vpl {

namespace {

// OpenVDB files start with this 32-bit magic number (little-endian on disk).
constexpr unsigned char kVdbMagic[4] = {0x20, 0x42, 0x44, 0x56};

std::string listNames(const std::vector<std::string>& names) {
    if (names.empty()) return "none";
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
    return s;
}

}  // namespace

bool haveOpenVdb() { return true; }

Volume loadVdbVolume(const VolumeSpec& spec) {
    const std::string& path = spec.file;
    auto fail = [&](const SourceLoc& where, const std::string& why) -> InputError {
        return InputError(where, "volume " + path + ": " + why);
    };
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw fail(spec.fileWhere, "file not found");
    if (!std::filesystem::is_regular_file(status)) throw fail(spec.fileWhere, "is not a regular file");
    {
        std::ifstream in(path, std::ios::binary);
        unsigned char head[4] = {0, 0, 0, 0};
        in.read(reinterpret_cast<char*>(head), 4);
        if (!in || std::memcmp(head, kVdbMagic, 4) != 0)
            throw fail(spec.fileWhere, "is not an OpenVDB file (no VDB magic number at its start)");
    }
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });

    openvdb::GridBase::Ptr base;
    std::vector<std::string> names;
    try {
        openvdb::io::File file(path);
        file.open(false);  // read everything now: no file handle kept for delayed loading
        for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(*it);
        if (std::find(names.begin(), names.end(), spec.grid) == names.end()) {
            file.close();
            throw fail(spec.gridWhere, "has no grid named '" + spec.grid + "'; grids in the file: " + listNames(names));
        }
        base = file.readGrid(spec.grid);
        file.close();
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw fail(spec.fileWhere, std::string("cannot read it as OpenVDB: ") + e.what());
    }
    if (!base) throw fail(spec.gridWhere, "grid '" + spec.grid + "' could not be read");
    const std::string gridDesc = "grid '" + spec.grid + "'";
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid)
        throw fail(spec.gridWhere, gridDesc + " holds " + base->valueType() +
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
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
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
    constexpr std::int64_t kIndexMin = std::numeric_limits<std::int32_t>::min();
    constexpr std::int64_t kIndexMax = std::numeric_limits<std::int32_t>::max();
    for (int a = 0; a < 3; ++a)
        if (lo[a] < kIndexMin || hi[a] > kIndexMax)
            throw fail(spec.gridWhere,
                       gridDesc + " has active voxels at the edge of OpenVDB's index range (" + "xyz"[a] + " = " +
                           std::to_string(lo[a] < kIndexMin ? lo[a] + 1 : hi[a] - 1) +
                           "), where the voxel of background around them has no index");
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
