// The GLB container: its header and chunks checked against the file's size, and rebuilt around new JSON.
#include "io/formats/gltf/internal.h"

namespace vpl::gltf {

namespace {

constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

void appendU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
}

}  // namespace

Container parseGlb(const std::vector<std::uint8_t>& b, const std::string& file) {
    Container c;
    c.file = file;
    c.binary = true;
    const std::uint64_t size = b.size();
    if (size < 12)
        fail(file, "", "truncated GLB: " + std::to_string(size) + " bytes, less than the 12-byte header");
    if (readU32(b.data()) != kGlbMagic) fail(file, "", "not a GLB file: bad magic (expected 'glTF')");
    std::uint32_t version = readU32(b.data() + 4);
    if (version != 2) fail(file, "", "GLB container version " + std::to_string(version) + " is not supported (only 2)");
    std::uint64_t length = readU32(b.data() + 8);
    if (length > size)
        fail(file, "", "truncated GLB: the header declares " + std::to_string(length) + " bytes but the file has " +
                           std::to_string(size));
    if (length < size)
        fail(file, "", "GLB length mismatch: the header declares " + std::to_string(length) +
                           " bytes but the file has " + std::to_string(size));
    if (length < 20) fail(file, "", "truncated GLB: no room for the JSON chunk header");
    std::uint64_t jsonLen = readU32(b.data() + 12);
    std::uint32_t jsonType = readU32(b.data() + 16);
    if (jsonType != kChunkJson) fail(file, "", "the first GLB chunk is not JSON");
    if (jsonLen == 0) fail(file, "", "the GLB JSON chunk is empty");
    if (jsonLen > length - 20)
        fail(file, "", "truncated GLB: the JSON chunk declares " + std::to_string(jsonLen) + " bytes but only " +
                           std::to_string(length - 20) + " follow");
    c.json = std::string_view(reinterpret_cast<const char*>(b.data() + 20), jsonLen);
    // The spec pads with spaces; some writers pad with NULs, which JSON parsers reject.
    while (!c.json.empty() && c.json.back() == '\0') {
        c.json.remove_suffix(1);
        c.jsonTrimmed = true;
    }
    std::uint64_t off = 20 + jsonLen;
    if (off < length) {
        if (length - off < 8)
            fail(file, "", "truncated GLB: partial chunk header at byte " + std::to_string(off));
        std::uint64_t binLen = readU32(b.data() + off);
        std::uint32_t binType = readU32(b.data() + off + 4);
        if (binType != kChunkBin) fail(file, "", "the second GLB chunk is not BIN");
        if (binLen > length - off - 8)
            fail(file, "", "truncated GLB: the BIN chunk declares " + std::to_string(binLen) + " bytes but only " +
                               std::to_string(length - off - 8) + " follow");
        if (binLen % 4 != 0)
            fail(file, "", "GLB BIN chunk length " + std::to_string(binLen) + " is not a multiple of 4");
        if (binLen == 0) fail(file, "", "the GLB BIN chunk is empty");
        c.bin = b.data() + off + 8;
        c.binSize = binLen;
        c.hasBin = true;
    }
    return c;
}

std::vector<std::uint8_t> buildGlb(const std::string& json, const Container& c) {
    std::string text = json;
    while (text.size() % 4) text += ' ';
    std::size_t binPadded = (c.binSize + 3) / 4 * 4;
    std::size_t total = 12 + 8 + text.size() + (c.hasBin ? 8 + binPadded : 0);
    std::vector<std::uint8_t> out;
    out.reserve(total);
    appendU32(out, kGlbMagic);
    appendU32(out, 2);
    appendU32(out, std::uint32_t(total));
    appendU32(out, std::uint32_t(text.size()));
    appendU32(out, kChunkJson);
    out.insert(out.end(), text.begin(), text.end());
    if (c.hasBin) {
        appendU32(out, std::uint32_t(binPadded));
        appendU32(out, kChunkBin);
        out.insert(out.end(), c.bin, c.bin + c.binSize);
        out.resize(total, 0);
    }
    return out;
}

}  // namespace vpl::gltf
