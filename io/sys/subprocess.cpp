#include "io/sys/subprocess.h"

#include "pipeline/error.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vpl {

ProgramResult runProgram(const std::string& program, const std::vector<std::string>& args,
                         const std::function<bool()>& stopRequested) {
    std::vector<std::string> all = {program};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    int out[2];
    if (::pipe2(out, O_CLOEXEC) != 0)
        throw RuntimeFailure("cannot start " + program + ": " + std::strerror(errno));
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        const int err = errno;
        ::close(out[0]), ::close(out[1]);
        throw RuntimeFailure("cannot start " + program + ": " + std::strerror(err));
    }
    if (pid == 0) {
        // It ends with vplpool, however vplpool ends.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) ::_exit(127);
        // Our SIGPIPE and SIGXFSZ are ignored (cli/main.cpp); the program gets the defaults.
        ::signal(SIGPIPE, SIG_DFL), ::signal(SIGXFSZ, SIG_DFL);
        const int devnull = ::open("/dev/null", O_RDONLY);
        if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
        ::dup2(out[1], STDOUT_FILENO);
        ::execv(program.c_str(), argv.data());
        const std::string msg = "vplpool: cannot run " + program + ": " + std::strerror(errno) + "\n";
        (void)!::write(STDERR_FILENO, msg.data(), msg.size());
        ::_exit(127);
    }
    ::close(out[1]);
    ProgramResult result;
    // Polled, so that a Ctrl-C ends the wait for a program that does not end (a hung sbatch).
    char buf[4096];
    for (;;) {
        if (stopRequested && stopRequested()) {
            result.stopped = true;
            ::kill(pid, SIGKILL);
            break;
        }
        pollfd p{out[0], POLLIN, 0};
        const int ready = ::poll(&p, 1, 100);
        if (ready < 0 && errno == EINTR) continue;
        if (ready <= 0) {
            if (ready < 0) break;
            continue;
        }
        const ssize_t n = ::read(out[0], buf, sizeof buf);
        if (n > 0) result.output.append(buf, std::size_t(n));
        else if (n == 0 || errno != EINTR) break;
    }
    ::close(out[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return result;
}

}  // namespace vpl
