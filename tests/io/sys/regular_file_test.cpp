// Reading only regular files (io/sys/regular_file.h): a FIFO with no writer, a
// device, a folder are refused at once, on the opened descriptor (the probe
// of issue 24 hung for 600 s on `--ocio fifo.yaml`, and on a FIFO in place of
// run.json, stats.jsonl or tasks.json); a file over the caller's bound is
// refused from its size, before anything is read (a sparse 3 GiB file costs
// no disk).
#include "io/sys/regular_file.h"
#include "pipeline/error.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <fstream>

namespace vpl {
namespace {

namespace fs = std::filesystem;

TEST(RegularFile, AFifoWithoutAWriterIsRefusedAtOnce) {
    const fs::path dir = vpltest::freshTempDir("regular");
    const std::string fifo = (dir / "run.json").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const auto t0 = std::chrono::steady_clock::now();
    const RegularFileRead r = readRegularFile(fifo, 1 << 20);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    EXPECT_EQ(r.problem, RegularFileRead::Problem::NotRegular);
    EXPECT_EQ(r.why, "is a FIFO, not a regular file");
    EXPECT_EQ(readRegularFileHead(fifo, 64).problem, RegularFileRead::Problem::NotRegular);
    ASSERT_TRUE(regularFileProblem(fifo, 1 << 20));
    try {
        readRegularFileOrThrow(fifo, 1 << 20, "the farm job");
        ADD_FAILURE() << "a FIFO was read";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, fifo);
        EXPECT_EQ(e.message(), "the farm job is a FIFO, not a regular file");
    }
}

TEST(RegularFile, DevicesFoldersAndMissingFilesSayWhatTheyAre) {
    const fs::path dir = vpltest::freshTempDir("regular");
    if (fs::exists("/dev/zero")) {
        const RegularFileRead zero = readRegularFile("/dev/zero", 1 << 20);
        EXPECT_EQ(zero.problem, RegularFileRead::Problem::NotRegular);
        EXPECT_EQ(zero.why, "is a character device, not a regular file");
    }
    EXPECT_EQ(readRegularFile(dir.string(), 1 << 20).why, "is a folder, not a regular file");
    const RegularFileRead missing = readRegularFile((dir / "absent").string(), 1 << 20);
    EXPECT_EQ(missing.problem, RegularFileRead::Problem::Missing);
    EXPECT_FALSE(regularFileProblem((dir / "absent").string(), 1) == std::nullopt);
}

TEST(RegularFile, AFileOverItsBoundIsRefusedFromItsSizeAndOneWithinIsReadWhole) {
    const fs::path dir = vpltest::freshTempDir("regular");
    const std::string big = (dir / "stats.jsonl").string();
    {
        const int fd = ::open(big.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ASSERT_GE(fd, 0);
        ASSERT_EQ(::ftruncate(fd, off_t(3) << 30), 0);  // sparse: 3 GiB of size, no disk
        ::close(fd);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const RegularFileRead r = readRegularFile(big, 1 << 20);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    EXPECT_EQ(r.problem, RegularFileRead::Problem::TooLarge);
    EXPECT_EQ(r.sizeBytes, std::uint64_t(3) << 30);
    EXPECT_EQ(r.why, "is 3.0 GiB, more than the 1.0 MiB such a file may hold");
    EXPECT_TRUE(r.bytes.empty());
    // Its head is read alone, and says how large the whole is.
    const RegularFileRead head = readRegularFileHead(big, 8);
    ASSERT_TRUE(head.ok()) << head.why;
    EXPECT_EQ(head.bytes, std::string(8, '\0'));
    EXPECT_EQ(head.sizeBytes, std::uint64_t(3) << 30);

    const std::string small = (dir / "run.json").string();
    std::ofstream(small) << "{\"status\": \"complete\"}\n";
    const RegularFileRead ok = readRegularFile(small, 23);
    ASSERT_TRUE(ok.ok()) << ok.why;
    EXPECT_EQ(ok.bytes, "{\"status\": \"complete\"}\n");
    EXPECT_EQ(readRegularFile(small, 22).problem, RegularFileRead::Problem::TooLarge);
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(readRegularFile(small, 100, &bytes).ok());
    EXPECT_EQ(std::string(bytes.begin(), bytes.end()), ok.bytes);
}

}  // namespace
}  // namespace vpl
