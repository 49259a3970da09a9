#pragma once
// Small helpers shared by the test executables.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace vpltest {

// How many times `what` occurs in `text`, not overlapping.
inline int occurrences(const std::string& text, const std::string& what) {
    int n = 0;
    for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
    return n;
}

// $NAME when set, else the value CMake configured.
inline std::string setting(const char* name, const char* configured) {
    const char* env = std::getenv(name);
    return env && *env ? env : configured;
}

// The shared third-party scenes folder ($VPLPOOL_SCENES), or "" when absent.
inline std::string scenesDir() {
    std::string dir = setting("VPLPOOL_SCENES", VPLPOOL_TEST_SCENES);
    return std::filesystem::is_directory(dir) ? dir : std::string();
}

// The vplpool binary under test ($VPLPOOL_BIN).
inline std::string binaryPath() { return setting("VPLPOOL_BIN", VPLPOOL_TEST_BIN); }

// The repository's root.
inline std::string sourceDir() { return setting("VPLPOOL_SOURCE", VPLPOOL_TEST_SOURCE); }

// A fresh empty folder, unique per test, under this build's test_tmp/ (so two
// build folders running the same test at once do not share it).
inline std::filesystem::path freshTempDir(const std::string& tag) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = tag + "_" + (info ? std::string(info->test_suite_name()) + "_" + info->name() : "x");
    auto dir = std::filesystem::path(VPLPOOL_TEST_TMP) / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace vpltest

// Skips the current test with a clear message when the shared scenes are absent.
#define VPL_REQUIRE_SCENES(var)                                                        \
    std::string var = vpltest::scenesDir();                                            \
    if (var.empty()) GTEST_SKIP() << "shared scenes not found: set VPLPOOL_SCENES to " \
                                     "the folder of third-party test scenes (../shared/scenes)"
