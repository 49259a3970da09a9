// --video: the finished sequence as an H.264 MP4, read back with ffprobe
// (codec, frame count, size); refused before anything renders where ffmpeg is
// missing or there are no PNGs to encode. The encoding test skips, saying so,
// without ffmpeg (./vplpool test installs it).
#include "process_util.h"

#include "io/sys/host_info.h"

#include <cstdio>

using namespace vpltest;

namespace {

// Runs a shell command; stdout and stderr together.
Result shell(const std::string& cmd) {
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return {-1, "popen failed"};
    std::string out;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    const int status = ::pclose(p);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string probe(const fs::path& mp4) {
    return shell("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                 "stream=codec_name,pix_fmt,width,height,nb_read_frames -of csv=p=0 '" + mp4.string() + "'")
        .output;
}

}  // namespace

// An odd size (a yuv420p video needs even ones: padded) and a frame selection
// with gaps: the video holds exactly the frames written, in order.
TEST(Video, EncodesTheSequenceAsH264) {
    if (vpl::findOnPath("ffmpeg").empty() || vpl::findOnPath("ffprobe").empty())
        GTEST_SKIP() << "ffmpeg is not installed (Debian: apt-get install ffmpeg, in ./vplpool's full tier): "
                        "--video is refused without it, and its encoding is not tested here";
    const auto dir = freshTempDir("video");
    const Ended r = runVplpool(words("render --frames 0-12:2 --resolution 65x47 --vpls 64 --mode pooled --video --out " +
                                     (dir / "out").string()),
                               dir / "render.log");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("video.mp4 (7 frames at 24 fps, H.264"), std::string::npos) << r.output;
    const fs::path mp4 = dir / "out" / "video.mp4";
    ASSERT_TRUE(fs::exists(mp4));
    EXPECT_EQ(probe(mp4), "h264,66,48,yuv420p,7\n");
    EXPECT_TRUE(filesContaining(dir / "out", ".tmp").empty());
    EXPECT_EQ(runJsonValue(dir / "out" / "run.json", "video"), "\"video.mp4\"");

    // A sequence finished without --video gets its video from --resume --video, with nothing rendered.
    fs::remove(mp4);
    const Ended again = runVplpool(words("render --frames 0-12:2 --resolution 65x47 --vpls 64 --mode pooled --video "
                                         "--resume --out " + (dir / "out").string()),
                                   dir / "again.log");
    ASSERT_EQ(again.exitCode, 0) << again.output;
    EXPECT_NE(again.output.find("already complete"), std::string::npos) << again.output;
    EXPECT_EQ(probe(mp4), "h264,66,48,yuv420p,7\n");
}

// Fail fast: without ffmpeg, or with nothing to encode, nothing renders at all.
TEST(Video, IsRefusedBeforeRenderingWhenItCannotBeMade) {
    const auto dir = freshTempDir("video");
    // A PATH with no ffmpeg on it (the binary is started by its full path).
    const Result none = shell("env PATH=/nonexistent '" + binaryPath() + "' render --frames 2 --resolution 64x64 "
                              "--video --out '" + (dir / "a").string() + "'");
    EXPECT_EQ(none.code, 2) << none.output;
    EXPECT_NE(none.output.find("--video: needs ffmpeg, which is not installed"), std::string::npos) << none.output;
    EXPECT_FALSE(fs::exists(dir / "a"));

    if (vpl::findOnPath("ffmpeg").empty()) return;  // the check below is past the ffmpeg check
    writeText(dir / "exr.yaml", "scene: generated:relic_room\nresolution: [64, 64]\noutput: {folder: b, png: false, exr: true}\n");
    const Result noPng = run("render '" + (dir / "exr.yaml").string() + "' --video");
    EXPECT_EQ(noPng.code, 2) << noPng.output;
    EXPECT_NE(noPng.output.find("--video encodes the PNG frames, and this config writes none"), std::string::npos)
        << noPng.output;
    EXPECT_FALSE(fs::exists(dir / "b"));
}

// An ffmpeg that fails leaves no video and no temporary file; the frames stay,
// and the message carries what ffmpeg said. (A script stands in for ffmpeg.)
TEST(Video, AFailingEncoderLeavesTheFramesAndNoVideo) {
    const auto dir = freshTempDir("video");
    fs::create_directories(dir / "bin");
    writeText(dir / "bin" / "ffmpeg", "#!/bin/sh\ncat > /dev/null\necho 'Unknown encoder libx264' >&2\nexit 1\n");
    fs::permissions(dir / "bin" / "ffmpeg", fs::perms::owner_all);
    const Result r = shell("env PATH='" + (dir / "bin").string() + ":/usr/bin:/bin' '" + binaryPath() +
                           "' render --frames 3 --resolution 64x64 --mode direct --video --out '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("video.mp4': ffmpeg exited with 1: Unknown encoder libx264"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "video.mp4"));
    EXPECT_TRUE(filesContaining(dir / "out", ".tmp").empty());
    EXPECT_EQ(framePngs(dir / "out").size(), 3u);
    EXPECT_EQ(runJsonValue(dir / "out" / "run.json", "status"), "\"complete\"");
    EXPECT_NE(runJsonValue(dir / "out" / "run.json", "video_error").find("Unknown encoder libx264"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "out" / "report.html"));
}

namespace {

// A stand-in ffmpeg that takes the frames, starts its output file, says its
// pid, then takes its time (30 s): long enough to be stopped part way.
void writeSlowEncoder(const fs::path& dir) {
    fs::create_directories(dir / "bin");
    writeText(dir / "bin" / "ffmpeg", "#!/bin/sh\necho $$ > '" + (dir / "ffmpeg.pid").string() +
                                          "'\nfor last; do :; done\ncat > /dev/null\necho started > \"$last\"\n"
                                          "exec sleep 30\n");
    fs::permissions(dir / "bin" / "ffmpeg", fs::perms::owner_all);
}

// True when the process whose pid the stand-in wrote is gone within 10 s.
bool encoderEnds(const fs::path& dir) {
    const pid_t pid = pid_t(std::atol(slurp(dir / "ffmpeg.pid").c_str()));
    if (pid <= 0) return false;
    for (int i = 0; i < 1000; ++i) {
        if (::kill(pid, 0) != 0 && errno == ESRCH) return true;
        // A zombie of an init-less container still answers kill(0): its state says it is dead.
        if (slurp("/proc/" + std::to_string(pid) + "/stat").find(") Z ") != std::string::npos) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
}

}  // namespace

// Ctrl-C (or SIGTERM) while ffmpeg works ends the wait: the encoder stops, its
// temporary file goes, and run.json says the video was not made; a second
// signal at once leaves no encoder behind either (it kept writing after the
// lock was released). `--resume --video` then encodes it and records it.
TEST(Video, AStopWhileEncodingEndsTheEncoderAndResumeWritesTheVideo) {
    const auto dir = freshTempDir("video_stop");
    writeSlowEncoder(dir);
    const std::string path = (dir / "bin").string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin");
    ASSERT_EQ(::setenv("PATH", path.c_str(), 1), 0);
    for (const int signals : {1, 2}) {
        const fs::path out = dir / ("out" + std::to_string(signals));
        fs::remove(dir / "ffmpeg.pid");
        Child render(words("render --frames 3 --resolution 32x32 --mode direct --video --out " + out.string()),
                     dir / "render.log");
        ASSERT_TRUE(render.waitForFile(dir / "ffmpeg.pid")) << slurp(dir / "render.log");
        // The encoder has the frames and writes its file: the moment a user stops it.
        for (int i = 0; i < 2000 && filesContaining(out, "video.mp4.tmp-").empty(); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        ASSERT_FALSE(filesContaining(out, "video.mp4.tmp-").empty()) << slurp(dir / "render.log");
        for (int s = 0; s < signals; ++s) render.signal(SIGTERM);
        const std::optional<Ended> e = render.waitFor(20);
        ASSERT_TRUE(e) << "still waiting for the encoder after SIGTERM: " << slurp(dir / "render.log");
        EXPECT_EQ(e->signal, SIGTERM) << e->output;
        EXPECT_TRUE(encoderEnds(dir)) << "ffmpeg outlived vplpool (" << signals << " signals)";
        EXPECT_FALSE(fs::exists(out / "video.mp4")) << signals;
        EXPECT_TRUE(filesContaining(out, ".tmp-").empty()) << signals << ": " << filesContaining(out, ".tmp-").front();
        EXPECT_EQ(framePngs(out).size(), 3u);
        if (signals == 1) {
            EXPECT_EQ(runJsonValue(out / "run.json", "status"), "\"complete\"");
            EXPECT_NE(runJsonValue(out / "run.json", "video_error").find("stopped by SIGTERM"), std::string::npos)
                << slurp(out / "run.json");
            EXPECT_EQ(runJsonValue(out / "run.json", "video"), "");
        }
    }
    // SIGKILL: nothing in vplpool runs, yet the encoder ends with it.
    {
        const fs::path out = dir / "killed";
        fs::remove(dir / "ffmpeg.pid");
        Child render(words("render --frames 3 --resolution 32x32 --mode direct --video --out " + out.string()),
                     dir / "killed.log");
        ASSERT_TRUE(render.waitForFile(dir / "ffmpeg.pid")) << slurp(dir / "killed.log");
        render.signal(SIGKILL);
        render.wait();
        EXPECT_TRUE(encoderEnds(dir)) << "ffmpeg outlived a killed vplpool";
    }
    ::setenv("PATH", path.substr(path.find(':') + 1).c_str(), 1);
    if (vpl::findOnPath("ffmpeg").empty()) GTEST_SKIP() << "no ffmpeg: the resumed encoding is not checked";
    const fs::path out = dir / "out1";
    const Result resumed = run("render --frames 3 --resolution 32x32 --mode direct --video --resume --out " + out.string());
    ASSERT_EQ(resumed.code, 0) << resumed.output;
    EXPECT_TRUE(fs::exists(out / "video.mp4"));
    EXPECT_EQ(runJsonValue(out / "run.json", "video"), "\"video.mp4\"");
    EXPECT_EQ(runJsonValue(out / "run.json", "video_error"), "");
}
