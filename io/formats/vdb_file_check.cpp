#include "io/formats/vdb_file_check.h"

#include "pipeline/text.h"

#include <openvdb/Grid.h>
#include <openvdb/MetaMap.h>
#include <openvdb/Metadata.h>
#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/math/Transform.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

namespace vpl::vdb {

namespace {

// Reads a stream that throws at a short read, and never asks it for more than
// the file holds: a length is checked against what is left before anything
// of that length is read, skipped or allocated.
class Bytes {
public:
    Bytes(std::istream& in, std::int64_t sizeBytes) : in_(in), size_(sizeBytes) {}

    std::int64_t at() const { return std::int64_t(in_.tellg()); }

    void need(std::uint64_t n, const char* what) const {
        const std::int64_t left = size_ - at();
        if (left < 0 || n > std::uint64_t(left))
            throw Unreadable{"it is truncated or damaged (it ends, at byte " + std::to_string(size_) + ", inside " +
                             what + ")"};
    }
    template <typename T>
    T get(const char* what) {
        need(sizeof(T), what);
        T v;
        in_.read(reinterpret_cast<char*>(&v), sizeof v);
        return v;
    }
    void skip(std::uint64_t n, const char* what) {
        need(n, what);
        in_.seekg(std::streamoff(n), std::ios_base::cur);
    }
    std::string string(const char* what) {
        const auto n = get<std::uint32_t>(what);
        need(n, what);
        std::string s(n, '\0');
        in_.read(s.data(), std::streamsize(n));
        return s;
    }
    // A node mask: bit i of word i / 64, as util::NodeMask stores it.
    std::vector<std::uint64_t> mask(std::size_t bytes, const char* what) {
        need(bytes, what);
        std::vector<std::uint64_t> words(bytes / 8);
        in_.read(reinterpret_cast<char*>(words.data()), std::streamsize(bytes));
        return words;
    }

private:
    std::istream& in_;
    std::int64_t size_;
};

std::uint64_t countOn(const std::vector<std::uint64_t>& mask) {
    std::uint64_t n = 0;
    for (const std::uint64_t w : mask) n += std::uint64_t(std::popcount(w));
    return n;
}

std::uint32_t littleEndian32(const unsigned char* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// A float tree (5-4-3: a root table over 32^3 nodes over 16^3 nodes over 8^3
// leaves) as RootNode, InternalNode and LeafNode read it: every node's
// topology depth first, then each leaf's buffer in the root table's order.
class TreeCheck {
public:
    TreeCheck(Bytes& bytes, const std::string& grid, std::uint32_t compression, bool half)
        : b_(bytes), grid_(grid), compression_(compression), valueBytes_(half ? 2 : 4), half_(half) {}

    void run() {
        b_.get<std::int32_t>("the tree's buffer count");  // OpenVDB reads on whatever it says
        b_.skip(4, "the tree's background");             // a float, also where values are halves
        const auto tiles = b_.get<std::uint32_t>("the root's tile count");
        const auto children = b_.get<std::uint32_t>("the root's child count");
        if (tiles == 0 && children == 0) return;
        b_.need(std::uint64_t(tiles) * 17, "the root's tiles");
        constexpr std::uint64_t kTile = ~std::uint64_t(0);
        // Origin -> leaves under that child, or kTile; in Coord's order, as RootNode's table.
        std::map<std::array<std::int32_t, 3>, std::uint64_t> table;
        auto entry = [&](std::uint64_t what) {
            std::array<std::int32_t, 3> origin;
            for (auto& c : origin) c = b_.get<std::int32_t>("a root entry's origin");
            // OpenVDB keys its table by the origin as read: one off the 4096-voxel grid, or a
            // second at one origin (OpenVDB overwrites the first, losing it), is no tree it wrote.
            for (const std::int32_t c : origin)
                if (c & 4095) damaged("a root entry lies off the tree's 4096-voxel grid");
            if (!table.emplace(origin, what).second) damaged("two root entries have one origin");
            return origin;
        };
        for (std::uint32_t i = 0; i < tiles; ++i) {
            entry(kTile);
            b_.skip(4, "a root tile's value");
            if (b_.get<std::uint8_t>("a root tile's state") > 1) damaged("a root tile's state is not 0 or 1");
        }
        for (std::uint32_t i = 0; i < children; ++i) {
            const auto origin = entry(0);
            table[origin] = node(5);
        }
        for (const auto& [origin, leaves] : table) {
            if (leaves == kTile) continue;
            for (std::uint64_t i = 0; i < leaves; ++i) {
                // LeafNode::readBuffers reads the leaf's value mask again and counts from that one.
                const auto valueMask = b_.mask(64, "a leaf's value mask");
                values(512, countOn(valueMask), 64);
            }
        }
    }

private:
    [[noreturn]] void damaged(const std::string& what) const {
        throw Unreadable{"it is damaged (grid '" + printableName(grid_) + "': " + what + ")"};
    }

    // An internal node's topology (log2Dim 5 or 4) and its children's; the leaves below it.
    std::uint64_t node(int log2Dim) {
        const std::uint32_t count = 1u << (3 * log2Dim);
        const std::size_t maskBytes = count / 8;
        const auto childMask = b_.mask(maskBytes, "a node's child mask");
        const auto valueMask = b_.mask(maskBytes, "a node's value mask");
        values(count, countOn(valueMask), maskBytes);
        std::uint64_t leaves = 0;
        for (std::uint32_t i = 0; i < count; ++i) {
            if (!(childMask[i / 64] >> (i % 64) & 1)) continue;
            if (log2Dim == 5) {
                leaves += node(4);
            } else {
                b_.skip(64, "a leaf's value mask");  // a leaf's topology is its value mask
                ++leaves;
            }
        }
        return leaves;
    }

    // io::readCompressedValues: a flag, inactive values, a selection mask, then the
    // stored values (the active ones alone where the grid is mask-compressed).
    void values(std::uint32_t count, std::uint64_t active, std::size_t maskBytes) {
        const auto flag = b_.get<std::int8_t>("a node's value flag");
        using namespace openvdb::io;
        if (flag == NO_MASK_AND_ONE_INACTIVE_VAL || flag == MASK_AND_ONE_INACTIVE_VAL ||
            flag == MASK_AND_TWO_INACTIVE_VALS)
            b_.skip(4, "a node's inactive value");  // a float, also where values are halves
        if (flag == MASK_AND_TWO_INACTIVE_VALS) b_.skip(4, "a node's second inactive value");
        if (flag == MASK_AND_NO_INACTIVE_VALS || flag == MASK_AND_ONE_INACTIVE_VAL ||
            flag == MASK_AND_TWO_INACTIVE_VALS)
            b_.skip(maskBytes, "a node's selection mask");
        const bool maskCompressed = compression_ & COMPRESS_ACTIVE_MASK;
        const std::uint64_t stored = (maskCompressed && flag != NO_MASK_AND_ALL_VALS) ? active : count;
        if (half_ && stored == 0) return;  // io::HalfReader reads nothing then
        const std::uint64_t bytes = stored * valueBytes_;
        if (compression_ & COMPRESS_BLOSC) {
            chunk(bytes, true);
        } else if (compression_ & COMPRESS_ZIP) {
            chunk(bytes, false);
        } else {
            b_.skip(bytes, "a node's values");
        }
    }

    // bloscFromStream / unzipFromStream: a signed 64-bit length, negative for values stored as they are.
    void chunk(std::uint64_t bytes, bool blosc) {
        const auto length = b_.get<std::int64_t>("a node's chunk length");
        if (length <= 0) {
            // OpenVDB 10 reads -length bytes into a buffer of `bytes` before it compares the two.
            if (std::uint64_t(0) - std::uint64_t(length) != bytes)
                damaged("a node's stored values are " + std::to_string(std::uint64_t(0) - std::uint64_t(length)) +
                        " bytes where its masks give " + std::to_string(bytes));
            b_.skip(bytes, "a node's values");
            return;
        }
        b_.need(std::uint64_t(length), "a node's compressed values");
        if (blosc) {
            // Blosc's header gives the sizes it decompresses by: both must be the chunk's.
            if (length < 16) damaged("a Blosc chunk is shorter than its header");
            unsigned char header[16];
            for (unsigned char& c : header) c = b_.get<unsigned char>("a Blosc header");
            if (littleEndian32(header + 4) != bytes || littleEndian32(header + 12) != std::uint64_t(length))
                damaged("a Blosc chunk's header does not match the node's size or the chunk's length");
            b_.skip(std::uint64_t(length) - 16, "a node's compressed values");
        } else {
            b_.skip(std::uint64_t(length), "a node's compressed values");
        }
    }

    Bytes& b_;
    const std::string& grid_;
    std::uint32_t compression_;
    std::uint64_t valueBytes_;
    bool half_;
};

void metadata(Bytes& b) {
    const auto count = b.get<std::uint32_t>("a metadata count");
    for (std::uint32_t i = 0; i < count; ++i) {
        b.string("a metadata name");
        const std::string type = b.string("a metadata type");
        const auto bytes = b.get<std::uint32_t>("a metadata value's size");
        b.need(bytes, "a metadata value");
        // A registered type of fixed size reads its own size, whatever the file says: they must agree.
        if (type != openvdb::StringMetadata::staticTypeName() && openvdb::Metadata::isRegisteredType(type)) {
            const openvdb::Index32 expected = openvdb::Metadata::createMetadata(type)->size();
            if (bytes != expected)
                throw Unreadable{"it is damaged (a " + printableName(type) + " metadata value of " + std::to_string(bytes) +
                                 " bytes, not " + std::to_string(expected) + ")"};
            if (type == openvdb::BoolMetadata::staticTypeName() && b.get<std::uint8_t>("a metadata value") > 1)
                throw Unreadable{"it is damaged (a bool metadata value that is not 0 or 1)"};
            if (type == openvdb::BoolMetadata::staticTypeName()) continue;
        }
        b.skip(bytes, "a metadata value");
    }
}

}  // namespace

void initializeOpenVdb() {
    openvdb::initialize();
    if (openvdb::io::DelayedLoadMetadata::isRegisteredType()) openvdb::io::DelayedLoadMetadata::unregisterType();
}

void skipMetadata(std::istream& in, std::int64_t sizeBytes) {
    Bytes b(in, sizeBytes);
    metadata(b);
}

void checkDescriptorStrings(std::istream& in, std::int64_t sizeBytes) {
    Bytes b(in, sizeBytes);
    const std::int64_t start = b.at();
    b.string("a grid's name");
    b.string("a grid's type");
    b.string("a grid's instance parent");  // every format version checked here has instancing
    b.need(24, "a grid's offsets");
    in.seekg(start);
}

void checkFloatGridRecord(std::istream& in, std::int64_t sizeBytes, const openvdb::io::GridDescriptor& gd) {
    Bytes b(in, sizeBytes);
    const std::string name = gd.gridName();
    const auto compression = b.get<std::uint32_t>("a grid's compression flags");
    const std::int64_t metadataAt = b.at();
    metadata(b);
    const std::int64_t metadataEnd = b.at();
    // Whether values are halves is what the grid's metadata says once OpenVDB has read it
    // (GridBase::saveFloatAsHalf), not the descriptor's type suffix: read it as OpenVDB
    // will, now that its lengths are known to be sound.
    in.seekg(metadataAt);
    openvdb::MetaMap meta;
    meta.readMeta(in);
    if (b.at() != metadataEnd)
        throw Unreadable{"it is damaged (grid '" + printableName(name) + "': its metadata does not read as checked)"};
    const openvdb::Metadata::ConstPtr halfFlag = meta[openvdb::GridBase::META_SAVE_HALF_FLOAT];
    const bool half = halfFlag && halfFlag->asBool();
    // Only linear maps are volumes here; each reads a fixed number of doubles.
    const std::int64_t transformAt = b.at();
    const std::string type = b.string("a grid's transform");
    static const char* const kLinearMaps[] = {"AffineMap",         "UnitaryMap",
                                              "ScaleMap",          "UniformScaleMap",
                                              "TranslationMap",    "ScaleTranslateMap",
                                              "UniformScaleTranslateMap"};
    if (type == "NonlinearFrustumMap")
        throw NotAVolume{"has a non-linear (NonlinearFrustumMap) transform; only linear (affine) transforms are "
                         "supported"};
    if (std::none_of(std::begin(kLinearMaps), std::end(kLinearMaps), [&](const char* m) { return type == m; }))
        throw Unreadable{"it is damaged (grid '" + printableName(name) + "' has a transform of unknown type '" +
                         printableName(type) + "')"};
    in.seekg(transformAt);
    openvdb::math::Transform().read(in);
    if (gd.isInstance()) return;  // an instance's tree is its parent's
    TreeCheck(b, name, compression, half).run();
}

}  // namespace vpl::vdb
