// Atomic writes under interruption: the temporary files a signal handler
// removes, and the ones a killed process left behind.
#include "io/sys/atomic_file.h"
#include "pipeline/error.h"
#include "test_util.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

using namespace vpl;
namespace fs = std::filesystem;

namespace {

void onTerm(int) {
    removeTemporaryFilesNow();
    ::_exit(3);
}

}  // namespace

// A child writes a file whose temporary name is a FIFO the test reads from, so
// the test knows the write is under way (it has received bytes) and the child
// is blocked in write() when the signal comes. The handler must remove the
// temporary file before the process ends.
TEST(AtomicFile, SignalHandlerRemovesTheTemporaryFileBeingWritten) {
    const auto dir = vpltest::freshTempDir("atomic");
    const std::string target = (dir / "big.bin").string();
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::signal(SIGTERM, onTerm);
        const std::string tmp = target + ".tmp-" + std::to_string(::getpid());
        if (::mkfifo(tmp.c_str(), 0600) != 0) ::_exit(10);
        const char go = 1;
        if (::write(ready[1], &go, 1) != 1) ::_exit(11);
        try {
            writeFileAtomic(target, std::string(1 << 22, 'x'));  // far more than a pipe holds
        } catch (...) {
            ::_exit(12);
        }
        ::_exit(13);
    }
    ASSERT_GT(pid, 0);
    char go = 0;
    ASSERT_EQ(::read(ready[0], &go, 1), 1);
    const std::string tmp = target + ".tmp-" + std::to_string(pid);
    const int fifo = ::open(tmp.c_str(), O_RDONLY);
    ASSERT_GE(fifo, 0);
    char buf[1024];
    ASSERT_GT(::read(fifo, buf, sizeof buf), 0);  // the child is writing
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(fifo);
    ::close(ready[0]);
    ::close(ready[1]);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 3);
    EXPECT_FALSE(fs::exists(tmp)) << "the handler left the temporary file";
    EXPECT_FALSE(fs::exists(target));
}

TEST(AtomicFile, StaleTemporaryFilesOfDeadProcessesAreRemoved) {
    const auto dir = vpltest::freshTempDir("atomic");
    const auto touch = [&](const std::string& name) { std::ofstream(dir / name) << "x"; };
    touch("a.png.tmp-4999999");                                // above Linux's pid_max: no such process
    touch("b.png.tmp-" + std::to_string(::getpid()));           // this process: in use
    touch("c.png.tmp-" + std::to_string(::getppid()));          // a live process
    touch("d.png.tmp-notapid");                                 // not ours
    touch("e.png");
    touch("notes.txt.tmp-4999999");                             // another program's target name
    touch("target.png");
    fs::create_symlink(dir / "target.png", dir / "f.png.tmp-4999999");  // a link: never written by us
    const auto ours = [](const std::string& target) { return target.size() > 4 && target.substr(target.size() - 4) == ".png"; };
    EXPECT_EQ(removeStaleTemporaryFiles(dir.string(), ours), 1);
    EXPECT_FALSE(fs::exists(dir / "a.png.tmp-4999999"));
    EXPECT_TRUE(fs::exists(dir / "notes.txt.tmp-4999999"));
    EXPECT_TRUE(fs::is_symlink(dir / "f.png.tmp-4999999"));
    int left = 0;
    for (const auto& e : fs::directory_iterator(dir)) (void)e, ++left;
    EXPECT_EQ(left, 7);
}

// rename() replaces whatever is at the target: only regular files may be.
TEST(AtomicFile, TargetsThatAreNotRegularFilesAreRefusedUntouched) {
    const auto dir = vpltest::freshTempDir("atomic");
    ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);
    std::ofstream(dir / "real") << "old";
    fs::create_symlink(dir / "real", dir / "link");
    fs::create_directories(dir / "folder");
    for (const auto& [name, kind] : std::vector<std::pair<std::string, std::string>>{
             {"fifo", "a FIFO"}, {"link", "a symbolic link"}, {"folder", "a folder"}}) {
        const std::string target = (dir / name).string();
        try {
            writeFileAtomic(target, std::string_view("new"));
            ADD_FAILURE() << name << " was written";
        } catch (const RuntimeFailure& e) {
            EXPECT_NE(std::string(e.what()).find("cannot write '" + target + "': it is " + kind), std::string::npos)
                << e.what();
        }
        EXPECT_FALSE(fs::exists(target + ".tmp-" + std::to_string(::getpid())));
    }
    EXPECT_TRUE(fs::is_fifo(fs::symlink_status(dir / "fifo")));
    EXPECT_TRUE(fs::is_symlink(dir / "link"));
    std::ifstream in(dir / "real");
    std::string content;
    in >> content;
    EXPECT_EQ(content, "old");
    // A symbolic link planted at the temporary name is not followed either.
    fs::create_symlink(dir / "real", dir / ("x.tmp-" + std::to_string(::getpid())));
    EXPECT_THROW(writeFileAtomic((dir / "x").string(), std::string_view("new")), RuntimeFailure);
    std::ifstream again(dir / "real");
    again >> content;
    EXPECT_EQ(content, "old");
}

TEST(AtomicFile, FailedWriteNamesTheTargetAndKeepsItsContent) {
    const auto dir = vpltest::freshTempDir("atomic");
    const std::string target = (dir / "x.txt").string();
    writeFileAtomic(target, std::string_view("old"));
    // A folder in place of the temporary name: open() fails whoever runs the test.
    fs::create_directories(target + ".tmp-" + std::to_string(::getpid()));
    try {
        writeFileAtomic(target, std::string_view("new"));
        ADD_FAILURE() << "write succeeded";
    } catch (const RuntimeFailure& e) {
        EXPECT_NE(std::string(e.what()).find(target + "'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("Is a directory"), std::string::npos) << e.what();
    }
    std::ifstream in(target);
    std::string content;
    in >> content;
    EXPECT_EQ(content, "old");
}
