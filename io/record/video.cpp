#include "io/record/video.h"

#include "io/sys/atomic_file.h"
#include "io/sys/fd_write.h"
#include "io/sys/regular_file.h"

#include "pipeline/error.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace vpl {

namespace {

// A frame PNG of the largest frame the renderer writes (2^25 pixels), with room to spare.
constexpr std::uint64_t kMaxFrameFileBytes = std::uint64_t(1) << 30;

std::string lastLines(const std::string& text, int n) {
    std::size_t end = text.size();
    while (end > 0 && text[end - 1] == '\n') --end;
    std::size_t from = end;
    for (int i = 0; i < n && from > 0; ++i) {
        const auto nl = text.rfind('\n', from - 1);
        from = nl == std::string::npos ? 0 : nl;
        if (from == 0) break;
    }
    std::string out = text.substr(from, end - from);
    while (!out.empty() && out.front() == '\n') out.erase(0, 1);
    for (char& c : out)
        if (c == '\n') c = ' ';
    return out;
}

}  // namespace

bool encodeVideo(const std::string& ffmpeg, const std::vector<std::string>& pngFiles, double fps,
                 const std::string& mp4Path, const std::function<bool()>& stopRequested) {
    if (pngFiles.empty()) throw RuntimeFailure("cannot write '" + mp4Path + "': no frames to encode");
    // As writeFileAtomic: only a regular file is replaced, and the temporary name is never followed.
    struct stat target {};
    if (::lstat(mp4Path.c_str(), &target) == 0 && !S_ISREG(target.st_mode))
        throw RuntimeFailure("cannot write '" + mp4Path +
                             "': it is not a regular file, and vplpool replaces only regular files "
                             "(remove it, or write to another folder)");
    const std::string tmp = temporaryNameOf(mp4Path);
    ::unlink(tmp.c_str());
    const TrackedTemporaryFile tracked(tmp);
    char logName[] = "/tmp/vplpool-ffmpeg-XXXXXX";
    const int logFd = ::mkstemp(logName);
    if (logFd < 0) throw RuntimeFailure(std::string("cannot make a log file for ffmpeg: ") + std::strerror(errno));
    ::unlink(logName);  // open, nameless: gone with the descriptor
    int pipeFds[2];
    if (::pipe2(pipeFds, O_CLOEXEC) != 0) {
        ::close(logFd);
        throw RuntimeFailure(std::string("cannot start ffmpeg: ") + std::strerror(errno));
    }
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.6g", fps);
    const std::vector<std::string> args = {
        ffmpeg, "-hide_banner", "-loglevel", "error", "-y", "-f", "image2pipe", "-framerate", rate, "-c:v", "png",
        "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p",
        "-movflags", "+faststart", "-f", "mp4", tmp};
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(pipeFds[0]), ::close(pipeFds[1]), ::close(logFd);
        throw RuntimeFailure(std::string("cannot start ffmpeg: ") + std::strerror(errno));
    }
    if (pid == 0) {
        // Ended with vplpool, however vplpool ends (a second Ctrl-C, a kill): no encoder outlives
        // the process that owns its output folder's lock.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) ::_exit(127);
        ::setpgid(0, 0);
        ::signal(SIGINT, SIG_DFL), ::signal(SIGTERM, SIG_DFL), ::signal(SIGPIPE, SIG_DFL);
        ::dup2(pipeFds[0], STDIN_FILENO);
        const int devnull = ::open("/dev/null", O_WRONLY);
        if (devnull >= 0) ::dup2(devnull, STDOUT_FILENO);
        ::dup2(logFd, STDERR_FILENO);
        ::execv(ffmpeg.c_str(), argv.data());
        const char msg[] = "cannot run ffmpeg\n";
        (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
        ::_exit(127);
    }
    ::close(pipeFds[0]);
    const auto stop = [&] { return stopRequested && stopRequested(); };
    std::string readError;
    bool stopped = false;
    for (const auto& file : pngFiles) {
        if ((stopped = stop())) break;
        RegularFileRead frame = readRegularFile(file, kMaxFrameFileBytes);
        if (!frame.ok()) {
            readError = "cannot read '" + file + "': it " + frame.why;
            break;
        }
        if (writeFully(pipeFds[1], frame.bytes) != 0) break;  // ffmpeg stopped reading: its status says why
    }
    ::close(pipeFds[1]);
    // Polled, not waited on: a Ctrl-C while ffmpeg finishes a long sequence ends the wait.
    int status = 0;
    for (;;) {
        if (!stopped && stop()) stopped = true;
        if (stopped) ::kill(pid, SIGKILL);
        const pid_t done = ::waitpid(pid, &status, stopped ? 0 : WNOHANG);
        if (done == pid) break;
        if (done < 0 && errno != EINTR) break;
        if (done == 0) ::usleep(10000);
    }
    if (stopped) {
        ::close(logFd);
        ::unlink(tmp.c_str());
        return false;
    }
    std::string log;
    {
        ::lseek(logFd, 0, SEEK_SET);
        char buf[4096];
        ssize_t n;
        while ((n = ::read(logFd, buf, sizeof buf)) > 0) log.append(buf, std::size_t(n));
        ::close(logFd);
    }
    const bool ok = readError.empty() && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) {
        ::unlink(tmp.c_str());
        std::string why = !readError.empty() ? readError
                          : WIFSIGNALED(status) ? std::string("ffmpeg ended by signal ") + std::to_string(WTERMSIG(status))
                                                : "ffmpeg exited with " + std::to_string(WEXITSTATUS(status));
        const std::string said = lastLines(log, 3);
        throw RuntimeFailure("cannot write '" + mp4Path + "': " + why + (said.empty() ? "" : ": " + said));
    }
    if (::rename(tmp.c_str(), mp4Path.c_str()) != 0) {
        const int err = errno;
        ::unlink(tmp.c_str());
        throw RuntimeFailure("cannot write '" + mp4Path + "': " + std::strerror(err));
    }
    return true;
}

}  // namespace vpl
