#include "io/formats/image_io.h"

#include "io/formats/file_sniff.h"
#include "io/formats/image_decode.h"
#include "io/sys/atomic_file.h"
#include "io/sys/regular_file.h"
#include "pipeline/error.h"

#include <zlib.h>

#include <cstdlib>

// PNG frames are deflated by zlib at level 1, not by stb_image_write's own
// compressor: a 256 x 256 frame of the default render took stb 9.4 ms (61 KB)
// and takes zlib 3.8 ms (57 KB); level 3 gives 48 KB in 5.9 ms, level 6 37 KB
// in 12.9 ms (one frame encoded 20 times each, docs/benchmarks.md "Writing
// frames"). The pixels are the same: PNG is lossless. Returns memory
// stb_image_write frees with free(), or null when zlib fails.
static unsigned char* vplpoolDeflate(unsigned char* data, int length, int* outLength, int /*stb's quality*/) {
    uLongf size = compressBound(uLong(length));
    auto* out = static_cast<unsigned char*>(std::malloc(size));
    if (!out) return nullptr;
    if (compress2(out, &size, data, uLong(length), 1) != Z_OK) {
        std::free(out);
        return nullptr;
    }
    *outLength = int(size);
    return out;
}
#define STBIW_ZLIB_COMPRESS vplpoolDeflate
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include <stb/stb_image_write.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace vpl {

namespace {

// readPng's limit: 16384x16384 RGBA8.
constexpr std::uint64_t kMaxPngRgbaBytes = std::uint64_t(1) << 30;

void append(std::vector<std::uint8_t>& out, const void* p, size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    out.insert(out.end(), b, b + n);
}
template <class T>
void appendLe(std::vector<std::uint8_t>& out, T v) {
    append(out, &v, sizeof v);  // x86-64 and aarch64 are little-endian, as EXR is
}
void appendAttr(std::vector<std::uint8_t>& out, const char* name, const char* type, const std::vector<std::uint8_t>& value) {
    append(out, name, std::strlen(name) + 1);
    append(out, type, std::strlen(type) + 1);
    appendLe<std::int32_t>(out, std::int32_t(value.size()));
    append(out, value.data(), value.size());
}

float halfToFloat(std::uint16_t h) {
    const int sign = h >> 15, exp = (h >> 10) & 31, mant = h & 1023;
    float v;
    if (exp == 0) v = std::ldexp(float(mant), -24);
    else if (exp == 31) v = mant ? NAN : INFINITY;
    else v = std::ldexp(float(mant | 1024), exp - 25);
    return sign ? -v : v;
}

// A buffer of the wrong size is a caller's bug; refusing it keeps the encoders from reading past its end.
void checkPixels(const char* what, size_t have, int width, int height, int channels) {
    const size_t want = size_t(width) * size_t(height) * size_t(channels);
    if (width < 1 || height < 1 || have != want)
        throw std::invalid_argument(std::string(what) + ": " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                                    std::to_string(channels) + " image needs " + std::to_string(want) + " values, got " +
                                    std::to_string(have));
}

// The head of an image file, sniffed before the file is read whole.
RegularFileRead imageHead(const std::string& path, std::size_t headBytes) {
    RegularFileRead head = readRegularFileHead(path, headBytes);
    if (head.problem == RegularFileRead::Problem::Missing) throw InputError(SourceLoc{path}, "cannot open image file: it does not exist");
    if (!head.ok()) throw InputError(SourceLoc{path}, "cannot read image file: it " + head.why);
    return head;
}

// The whole file, at most `maxBytes` (what its header says it can hold).
std::vector<std::uint8_t> imageBytes(const std::string& path, std::uint64_t maxBytes, const std::string& kind) {
    std::vector<std::uint8_t> bytes;
    const RegularFileRead r = readRegularFile(path, maxBytes, &bytes);
    if (r.problem == RegularFileRead::Problem::TooLarge)
        throw InputError(SourceLoc{path}, "the file is " + describeBytes(r.sizeBytes) + ", more than " + kind +
                                              " can hold (" + describeBytes(maxBytes) + ")");
    if (!r.ok()) throw InputError(SourceLoc{path}, "cannot read image file: it " + r.why);
    return bytes;
}

}  // namespace

std::vector<std::uint8_t> encodePng(const ImageRgba8& image) {
    checkPixels("encodePng", image.rgba.size(), image.width, image.height, 4);
    std::vector<std::uint8_t> out;
    auto sink = [](void* ctx, void* data, int size) {
        auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
        v->insert(v->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
    };
    if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 4, image.rgba.data(), image.width * 4))
        throw RuntimeFailure("PNG encoding failed");
    return out;
}

std::vector<std::uint8_t> encodeExr(const ImageRgbF& image) {
    checkPixels("encodeExr", image.rgb.size(), image.width, image.height, 3);
    const bool withAlpha = !image.alpha.empty();
    if (withAlpha) checkPixels("encodeExr", image.alpha.size(), image.width, image.height, 1);
    const int w = image.width, h = image.height;
    std::vector<std::uint8_t> out;
    const std::uint8_t magic[4] = {0x76, 0x2f, 0x31, 0x01};
    append(out, magic, 4);
    appendLe<std::uint32_t>(out, 2);  // version 2, single-part scanline

    std::vector<std::uint8_t> chlist;
    for (const char* ch : {"A", "B", "G", "R"}) {  // channels in alphabetical order
        if (ch[0] == 'A' && !withAlpha) continue;
        append(chlist, ch, 2);
        appendLe<std::int32_t>(chlist, 2);  // FLOAT
        appendLe<std::uint32_t>(chlist, 0);  // pLinear + reserved
        appendLe<std::int32_t>(chlist, 1);
        appendLe<std::int32_t>(chlist, 1);
    }
    chlist.push_back(0);
    appendAttr(out, "channels", "chlist", chlist);
    appendAttr(out, "compression", "compression", {0});
    std::vector<std::uint8_t> box;
    for (std::int32_t v : {0, 0, w - 1, h - 1}) appendLe(box, v);
    appendAttr(out, "dataWindow", "box2i", box);
    appendAttr(out, "displayWindow", "box2i", box);
    appendAttr(out, "lineOrder", "lineOrder", {0});
    std::vector<std::uint8_t> one;
    appendLe(one, 1.0f);
    appendAttr(out, "pixelAspectRatio", "float", one);
    std::vector<std::uint8_t> center;
    appendLe(center, 0.0f);
    appendLe(center, 0.0f);
    appendAttr(out, "screenWindowCenter", "v2f", center);
    appendAttr(out, "screenWindowWidth", "float", one);
    out.push_back(0);

    const size_t lineBytes = size_t(w) * (withAlpha ? 4 : 3) * 4;
    std::uint64_t offset = out.size() + size_t(h) * 8;
    for (int y = 0; y < h; ++y) {
        appendLe<std::uint64_t>(out, offset);
        offset += 8 + lineBytes;
    }
    for (int y = 0; y < h; ++y) {
        appendLe<std::int32_t>(out, y);
        appendLe<std::int32_t>(out, std::int32_t(lineBytes));
        if (withAlpha)
            for (int x = 0; x < w; ++x) appendLe<float>(out, image.alpha[size_t(y) * w + x]);
        for (int c : {2, 1, 0})
            for (int x = 0; x < w; ++x) appendLe<float>(out, image.rgb[(size_t(y) * w + x) * 3 + c]);
    }
    return out;
}

void writePng(const std::string& path, const ImageRgba8& image) { writeFileAtomic(path, encodePng(image)); }
void writeExr(const std::string& path, const ImageRgbF& image) { writeFileAtomic(path, encodeExr(image)); }

ImageRgba8 readPng(const std::string& path) {
    // Sized from the header before the file is read or decoded: stb_image allocates first,
    // and calls what is past its own limits an "unknown image type".
    const RegularFileRead head = imageHead(path, 64);
    const auto header = readImageHeader(reinterpret_cast<const std::uint8_t*>(head.bytes.data()), head.bytes.size());
    if (!header || std::string(header->kind) != "PNG") throw InputError(SourceLoc{path}, "not a PNG file");
    if (std::uint64_t(header->width) * header->height * 4 > kMaxPngRgbaBytes)
        throw InputError(SourceLoc{path}, "the PNG is " + std::to_string(header->width) + "x" +
                                              std::to_string(header->height) + ": more than " +
                                              std::to_string(kMaxPngRgbaBytes) + " bytes (1 GiB) of RGBA pixels");
    // Its rows (a filter byte and at most 8 bytes a pixel), deflate's stored blocks and
    // chunk framing (under 1/64 of that), and room for metadata chunks.
    const std::uint64_t rows = std::uint64_t(header->height) * (1 + std::uint64_t(header->width) * 8);
    const std::uint64_t maxBytes = rows + rows / 64 + (std::uint64_t(64) << 20);
    const auto bytes = imageBytes(path, maxBytes,
                                  "a " + std::to_string(header->width) + "x" + std::to_string(header->height) + " PNG");
    ImageRgba8 img;
    const std::string error = decodeImageRgba8(bytes.data(), bytes.size(), *header, img);
    if (!error.empty()) throw InputError(SourceLoc{path}, "not a readable PNG: " + error);
    return img;
}

namespace {

struct ExrChannel {
    std::string name;
    int type;  // 1 HALF, 2 FLOAT
};

// What readExr needs of an EXR header, parsed from the file's first bytes.
struct ExrLayout {
    std::vector<ExrChannel> channels;
    int compression = -1;
    std::int32_t box[4] = {0, 0, -1, -1};
    std::size_t headerEnd = 0;  // where the scanline offset table starts
};

ExrLayout parseExrHeader(const std::vector<std::uint8_t>& bytes, bool whole, const std::string& path) {
    ExrLayout out;
    size_t pos = 0;
    auto need = [&](size_t n) {
        if (pos + n > bytes.size())
            throw InputError(SourceLoc{path}, whole ? "truncated EXR file"
                                                    : "its EXR header is longer than this reader reads (64 KiB)");
    };
    auto readI32 = [&]() { need(4); std::int32_t v; std::memcpy(&v, &bytes[pos], 4); pos += 4; return v; };
    auto readStr = [&]() {
        std::string s;
        while (true) { need(1); char c = char(bytes[pos++]); if (!c) break; s += c; if (s.size() > 255) throw InputError(SourceLoc{path}, "bad EXR header"); }
        return s;
    };
    need(8);
    if (bytes[0] != 0x76 || bytes[1] != 0x2f || bytes[2] != 0x31 || bytes[3] != 0x01)
        throw InputError(SourceLoc{path}, "not an OpenEXR file (bad magic number)");
    pos = 4;
    if ((readI32() & 0xff) != 2) throw InputError(SourceLoc{path}, "unsupported EXR version");
    while (true) {
        std::string name = readStr();
        if (name.empty()) break;
        std::string type = readStr();
        const std::int32_t size = readI32();
        if (size < 0) throw InputError(SourceLoc{path}, "bad EXR attribute size");
        need(size_t(size));
        const size_t end = pos + size_t(size);
        if (name == "channels") {
            while (pos < end && bytes[pos] != 0) {
                ExrChannel c{readStr(), readI32()};
                pos += 12;
                out.channels.push_back(c);
            }
        } else if (name == "compression") {
            out.compression = bytes[pos];
        } else if (name == "dataWindow") {
            for (auto& b : out.box) b = readI32();
        }
        pos = end;
    }
    out.headerEnd = pos;
    return out;
}

}  // namespace

ImageRgbF readExr(const std::string& path) {
    // The header first, from the file's head: it says how large the file can be before it is read whole.
    constexpr std::size_t kHeadBytes = 64 * 1024;
    const RegularFileRead head = imageHead(path, kHeadBytes);
    const std::vector<std::uint8_t> headBytes(head.bytes.begin(), head.bytes.end());
    const ExrLayout layout = parseExrHeader(headBytes, head.sizeBytes <= kHeadBytes, path);
    const std::vector<ExrChannel>& channels = layout.channels;
    const int compression = layout.compression;
    const std::int32_t* box = layout.box;
    if (compression != 0) throw InputError(SourceLoc{path}, "only uncompressed EXR files are read here");
    const int w = box[2] - box[0] + 1, h = box[3] - box[1] + 1;
    if (w <= 0 || h <= 0 || w > 65536 || h > 65536) throw InputError(SourceLoc{path}, "bad EXR data window");
    size_t lineBytes = 0;
    for (const auto& c : channels) lineBytes += size_t(w) * (c.type == 1 ? 2 : 4);
    // The offset table and each line's y and size before its pixels, and a little slack.
    const std::uint64_t maxBytes = layout.headerEnd + std::uint64_t(h) * (16 + lineBytes) + 65536;
    const std::vector<std::uint8_t> bytes =
        imageBytes(path, maxBytes, "an uncompressed " + std::to_string(w) + "x" + std::to_string(h) + " EXR");
    size_t pos = layout.headerEnd;
    auto need = [&](size_t n) {
        if (pos + n > bytes.size()) throw InputError(SourceLoc{path}, "truncated EXR file");
    };
    auto readI32 = [&]() { need(4); std::int32_t v; std::memcpy(&v, &bytes[pos], 4); pos += 4; return v; };
    ImageRgbF img{w, h, std::vector<float>(size_t(w) * h * 3, 0.f), {}};
    for (const auto& c : channels)
        if (c.name == "A") img.alpha.assign(size_t(w) * h, 0.f);
    pos += size_t(h) * 8;  // offset table: lines are stored in order
    for (int y = 0; y < h; ++y) {
        const int ly = readI32() - box[1];
        const std::int32_t size = readI32();
        if (ly < 0 || ly >= h || size_t(size) != lineBytes) throw InputError(SourceLoc{path}, "bad EXR scanline");
        need(lineBytes);
        for (const auto& c : channels) {
            const int target = c.name == "R" ? 0 : c.name == "G" ? 1 : c.name == "B" ? 2 : -1;
            for (int x = 0; x < w; ++x) {
                float v;
                if (c.type == 1) {
                    std::uint16_t hv;
                    std::memcpy(&hv, &bytes[pos], 2);
                    v = halfToFloat(hv);
                    pos += 2;
                } else {
                    std::memcpy(&v, &bytes[pos], 4);
                    pos += 4;
                }
                if (target >= 0) img.rgb[(size_t(ly) * w + x) * 3 + target] = v;
                else if (c.name == "A") img.alpha[size_t(ly) * w + x] = v;
            }
        }
    }
    return img;
}

}  // namespace vpl
