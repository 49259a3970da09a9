#pragma once
// Running the real binary as a child process for the tests that signal it,
// limit it or inspect what it leaves: start, wait, read files, compare outputs.
#include "test_util.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace vpltest {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline void writeText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// How the child ended: its exit code, or the signal that ended it.
struct Ended {
    int exitCode = -1;  // -1 when a signal ended it
    int signal = 0;     // 0 when it exited
    std::string output;  // stdout and stderr together
};

struct ChildOptions {
    std::optional<rlim_t> fileSizeLimitBytes;  // RLIMIT_FSIZE, with SIGXFSZ ignored so write() fails with EFBIG
    // false: SIGXFSZ at its default action, as after `ulimit -f` in a shell (vplpool must ignore it itself)
    bool ignoreFileSizeSignal = true;
    std::optional<std::string> stdoutPath;  // stdout to this file (e.g. /dev/full) instead of the log
    // stdout and stderr into a pipe whose reader is gone (`... 2>&1 | head -0`), SIGPIPE at its default action
    bool outputToClosedPipe = false;
};

class Child {
public:
    // Starts `vplpool args...` with stdout and stderr going to `logPath`.
    // SIGINT and SIGTERM start at their default action, as from a terminal,
    // even where the test runner ignores them.
    Child(const std::vector<std::string>& args, const fs::path& logPath, const ChildOptions& options = {})
        : log_(logPath) {
        std::vector<std::string> argv = {binaryPath()};
        argv.insert(argv.end(), args.begin(), args.end());
        pid_ = ::fork();
        if (pid_ == 0) {
            const int fd = ::open(logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd < 0) ::_exit(120);
            ::dup2(fd, 1);
            ::dup2(fd, 2);
            if (options.stdoutPath) {
                const int out = ::open(options.stdoutPath->c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
                if (out < 0) ::_exit(123);
                ::dup2(out, 1);
            }
            if (options.outputToClosedPipe) {
                int ends[2];
                if (::pipe(ends) != 0) ::_exit(124);
                ::close(ends[0]);  // no reader: writes fail with EPIPE (and raise SIGPIPE)
                ::dup2(ends[1], 1);
                ::dup2(ends[1], 2);
            }
            ::signal(SIGINT, SIG_DFL);
            ::signal(SIGTERM, SIG_DFL);
            ::signal(SIGPIPE, SIG_DFL);
            ::signal(SIGXFSZ, SIG_DFL);
            if (options.fileSizeLimitBytes) {
                if (options.ignoreFileSizeSignal) ::signal(SIGXFSZ, SIG_IGN);  // inherited through exec
                const rlimit limit{*options.fileSizeLimitBytes, *options.fileSizeLimitBytes};
                if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(121);
            }
            std::vector<char*> cargv;
            for (auto& a : argv) cargv.push_back(a.data());
            cargv.push_back(nullptr);
            ::execv(cargv[0], cargv.data());
            ::_exit(122);
        }
    }
    ~Child() {
        if (pid_ > 0 && !ended_) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
    }
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;

    void signal(int sig) const { ::kill(pid_, sig); }

    // Waits until `file` exists; false when the child ended first or `timeoutSec` passed.
    bool waitForFile(const fs::path& file, double timeoutSec = 60) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSec);
        while (std::chrono::steady_clock::now() < until) {
            if (fs::exists(file)) return true;
            int status = 0;
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                ended_ = true;
                status_ = status;
                return fs::exists(file);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        return false;
    }

    // Waits until the child's output contains `text`; false when it ended first or `timeoutSec` passed.
    bool waitForOutput(const std::string& text, double timeoutSec = 60) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSec);
        while (std::chrono::steady_clock::now() < until) {
            if (slurp(log_).find(text) != std::string::npos) return true;
            int status = 0;
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                ended_ = true;
                status_ = status;
                return slurp(log_).find(text) != std::string::npos;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        return false;
    }

    // The child's end within `timeoutSec`, or nullopt when it still runs then (a hang).
    std::optional<Ended> waitFor(double timeoutSec) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSec);
        while (!ended_ && std::chrono::steady_clock::now() < until) {
            if (::waitpid(pid_, &status_, WNOHANG) == pid_) ended_ = true;
            else std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        if (!ended_) return std::nullopt;
        return wait();
    }

    Ended wait() {
        if (!ended_) {
            ::waitpid(pid_, &status_, 0);
            ended_ = true;
        }
        Ended e;
        if (WIFEXITED(status_)) e.exitCode = WEXITSTATUS(status_);
        if (WIFSIGNALED(status_)) e.signal = WTERMSIG(status_);
        e.output = slurp(log_);
        return e;
    }

private:
    fs::path log_;
    pid_t pid_ = -1;
    bool ended_ = false;
    int status_ = 0;
};

// Runs the binary to its end.
inline Ended runVplpool(const std::vector<std::string>& args, const fs::path& logPath, const ChildOptions& options = {}) {
    Child c(args, logPath, options);
    return c.wait();
}

// `vplpool ARGS` run to its end through the shell (so ARGS is split by it, and
// may redirect), in folder `cwd` when given: the exit code (-1 when a signal
// ended it) and stdout + stderr.
struct Result {
    int code;
    std::string output;
};

inline Result run(const std::string& args, const fs::path& cwd = {}) {
    const std::string cd = cwd.empty() ? "" : "cd '" + cwd.string() + "' && ";
    const std::string cmd = cd + binaryPath() + " " + args + " 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return {-1, "popen failed"};
    std::string out;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int status = ::pclose(p);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Splits "a b c" at spaces (arguments in these tests hold none).
inline std::vector<std::string> words(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream in(s);
    for (std::string w; in >> w;) out.push_back(w);
    return out;
}

inline std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

// Files in `dir` whose names contain `part`.
inline std::vector<std::string> filesContaining(const fs::path& dir, const std::string& part) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(part) != std::string::npos) out.push_back(e.path().filename().string());
    return out;
}

// The frame PNGs (frame_*.png) in dir: not contact_sheet.png or a check's diff images.
inline std::vector<std::string> framePngs(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& name : filesContaining(dir, ".png"))
        if (name.rfind("frame_", 0) == 0 && name.find("_diff") == std::string::npos &&
            name.find("_heat") == std::string::npos)
            out.push_back(name);
    return out;
}

// stats.csv without the timing columns (frame_ms and ms_*), which differ run to run,
// and passes_run / passes_reused, which --resume does not compare either.
inline std::string statsWithoutTimes(const fs::path& csv) {
    std::stringstream in(slurp(csv)), out;
    std::string line;
    std::vector<bool> keep;
    while (std::getline(in, line)) {
        std::stringstream cells(line);
        std::string cell;
        int i = 0;
        const bool header = keep.empty();
        while (std::getline(cells, cell, ',')) {
            // How a frame was computed (passes run or kept) is no more compared than its timings.
            if (header)
                keep.push_back(cell != "frame_ms" && cell.rfind("ms_", 0) != 0 && cell != "passes_run" &&
                               cell != "passes_reused");
            if (i < int(keep.size()) && keep[i]) out << cell << ',';
            ++i;
        }
        out << '\n';
    }
    return out.str();
}

inline std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

// A PNG is whole when it starts with the signature and ends with the IEND chunk.
inline bool isWholePng(const fs::path& p) {
    const std::string b = slurp(p);
    static const std::string sig = "\x89PNG\r\n\x1a\n";
    static const std::string iend("IEND\xae\x42\x60\x82", 8);
    return b.size() > sig.size() + iend.size() && b.compare(0, sig.size(), sig) == 0 &&
           b.compare(b.size() - iend.size(), iend.size(), iend) == 0;
}

// The value of a top-level "key": value in run.json, as text ("\"complete\"", "3").
inline std::string runJsonValue(const fs::path& runJson, const std::string& key) {
    const std::string text = slurp(runJson);
    const auto at = text.find("\n  \"" + key + "\": ");
    if (at == std::string::npos) return "";
    const auto start = at + key.size() + 7;
    const auto end = text.find_first_of(",\n", start);
    return text.substr(start, end - start);
}

}  // namespace vpltest
