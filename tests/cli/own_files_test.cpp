// What the binary may touch, as a hostile probe tried it: only files it writes
// itself (never another program's look-alike temporary files, device nodes,
// FIFOs or symbolic links), never its inputs (compare's images, the scene's own
// files), only folders under out/ for a scene given alone, one writer per
// output folder, and frame names that are plain file names.
#include "gltf_test_files.h"
#include "process_util.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

namespace {

using namespace vpltest;

const std::string kQuick = " --frames 1 --resolution 16x16 --mode direct";

std::string renderInto(const fs::path& out) {
    return "render --scene generated:relic_room" + kQuick + " --out " + out.string();
}

bool isFifo(const fs::path& p) { return fs::is_fifo(fs::symlink_status(p)); }

}  // namespace

// A name like "<target>.tmp-<pid>" is this program's only when the target is
// one of its outputs and the file is a regular one; other programs' files, and
// links planted under our names, stay.
TEST(OwnFiles, StaleTemporaryCleanupRemovesOnlyThisProgramsOwnFiles) {
    const auto dir = freshTempDir("own");
    const auto out = dir / "o";
    fs::create_directories(out);
    // 4999999 is above the kernel's pid_max (2^22): no such process runs.
    writeText(out / "frame_0000.png.tmp-4999999", "partial");
    writeText(out / "stats.jsonl.tmp-4999999", "partial");
    writeText(out / "notes.txt.tmp-4999999", "someone's notes");
    writeText(out / "report.docx.tmp-4999999", "someone's report");
    writeText(dir / "elsewhere.txt", "precious");
    fs::create_symlink(dir / "elsewhere.txt", out / "frame_0001.png.tmp-4999999");
    const Result r = run(renderInto(out));
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("removed 2 temporary file(s)"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "frame_0000.png.tmp-4999999"));
    EXPECT_FALSE(fs::exists(out / "stats.jsonl.tmp-4999999"));
    EXPECT_EQ(slurp(out / "notes.txt.tmp-4999999"), "someone's notes");
    EXPECT_EQ(slurp(out / "report.docx.tmp-4999999"), "someone's report");
    EXPECT_TRUE(fs::is_symlink(out / "frame_0001.png.tmp-4999999"));
    EXPECT_EQ(slurp(dir / "elsewhere.txt"), "precious");
}

// Write-then-rename would replace whatever the target is. A device node is made
// in the temp folder (as root) rather than risking /dev; /dev/null is tried
// only once the copy has been refused, and put back should a regression replace it.
TEST(OwnFiles, WritesReplaceOnlyRegularFiles) {
    const auto dir = freshTempDir("own");
    ASSERT_EQ(::mkfifo((dir / "fifo.glb").c_str(), 0644), 0);
    writeText(dir / "real.glb", "keep");
    fs::create_symlink(dir / "real.glb", dir / "link.glb");
    fs::create_directories(dir / "folder.glb");
    for (const auto& [name, kind] : std::vector<std::pair<std::string, std::string>>{
             {"fifo.glb", "a FIFO"}, {"link.glb", "a symbolic link"}, {"folder.glb", "a folder"}}) {
        const Result r = run("generate two_rooms " + (dir / name).string());
        EXPECT_EQ(r.code, 1) << name << ": " << r.output;
        EXPECT_NE(r.output.find("cannot write '" + (dir / name).string() + "': it is " + kind), std::string::npos)
            << r.output;
        EXPECT_EQ(r.output.find("wrote"), std::string::npos) << r.output;
    }
    EXPECT_TRUE(isFifo(dir / "fifo.glb"));
    EXPECT_TRUE(fs::is_symlink(dir / "link.glb"));
    EXPECT_EQ(slurp(dir / "real.glb"), "keep");
    EXPECT_TRUE(fs::is_directory(dir / "folder.glb"));
    EXPECT_TRUE(filesContaining(dir, ".tmp-").empty());

    // compare --diff writes the same way.
    ASSERT_EQ(run(renderInto(dir / "r")).code, 0);
    const std::string png = (dir / "r" / "frame_0000.png").string();
    const Result diff = run("compare " + png + " " + png + " --diff " + (dir / "fifo.glb").string());
    EXPECT_EQ(diff.code, 1) << diff.output;
    EXPECT_TRUE(isFifo(dir / "fifo.glb"));

    // A character device: a copy of /dev/null (1, 3) where mknod is allowed (root).
    const fs::path node = dir / "null";
    if (::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) GTEST_SKIP() << "mknod needs root: no device cases";
    const Result dev = run("generate two_rooms " + node.string());
    EXPECT_EQ(dev.code, 1) << dev.output;
    EXPECT_NE(dev.output.find("it is a character device"), std::string::npos) << dev.output;
    struct stat st {};
    ASSERT_EQ(::lstat(node.c_str(), &st), 0);
    ASSERT_TRUE(S_ISCHR(st.st_mode)) << "the device copy was replaced: not trying /dev/null";
    const Result real = run("generate two_rooms /dev/null");
    struct stat devNull {};
    const bool intact = ::lstat("/dev/null", &devNull) == 0 && S_ISCHR(devNull.st_mode);
    if (!intact) {  // put the machine's /dev/null back before failing
        ::unlink("/dev/null");
        ::mknod("/dev/null", S_IFCHR | 0666, makedev(1, 3));
        ::chmod("/dev/null", 0666);
    }
    EXPECT_TRUE(intact) << "/dev/null was replaced: " << real.output;
    EXPECT_EQ(real.code, 1) << real.output;
    EXPECT_NE(real.output.find("cannot write '/dev/null': it is a character device"), std::string::npos) << real.output;
}

// compare A A --diff A replaced its input; diffs inside an input folder are
// frames to the next compare of it.
TEST(OwnFiles, CompareRefusesADiffTargetThatIsAnInputOrInsideOne) {
    const auto dir = freshTempDir("own");
    ASSERT_EQ(run(renderInto(dir / "a")).code, 0);
    ASSERT_EQ(run(renderInto(dir / "b")).code, 0);
    const std::string a0 = (dir / "a" / "frame_0000.png").string(), b0 = (dir / "b" / "frame_0000.png").string();
    const std::string before = slurp(a0);
    for (const std::string& target : {a0, (dir / "b" / "." / "frame_0000.png").string()}) {
        const Result r = run("compare " + a0 + " " + b0 + " --diff " + target);
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("--diff: '" + target + "' is the input"), std::string::npos) << r.output;
    }
    EXPECT_EQ(slurp(a0), before);
    const std::string folders = "compare " + (dir / "a").string() + " " + (dir / "b").string() + " --diff ";
    for (const fs::path& target : {dir / "a", dir / "b" / "diffs", dir / "a" / ".." / "b", dir}) {
        const Result r = run(folders + target.string());
        EXPECT_EQ(r.code, 2) << target << ": " << r.output;
        EXPECT_NE(r.output.find("--diff: difference images folder " + fs::weakly_canonical(target).string()),
                  std::string::npos)
            << r.output;
        EXPECT_NE(r.output.find("the folder compared"), std::string::npos) << r.output;
    }
    EXPECT_TRUE(filesContaining(dir / "a", "_diff").empty());
    EXPECT_FALSE(fs::exists(dir / "b" / "diffs"));
    const Result ok = run(folders + (dir / "diffs").string());
    EXPECT_EQ(ok.code, 0) << ok.output;
    EXPECT_TRUE(isWholePng(dir / "diffs" / "frame_0000_diff.png"));
}

// The scene's own files must not be output names: a .gltf whose buffer is
// stats.jsonl and whose texture is frame_0000.png was overwritten by its render.
TEST(OwnFiles, AnOutputFolderHoldingTheScenesFilesIsRefused) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = freshTempDir("own");
    const auto scene = dir / "scene";
    fs::create_directories(scene);
    std::string gltf = slurp(fs::path(scenes) / "animated_cube" / "03_animated_cube.gltf");
    const auto at = gltf.find("03_animated_cube.bin");
    ASSERT_NE(at, std::string::npos);
    gltf.replace(at, std::string("03_animated_cube.bin").size(), "stats.jsonl");
    writeText(scene / "cube.gltf", gltf);
    fs::copy_file(fs::path(scenes) / "animated_cube" / "03_animated_cube.bin", scene / "stats.jsonl");
    const std::string buffer = slurp(scene / "stats.jsonl");
    for (const fs::path& out : {scene, scene / "."}) {
        const Result r = run("render " + (scene / "cube.gltf").string() + kQuick + " --out " + out.string());
        EXPECT_EQ(r.code, 2) << r.output;
        EXPECT_NE(r.output.find("--out: output folder " + scene.string() + " holds cube.gltf, stats.jsonl, which the scene"),
                  std::string::npos)
            << r.output;
    }
    // The folder of a .glb holds the scene file itself.
    const Result glb = run("generate relic_room " + (scene / "room.glb").string());
    ASSERT_EQ(glb.code, 0) << glb.output;
    const Result r = run("render " + (scene / "room.glb").string() + kQuick + " --out " + scene.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("holds room.glb"), std::string::npos) << r.output;
    EXPECT_EQ(slurp(scene / "stats.jsonl"), buffer);
    EXPECT_FALSE(fs::exists(scene / "run.json"));
    EXPECT_FALSE(fs::exists(scene / "frame_0000.png"));
    // A folder of its own, even inside the scene's, is fine.
    const Result ok = run("render " + (scene / "cube.gltf").string() + kQuick + " --out " + (scene / "renders").string());
    EXPECT_EQ(ok.code, 0) << ok.output;
    EXPECT_EQ(slurp(scene / "stats.jsonl"), buffer);
}

// The folder out/<name> comes from the file name: "...glb" named out/.., the
// working folder itself.
TEST(OwnFiles, ASceneNameMakesOneVisibleFolderUnderOut) {
    const auto dir = freshTempDir("own");
    fs::create_directories(dir / "in");
    fs::create_directories(dir / "work");
    for (const char* name : {"...glb", "..glb", ".hidden.glb", "a\nb.glb"})
        ASSERT_EQ(runVplpool({"generate", "relic_room", (dir / "in" / name).string()}, dir / "gen.log").exitCode, 0);
    const Result dots = run("render ../in/...glb ../in/..glb ../in/.hidden.glb" + kQuick, dir / "work");
    ASSERT_EQ(dots.code, 0) << dots.output;
    EXPECT_TRUE(fs::exists(dir / "work" / "out" / "__" / "run.json")) << dots.output;
    EXPECT_TRUE(fs::exists(dir / "work" / "out" / "_" / "run.json")) << dots.output;
    EXPECT_TRUE(fs::exists(dir / "work" / "out" / "_hidden" / "run.json")) << dots.output;
    EXPECT_FALSE(fs::exists(dir / "work" / "run.json"));
    EXPECT_FALSE(fs::exists(dir / "work" / "frame_0000.png"));
    EXPECT_FALSE(fs::exists(dir / "work" / "out" / "run.json"));
    // A newline in the name (quoted for the shell, one argument).
    const Result control = run("render '../in/a\nb.glb'" + kQuick, dir / "work");
    ASSERT_EQ(control.code, 0) << control.output;
    EXPECT_TRUE(fs::exists(dir / "work" / "out" / "a_b" / "run.json")) << control.output;
}

// One writer per output folder: a second render (or reference) into a folder
// another process holds is refused, naming the folder and the holder's PID.
TEST(OwnFiles, ASecondWriterIntoAFolderIsRefused) {
    const auto dir = freshTempDir("own");
    const auto out = dir / "o";
    fs::create_directories(out);
    // This process holds the lock, as a running vplpool would.
    const int fd = ::open((out / ".vplpool.lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    const std::string pid = std::to_string(::getpid());
    ASSERT_EQ(::write(fd, (pid + "\n").data(), pid.size() + 1), ssize_t(pid.size() + 1));
    const Result r = run(renderInto(out));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--out: output folder " + out.string() + " is in use by another vplpool process (pid " +
                            pid + ","),
              std::string::npos)
        << r.output;
    const Result ref = run("reference --scene generated:relic_room --frames 1 --resolution 16x16 --spp 1 --out " +
                           out.string());
    EXPECT_EQ(ref.code, 2) << ref.output;
    EXPECT_NE(ref.output.find("is in use by another vplpool process"), std::string::npos) << ref.output;
    EXPECT_FALSE(fs::exists(out / "run.json"));
    EXPECT_FALSE(fs::exists(out / "frame_0000.png"));
    ::close(fd);

    // Free again: the render runs, the lock file stays, and --resume takes it for no frame.
    const Result free = run(renderInto(out));
    ASSERT_EQ(free.code, 0) << free.output;
    EXPECT_TRUE(fs::exists(out / ".vplpool.lock"));
    const Result resume = run(renderInto(out) + " --resume");
    EXPECT_EQ(resume.code, 0) << resume.output;
    EXPECT_NE(resume.output.find("all 1 frames"), std::string::npos) << resume.output;
    EXPECT_EQ(resume.output.find("lock"), std::string::npos) << resume.output;
}

// The probe's case: two renders at once, the first long (many small frames).
TEST(OwnFiles, TwoRendersAtOnceDoNotMix) {
    const auto dir = freshTempDir("own");
    const auto out = dir / "o";
    Child first(words("render --scene generated:relic_room --frames 100000 --resolution 16x16 --mode direct --out " +
                      out.string()),
                dir / "first.log");
    ASSERT_TRUE(first.waitForFile(out / "frame_0000.png")) << slurp(dir / "first.log");
    const Result second = run("render --scene generated:two_rooms" + kQuick + " --out " + out.string());
    EXPECT_EQ(second.code, 2) << second.output;
    EXPECT_NE(second.output.find("is in use by another vplpool process (pid "), std::string::npos) << second.output;
    first.signal(SIGTERM);
    const Ended e = first.wait();
    EXPECT_EQ(e.signal, SIGTERM) << e.output;
    EXPECT_NE(slurp(out / "run.json").find("relic_room"), std::string::npos);
}

// A scene's URIs read only inside its folder, unless --allow-folder names another.
TEST(OwnFiles, SceneUrisLeadingOutOfItsFolderNeedAllowFolder) {
    VPL_REQUIRE_SCENES(scenes);
    const auto dir = freshTempDir("own");
    fs::create_directories(dir / "scene");
    fs::create_directories(dir / "buffers");
    std::string gltf = slurp(fs::path(scenes) / "animated_cube" / "03_animated_cube.gltf");
    const std::string bin = "03_animated_cube.bin";
    gltf.replace(gltf.find(bin), bin.size(), "../buffers/" + bin);
    writeText(dir / "scene" / "cube.gltf", gltf);
    fs::copy_file(fs::path(scenes) / "animated_cube" / bin, dir / "buffers" / bin);
    const std::string scene = (dir / "scene" / "cube.gltf").string();
    const Result refused = run("inspect " + scene);
    EXPECT_EQ(refused.code, 2) << refused.output;
    EXPECT_NE(refused.output.find(scene + ": buffers[0].uri: URI '../buffers/" + bin + "' leads outside"),
              std::string::npos)
        << refused.output;
    const Result render = run("render " + scene + kQuick + " --out " + (dir / "o").string());
    EXPECT_EQ(render.code, 2) << render.output;
    EXPECT_FALSE(fs::exists(dir / "o"));
    const Result allowed = run("inspect " + scene + " --allow-folder " + (dir / "buffers").string());
    EXPECT_EQ(allowed.code, 0) << allowed.output;
    const Result rendered =
        run("render " + scene + kQuick + " --allow-folder " + (dir / "buffers").string() + " --out " + (dir / "o").string());
    EXPECT_EQ(rendered.code, 0) << rendered.output;
    const Result missing = run("inspect " + scene + " --allow-folder " + (dir / "nowhere").string());
    EXPECT_EQ(missing.code, 2) << missing.output;
    EXPECT_NE(missing.output.find("--allow-folder: '" + (dir / "nowhere").string() + "' is not a folder"),
              std::string::npos)
        << missing.output;
}

// The second of two renders into a locked folder metered its exposure (a whole
// probe frame) before it found the lock: the folder is checked first.
TEST(OwnFiles, ALockedFolderIsFoundBeforeAnyTimeIsSpent) {
    const auto dir = freshTempDir("own_lock_first");
    const auto out = dir / "o";
    fs::create_directories(out);
    const int fd = ::open((out / ".vplpool.lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    // A scene alone meters its exposure (exposure: auto), and effects auto probes.
    const Result r = run("render --scene generated:relic_room --frames 1 --resolution 16x16 --effects auto --out " +
                         out.string());
    ::close(fd);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("is in use by another vplpool process"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("exposure auto"), std::string::npos) << "metered before the lock was found:\n" << r.output;
    EXPECT_EQ(r.output.find("probe"), std::string::npos) << "probed before the lock was found:\n" << r.output;
    EXPECT_EQ(r.output.find("back end"), std::string::npos) << "started GL before the lock was found:\n" << r.output;
}

// glTF names were printed raw, terminal escapes included, by `inspect` and in
// errors: a material named "\u001b[2J\u001b]0;PWNED\u0007" cleared the screen.
TEST(OwnFiles, NamesFromAFileArePrintedEscaped) {
    const auto dir = freshTempDir("own_escapes");
    gltftest::Glb glb = gltftest::Glb::parse(gltftest::relicRoom());
    const std::string hostile = "\x1b[2J\x1b]0;PWNED\x07";
    ASSERT_FALSE(glb.json["materials"].empty());
    ASSERT_FALSE(glb.json["cameras"].empty());
    glb.json["materials"][0]["name"] = hostile;
    glb.json["cameras"][0]["name"] = hostile;
    gltftest::writeBytes(dir / "hostile.glb", glb.bytes());
    const Result inspect = run("inspect " + (dir / "hostile.glb").string());
    ASSERT_EQ(inspect.code, 0) << inspect.output;
    EXPECT_EQ(inspect.output.find('\x1b'), std::string::npos) << "a raw escape reached the terminal";
    EXPECT_EQ(inspect.output.find('\x07'), std::string::npos);
    EXPECT_NE(inspect.output.find("\\x1b[2J\\x1b]0;PWNED\\x07"), std::string::npos) << inspect.output;
    writeText(dir / "c.yaml", "scene: hostile.glb\ncamera: {gltf: nope}\n");
    const Result err = run("render " + (dir / "c.yaml").string() + kQuick + " --out " + (dir / "o").string());
    EXPECT_EQ(err.code, 2) << err.output;
    EXPECT_EQ(err.output.find('\x1b'), std::string::npos) << "a raw escape reached the terminal";
    EXPECT_NE(err.output.find("\\x1b[2J"), std::string::npos) << err.output;
}
