// `vplpool reference` and `vplpool compare` run as a user would: the folder a
// reference leaves, and compare's exit codes (0 within the thresholds, 3 past
// one, 2 for bad input naming the file). The images come from the reference
// itself at 16x16, so every case is a few tenths of a second.
#include "process_util.h"

#include "io/formats/image_io.h"

#include <gtest/gtest.h>

#include <limits>

using namespace vpltest;

namespace {

// A 1-spp, one-bounce reference of the default config's first two frames
// (the relic room under its sweeping spot): noisy, so two seeds differ.
Ended reference(const fs::path& out, int seed, const std::string& size = "16x16", const std::string& extra = "") {
    return runVplpool(words("reference --resolution " + size + " --frames 2 --spp 1 --seed " +
                            std::to_string(seed) + " --out " + out.string() + " " + extra),
                      out.string() + ".log");
}

Ended compare(const std::string& args, const fs::path& log) { return runVplpool(words("compare " + args), log); }

}  // namespace

TEST(Reference, WritesTheRenderFolderLayoutWithRunReport) {
    const auto dir = freshTempDir("compare");
    const Ended r = reference(dir / "ref", 1);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const char* f : {"frame_0000.png", "frame_0000.exr", "frame_0001.png", "frame_0001.exr", "run.json"})
        EXPECT_TRUE(fs::exists(dir / "ref" / f)) << f;
    EXPECT_TRUE(isWholePng(dir / "ref" / "frame_0000.png"));
    EXPECT_EQ(runJsonValue(dir / "ref" / "run.json", "status"), "\"complete\"");
    EXPECT_EQ(runJsonValue(dir / "ref" / "run.json", "spp"), "1");
    EXPECT_EQ(runJsonValue(dir / "ref" / "run.json", "bounces"), "1");
    EXPECT_NE(runJsonValue(dir / "ref" / "run.json", "threads"), "");
    EXPECT_NE(runJsonValue(dir / "ref" / "run.json", "rays_per_second"), "");
    // Bad settings are bad input.
    EXPECT_EQ(reference(dir / "bad", 1, "16x16", "--spp 0").exitCode, 2);
    EXPECT_EQ(reference(dir / "bad", 1, "16x16", "--indirect-lights some").exitCode, 2);
    for (const char* bad : {"--bounce-range 0.1", "--bounce-range 0.2:0.1", "--bounce-range :x", "--indirect-clamp -1"}) {
        const auto r = reference(dir / "bad", 1, "16x16", bad);
        EXPECT_EQ(r.exitCode, 2) << bad;
        EXPECT_NE(r.output.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << r.output;
    }
    ASSERT_EQ(reference(dir / "near", 1, "16x16", "--bounce-range :0.05 --indirect-clamp 0.02").exitCode, 0);
    EXPECT_EQ(runJsonValue(dir / "near" / "run.json", "bounce_range"), "\":0.05\"");
    EXPECT_EQ(runJsonValue(dir / "near" / "run.json", "indirect_clamp"), "0.02");
}

TEST(Compare, ExitCodesFollowTheThresholds) {
    const auto dir = freshTempDir("compare");
    ASSERT_EQ(reference(dir / "a", 1).exitCode, 0);
    ASSERT_EQ(reference(dir / "b", 2).exitCode, 0);

    // A folder against itself: zero error, exit 0 even with zero thresholds; difference images per frame.
    const Ended same = compare((dir / "a").string() + " " + (dir / "a").string() +
                                   " --max-relmse 0 --max-de00 0 --diff " + (dir / "diffs").string(),
                               dir / "same.log");
    EXPECT_EQ(same.exitCode, 0) << same.output;
    EXPECT_NE(same.output.find("frame_0001"), std::string::npos) << same.output;
    EXPECT_NE(same.output.find("all (2 frames)"), std::string::npos) << same.output;
    EXPECT_TRUE(isWholePng(dir / "diffs" / "frame_0001_diff.png"));

    // Two seeds of a 1-spp render differ: past a tiny threshold (3), within a huge one.
    const std::string ab = (dir / "a").string() + " " + (dir / "b").string();
    const Ended tight = compare(ab + " --max-relmse 1e-9", dir / "tight.log");
    EXPECT_EQ(tight.exitCode, 3) << tight.output;
    EXPECT_NE(tight.output.find("FAIL frame_0000: relMSE"), std::string::npos) << tight.output;
    const Ended de = compare(ab + " --max-relmse 1e9 --max-de00 1e-6", dir / "de.log");
    EXPECT_EQ(de.exitCode, 3) << de.output;
    EXPECT_NE(de.output.find("mean dE00"), std::string::npos) << de.output;
    EXPECT_EQ(de.output.find("FAIL frame_0000: relMSE"), std::string::npos) << de.output;

    // Two single images, and a difference image.
    const Ended files = compare((dir / "a" / "frame_0000.exr").string() + " " + (dir / "b" / "frame_0000.exr").string() +
                                    " --max-relmse 1e9 --diff " + (dir / "d.png").string(),
                                dir / "files.log");
    EXPECT_EQ(files.exitCode, 0) << files.output;
    EXPECT_TRUE(isWholePng(dir / "d.png"));
}

TEST(Compare, MismatchedFoldersAreBadInputNamingTheFile) {
    const auto dir = freshTempDir("compare");
    ASSERT_EQ(reference(dir / "a", 1).exitCode, 0);
    ASSERT_EQ(reference(dir / "small", 1, "8x8").exitCode, 0);

    // Size mismatch.
    const Ended size = compare((dir / "a").string() + " " + (dir / "small").string(), dir / "size.log");
    EXPECT_EQ(size.exitCode, 2) << size.output;
    EXPECT_NE(size.output.find("16x16"), std::string::npos) << size.output;
    EXPECT_NE(size.output.find("frame_0000"), std::string::npos) << size.output;

    // A frame missing on one side: the frames both hold are compared and the other counted;
    // --strict refuses it, naming the missing file.
    fs::copy(dir / "a", dir / "c");
    fs::remove(dir / "c" / "frame_0001.exr");
    fs::remove(dir / "c" / "frame_0001.png");
    const std::string ac = (dir / "a").string() + " " + (dir / "c").string();
    const Ended partial = compare(ac + " --max-relmse 0", dir / "partial.log");
    EXPECT_EQ(partial.exitCode, 0) << partial.output;
    EXPECT_NE(partial.output.find("1 frame(s) only in " + (dir / "a").string() + " (frame_0001): not compared"),
              std::string::npos)
        << partial.output;
    const Ended missing = compare(ac + " --strict", dir / "missing.log");
    EXPECT_EQ(missing.exitCode, 2) << missing.output;
    EXPECT_NE(missing.output.find((dir / "c" / "frame_0001.exr").string()), std::string::npos) << missing.output;

    // Only EXRs on one side: radiance metrics only, and a CIEDE2000 threshold cannot be checked.
    fs::copy(dir / "a", dir / "exr_only");
    for (const char* f : {"frame_0000.png", "frame_0001.png"}) fs::remove(dir / "exr_only" / f);
    const std::string aExr = (dir / "a").string() + " " + (dir / "exr_only").string();
    const Ended exrOnly = compare(aExr + " --max-relmse 0", dir / "exr_only.log");
    EXPECT_EQ(exrOnly.exitCode, 0) << exrOnly.output;
    EXPECT_NE(exrOnly.output.find("no CIEDE2000"), std::string::npos) << exrOnly.output;
    const Ended needsPng = compare(aExr + " --max-de00 1", dir / "needs_png.log");
    EXPECT_EQ(needsPng.exitCode, 2) << needsPng.output;
    EXPECT_NE(needsPng.output.find("--max-de00"), std::string::npos) << needsPng.output;
}

// `reference --frames 4` then `compare` with the 36-frame render, as the README
// shows, exited 2: "contact_sheet.png: missing" (the render's contact sheet was
// taken for a frame) and "a frame in one folder only". A run folder's frames are
// the files its run.json's pattern names, and the frames both hold are compared.
TEST(Compare, TwoRunFoldersArePairedByTheirFrames) {
    const auto dir = freshTempDir("compare_runs");
    const Ended render = runVplpool(words("render --resolution 16x16 --frames 4 --mode direct --exr --out " +
                                          (dir / "render").string()),
                                    dir / "render.log");
    ASSERT_EQ(render.exitCode, 0) << render.output;
    ASSERT_TRUE(fs::exists(dir / "render" / "contact_sheet.png"));
    ASSERT_EQ(reference(dir / "ref", 1).exitCode, 0);  // frames 0 and 1
    const Ended r = compare((dir / "render").string() + " " + (dir / "ref").string() + " --max-relmse 1e9", dir / "c.log");
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("all (2 frames)"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("contact_sheet"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("2 frame(s) only in " + (dir / "render").string() + " (frame_0002 ... frame_0003)"),
              std::string::npos)
        << r.output;
    // No frame in common is bad input, as a run.json without its pattern is.
    ASSERT_EQ(runVplpool(words("reference --resolution 16x16 --frames 10-11 --spp 1 --out " + (dir / "late").string()),
                         dir / "late.log")
                  .exitCode,
              0);
    const Ended none = compare((dir / "render").string() + " " + (dir / "late").string(), dir / "none.log");
    EXPECT_EQ(none.exitCode, 2) << none.output;
    EXPECT_NE(none.output.find("no frame is in both folders"), std::string::npos) << none.output;
    writeText(dir / "ref" / "run.json", "{\"status\": \"complete\"}");
    const Ended broken = compare((dir / "render").string() + " " + (dir / "ref").string(), dir / "broken.log");
    EXPECT_EQ(broken.exitCode, 2) << broken.output;
    EXPECT_NE(broken.output.find("records no output pattern"), std::string::npos) << broken.output;
}

TEST(Compare, UnreadableOrMismatchedFilesAreBadInput) {
    const auto dir = freshTempDir("compare");
    ASSERT_EQ(reference(dir / "a", 1).exitCode, 0);
    const std::string exr = (dir / "a" / "frame_0000.exr").string(), png = (dir / "a" / "frame_0000.png").string();
    // Nonexistent path.
    const Ended none = compare((dir / "nope.exr").string() + " " + exr, dir / "none.log");
    EXPECT_EQ(none.exitCode, 2);
    EXPECT_NE(none.output.find("nope.exr"), std::string::npos) << none.output;
    // Radiance against display, a folder against a file.
    const Ended kinds = compare(exr + " " + png, dir / "kinds.log");
    EXPECT_EQ(kinds.exitCode, 2) << kinds.output;
    const Ended mixed = compare((dir / "a").string() + " " + png, dir / "mixed.log");
    EXPECT_EQ(mixed.exitCode, 2) << mixed.output;
    // A file that is not an image.
    writeText(dir / "text.exr", "not an image");
    const Ended garbage = compare((dir / "text.exr").string() + " " + exr, dir / "garbage.log");
    EXPECT_EQ(garbage.exitCode, 2) << garbage.output;
    EXPECT_NE(garbage.output.find("text.exr"), std::string::npos) << garbage.output;
}

// relMSE skips non-finite values, so an all-NaN or all-Inf image scored 0 and
// passed any threshold. Now a frame with a NaN or Inf pixel fails every
// threshold given, on either side, and the table and the summary count them.
TEST(Compare, NonFinitePixelsFailTheThresholds) {
    const auto dir = freshTempDir("compare");
    const int w = 4, h = 4;
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    auto exr = [&](const std::string& name, float value, int badPixels) {
        vpl::ImageRgbF img{w, h, std::vector<float>(std::size_t(w) * h * 3, 0.5f)};
        for (int p = 0; p < badPixels; ++p) img.rgb[std::size_t(p) * 3 + 1] = value;
        vpl::writeExr((dir / name).string(), img);
        return (dir / name).string();
    };
    const std::string good = exr("good.exr", 0.5f, 0), allNan = exr("nan.exr", nan, w * h),
                      someInf = exr("inf.exr", inf, 3);
    // The same image passes a zero threshold.
    EXPECT_EQ(compare(good + " " + good + " --max-relmse 0", dir / "same.log").exitCode, 0);

    const Ended n = compare(allNan + " " + good + " --max-relmse 0.01", dir / "nan.log");
    EXPECT_EQ(n.exitCode, 3) << n.output;
    EXPECT_NE(n.output.find("FAIL nan.exr: 16 non-finite pixel(s) (NaN or Inf) in the image"), std::string::npos)
        << n.output;
    EXPECT_NE(n.output.find("16/0"), std::string::npos) << n.output;  // the table's column
    EXPECT_NE(n.output.find("16 pixel(s) of " + allNan + " are NaN or Inf"), std::string::npos) << n.output;

    const Ended i = compare(someInf + " " + good + " --max-relmse 1e9", dir / "inf.log");
    EXPECT_EQ(i.exitCode, 3) << i.output;
    EXPECT_NE(i.output.find("3 non-finite pixel(s) (NaN or Inf) in the image"), std::string::npos) << i.output;

    // In the reference: reported and failed the same way.
    const Ended r = compare(good + " " + someInf + " --max-relmse 1e9", dir / "ref.log");
    EXPECT_EQ(r.exitCode, 3) << r.output;
    EXPECT_NE(r.output.find("3 non-finite pixel(s) (NaN or Inf) in the reference"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("0/3"), std::string::npos) << r.output;

    // Without a threshold nothing fails, but the count is still reported.
    const Ended plain = compare(allNan + " " + good, dir / "plain.log");
    EXPECT_EQ(plain.exitCode, 0) << plain.output;
    EXPECT_NE(plain.output.find("are NaN or Inf"), std::string::npos) << plain.output;
}
