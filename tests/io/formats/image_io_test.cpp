// PNG and EXR files: exact round trips, atomic writes, clear failures.
#include "io/formats/image_io.h"
#include "io/sys/atomic_file.h"
#include "pipeline/error.h"
#include "test_util.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

using namespace vpl;

namespace {

ImageRgbF gradient(int w, int h) {
    ImageRgbF img{w, h, std::vector<float>(size_t(w) * h * 3)};
    for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = float(i) * 0.37f - 3.f;  // negatives and > 1 survive
    img.rgb[4] = 1e30f;
    return img;
}

}  // namespace

TEST(Exr, FloatRoundTripIsExact) {
    const auto dir = vpltest::freshTempDir("exr");
    const ImageRgbF img = gradient(7, 5);
    writeExr((dir / "a.exr").string(), img);
    const ImageRgbF back = readExr((dir / "a.exr").string());
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.rgb, img.rgb);
}

TEST(Exr, HeaderIsWhatOpenExrExpects) {
    const auto bytes = encodeExr(gradient(2, 2));
    ASSERT_GT(bytes.size(), 8u);
    EXPECT_EQ(bytes[0], 0x76);
    EXPECT_EQ(bytes[1], 0x2f);
    EXPECT_EQ(bytes[2], 0x31);
    EXPECT_EQ(bytes[3], 0x01);
    EXPECT_EQ(bytes[4], 2);  // version 2, scanline, no long names
    const std::string text(bytes.begin(), bytes.end());
    for (const char* attr : {"channels", "compression", "dataWindow", "displayWindow", "lineOrder",
                             "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth"})
        EXPECT_NE(text.find(attr), std::string::npos) << attr;
}

TEST(Exr, TruncatedFileIsAnInputError) {
    const auto dir = vpltest::freshTempDir("exr");
    auto bytes = encodeExr(gradient(4, 4));
    bytes.resize(bytes.size() - 10);
    const auto path = (dir / "t.exr").string();
    writeFileAtomic(path, bytes);
    EXPECT_THROW(readExr(path), InputError);
}

TEST(Png, RoundTripIsExact) {
    const auto dir = vpltest::freshTempDir("png");
    ImageRgba8 img{3, 2, {}};
    for (int i = 0; i < 24; ++i) img.rgba.push_back(std::uint8_t(i * 10));
    writePng((dir / "a.png").string(), img);
    const ImageRgba8 back = readPng((dir / "a.png").string());
    EXPECT_EQ(back.width, 3);
    EXPECT_EQ(back.height, 2);
    EXPECT_EQ(back.rgba, img.rgba);
}

// A PNG header claiming more pixels than readPng decodes: refused from the
// header, before stb_image allocates (past its own limit, 18918x18918 RGB,
// stb says only "unknown image type").
TEST(Png, TooLargeIsRefusedFromItsHeader) {
    const auto dir = vpltest::freshTempDir("png");
    std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    for (std::uint32_t v : {20000u, 20000u})
        for (int i = 3; i >= 0; --i) b.push_back(std::uint8_t(v >> (8 * i)));
    b.insert(b.end(), {8, 2, 0, 0, 0, 0, 0, 0, 0});  // 8-bit RGB, CRC not checked
    const std::string path = (dir / "vast.png").string();
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    try {
        readPng(path);
        ADD_FAILURE() << "read a 20000x20000 PNG";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, path);
        EXPECT_NE(std::string(e.what()).find("the PNG is 20000x20000: more than 1073741824 bytes (1 GiB) of RGBA pixels"),
                  std::string::npos)
            << e.what();
    }
    // Not a PNG at all.
    std::ofstream(path, std::ios::binary) << "GIF89a";
    try {
        readPng(path);
        ADD_FAILURE() << "read a GIF";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not a PNG file"), std::string::npos) << e.what();
    }
}

// readPng decodes through the loader's stb_image (PNG and JPEG decoders only,
// io/formats/image_decode.h), so it gets the loader's checks too. A header claiming
// 16000x16000 RGBA (under readPng's 1 GiB limit) over 33 bytes: refused from
// its size, where libstb, which readPng used before, allocated for it and said
// only what stb's PNG reader stumbled on.
TEST(Png, TooShortForItsDeclaredSizeIsRefused) {
    const auto dir = vpltest::freshTempDir("png");
    std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    for (std::uint32_t v : {16000u, 16000u})
        for (int i = 3; i >= 0; --i) b.push_back(std::uint8_t(v >> (8 * i)));
    b.insert(b.end(), {8, 6, 0, 0, 0, 0, 0, 0, 0});  // 8-bit RGBA, CRC not checked
    const std::string path = (dir / "short.png").string();
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    try {
        readPng(path);
        ADD_FAILURE() << "read a 33-byte 16000x16000 PNG";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, path);
        EXPECT_NE(std::string(e.what()).find("the PNG declares 16000x16000 pixels, more than its 33 bytes can hold"),
                  std::string::npos)
            << e.what();
    }
}

// Formats the full stb_image would decode, under a .png name: a 2x1 24-bit
// BMP (file header, BITMAPINFOHEADER, one row padded to 8 bytes) and a 1x1
// GIF, both written here by hand. Refused, naming the file.
TEST(Png, OtherFormatsNamedPngAreRefused) {
    const auto dir = vpltest::freshTempDir("png");
    auto putU32 = [](std::vector<std::uint8_t>& out, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
    };
    std::vector<std::uint8_t> bmp = {'B', 'M'};
    for (std::uint32_t v : {62u, 0u, 54u, 40u, 2u, 1u}) putU32(bmp, v);
    bmp.insert(bmp.end(), {1, 0, 24, 0});  // planes, bits per pixel
    for (std::uint32_t v : {0u, 8u, 0u, 0u, 0u, 0u}) putU32(bmp, v);
    bmp.insert(bmp.end(), {0, 0, 255, 255, 0, 0, 0, 0});  // red, blue, padding
    const std::vector<std::uint8_t> gif = {'G', 'I', 'F', '8', '9', 'a', 1, 0, 1, 0, 0x80, 0, 0,  // 2-colour table
                                           255, 0, 0, 0, 0, 0,
                                           ',', 0, 0, 0, 0, 1, 0, 1, 0, 0,  // image descriptor
                                           2, 2, 0x44, 0x01, 0,             // LZW data
                                           ';'};
    for (const auto& [name, bytes] : {std::pair{"bmp.png", bmp}, std::pair{"gif.png", gif}}) {
        const std::string path = (dir / name).string();
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        try {
            readPng(path);
            ADD_FAILURE() << "read " << name;
        } catch (const InputError& e) {
            EXPECT_EQ(e.where().file, path);
            EXPECT_NE(std::string(e.what()).find("not a PNG file"), std::string::npos) << e.what();
        }
    }
}

TEST(AtomicFile, LeavesNoTemporaryBehind) {
    const auto dir = vpltest::freshTempDir("atomic");
    writeFileAtomic((dir / "x.txt").string(), std::string_view("hello"));
    writeFileAtomic((dir / "x.txt").string(), std::string_view("again"));
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(e.path().filename(), "x.txt");
    }
    EXPECT_EQ(files, 1);
    std::ifstream in(dir / "x.txt");
    std::string s;
    in >> s;
    EXPECT_EQ(s, "again");
}

TEST(AtomicFile, UnwritableFolderIsReportedWithThePath) {
    if (::geteuid() == 0) {
        // root ignores permission bits; a path under a regular file fails for everyone.
        const auto dir = vpltest::freshTempDir("atomic");
        writeFileAtomic((dir / "file").string(), std::string_view("x"));
        try {
            writeFileAtomic((dir / "file" / "y.png").string(), std::string_view("x"));
            FAIL() << "wrote under a regular file";
        } catch (const RuntimeFailure& e) {
            EXPECT_NE(std::string(e.what()).find("file/y.png"), std::string::npos) << e.what();
        }
        EXPECT_THROW(ensureWritableFolder((dir / "file").string()), RuntimeFailure);
        return;
    }
    const auto dir = vpltest::freshTempDir("atomic");
    ::chmod(dir.c_str(), 0555);
    EXPECT_THROW(writeFileAtomic((dir / "y.png").string(), std::string_view("x")), RuntimeFailure);
    EXPECT_THROW(ensureWritableFolder(dir.string()), RuntimeFailure);
    ::chmod(dir.c_str(), 0755);
}

namespace {

// `bytes` followed by zeros up to `size` bytes: a sparse file, `size` long on no disk.
void writeSparse(const std::string& path, const std::vector<std::uint8_t>& bytes, off_t size) {
    writeFileAtomic(path, bytes);
    ASSERT_EQ(::truncate(path.c_str(), size), 0);
}

// The message of the InputError `read` throws, "" when it reads.
template <class F>
std::string refusal(F read) {
    try {
        read();
    } catch (const InputError& e) {
        return e.message();
    }
    return "";
}

}  // namespace

// A 3 GB file named as a golden was read whole (4.4 GB of memory, 40 s) before
// "not a PNG": its header and size say what it is first.
TEST(Png, AHugeFileIsRefusedFromItsHeaderAndSizeBeforeItIsRead) {
    const auto dir = vpltest::freshTempDir("png");
    const std::string junk = (dir / "junk.png").string(), big = (dir / "big.png").string();
    writeSparse(junk, {0, 1, 2, 3}, off_t(3) << 30);
    EXPECT_EQ(refusal([&] { readPng(junk); }), "not a PNG file");
    // A real 8x8 PNG's header, then 3 GiB: more than a PNG of 8x8 pixels can hold.
    writeSparse(big, encodePng(ImageRgba8{8, 8, std::vector<std::uint8_t>(8 * 8 * 4, 200)}), off_t(3) << 30);
    EXPECT_NE(refusal([&] { readPng(big); }).find("the file is 3.0 GiB, more than a 8x8 PNG can hold"), std::string::npos)
        << refusal([&] { readPng(big); });
    const std::string exr = (dir / "big.exr").string();
    writeSparse(exr, encodeExr(gradient(4, 4)), off_t(3) << 30);
    EXPECT_NE(refusal([&] { readExr(exr); }).find("more than an uncompressed 4x4 EXR can hold"), std::string::npos)
        << refusal([&] { readExr(exr); });
}

TEST(Png, AFifoNamedAsAnImageIsRefusedWithoutWaiting) {
    const auto dir = vpltest::freshTempDir("png");
    const std::string fifo = (dir / "frame_0000.png").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_EQ(refusal([&] { readPng(fifo); }), "cannot read image file: it is a FIFO, not a regular file");
    EXPECT_EQ(refusal([&] { readExr(fifo); }), "cannot read image file: it is a FIFO, not a regular file");
}
