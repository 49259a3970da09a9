#pragma once
// The parts of a .vdb file that OpenVDB 10 reads without checking them,
// checked before it reads them (io/formats/vdb_loader.cpp). OpenVDB 10 trusts every
// length and count in a file: a string's length is allocated and filled before
// it is read (4 GiB from 4 bytes of garbage), a compressed chunk's length is
// allocated as it says, and a chunk stored uncompressed is read into the
// node's buffer at the length the file gives, past the buffer's end (fixed in
// OpenVDB 11: "potential crash reading corrupt .vdb files with invalid blosc
// or zip chunks"). Each check here walks the bytes as OpenVDB's reader will,
// from a stream that throws at a short read, and refuses what would be
// misread: a length past the end of the file, a chunk whose size differs from
// what the node's masks give, a Blosc header that does not match its chunk, a
// root table entry off its grid or twice at one place.
//
// What is walked: the file's metadata (skipped: OpenVDB never reads it here),
// a grid descriptor's strings, and the whole record of a float grid
// (Tree_float_5_4_3, values stored as float or half): its metadata, its
// transform, its tree's topology and leaf buffers, in OpenVDB's order. Format
// versions 222 to 224 (node mask compression onwards) only.
#include <openvdb/io/GridDescriptor.h>

#include <cstdint>
#include <istream>
#include <string>

namespace vpl::vdb {

// Why the file cannot be read, in the reader's words (OpenVDB's exception
// texts can quote bytes of the file).
struct Unreadable {
    std::string why;
};

// A readable grid that is no volume (its transform is not linear): refused at
// the config's grid.
struct NotAVolume {
    std::string why;
};

// The oldest format version the checks know (OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION).
inline constexpr std::uint32_t kOldestCheckedFileVersion = 222;

// openvdb::initialize(), then the delayed-load index's reader taken out of
// OpenVDB's metadata registry: its parser (io::DelayedLoadMetadata) trusts the
// counts in the file (it reads a Blosc header past a short chunk and reserves
// what that header says), and the index serves only OpenVDB's lazy loading,
// which this reader does not use. Unregistered, OpenVDB steps over it as raw
// bytes, as skipMetadata does. Once per process, before any check.
void initializeOpenVdb();

// Each takes `in` at the part's start, with exceptions(failbit | badbit) set,
// OpenVDB's stream metadata (format version) on it and sizeBytes the file's
// size; each leaves it at the part's end or throws Unreadable (NotAVolume).

// Steps over a metadata table (io's MetaMap format) without OpenVDB.
void skipMetadata(std::istream& in, std::int64_t sizeBytes);

// Checks the strings of the grid descriptor at `in` and leaves it where it was.
void checkDescriptorStrings(std::istream& in, std::int64_t sizeBytes);

// Walks the record (compression flags, metadata, transform and, unless an
// instance, tree) of a float grid described by gd.
void checkFloatGridRecord(std::istream& in, std::int64_t sizeBytes, const openvdb::io::GridDescriptor& gd);

}  // namespace vpl::vdb
