// Batches of configs and the SIGINT/SIGTERM handling of the commands that
// write frame sequences (render, reference): see commands.h.
#include "cli/commands.h"

#include "io/atomic_file.h"
#include "io/folder_rules.h"
#include "io/run_folder.h"
#include "io/scene_source.h"

#include "pipeline/render_limits.h"
#include "pipeline/sequence.h"
#include "pipeline/text.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace vpl::cli {

namespace {

// The signal that stopped the run, written by the handler; 0 while none.
std::atomic<int> g_stopSignal{0};
static_assert(std::atomic<int>::is_always_lock_free, "read and written in a signal handler");
struct sigaction g_previousInt, g_previousTerm;
bool g_installedInt = false, g_installedTerm = false;
bool g_stderrIsTty = false;

void onStopSignal(int sig) {
    int none = 0;
    if (g_stopSignal.compare_exchange_strong(none, sig)) {
        // On a terminal the progress bar holds the line: start a new one.
        static const char msg[] = "\nvplpool: stopping after this frame (interrupt again to stop now)\n";
        const int skip = g_stderrIsTty ? 0 : 1;
        [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg + skip, sizeof msg - 1 - skip);
        return;
    }
    // A second signal: no half-written file may stay behind, then end as the signal would.
    removeTemporaryFilesNow();
    ::signal(sig, SIG_DFL);
    ::raise(sig);  // delivered (and fatal) as soon as this handler returns
}

bool install(int sig, struct sigaction& previous) {
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    if (::sigaction(sig, nullptr, &previous) != 0 || previous.sa_handler == SIG_IGN) return false;
    return ::sigaction(sig, &sa, nullptr) == 0;
}

}  // namespace

SignalStop::SignalStop() {
    g_stopSignal.store(0);
    g_stderrIsTty = ::isatty(STDERR_FILENO);
    g_installedInt = install(SIGINT, g_previousInt);
    g_installedTerm = install(SIGTERM, g_previousTerm);
}

SignalStop::~SignalStop() {
    if (g_installedInt) ::sigaction(SIGINT, &g_previousInt, nullptr);
    if (g_installedTerm) ::sigaction(SIGTERM, &g_previousTerm, nullptr);
    g_installedInt = g_installedTerm = false;
}

bool SignalStop::stopRequested() { return g_stopSignal.load() != 0; }
int SignalStop::signal() { return g_stopSignal.load(); }

int SignalStop::endBySignal(int sig) {
    std::fflush(stdout);
    std::fflush(stderr);
    ::signal(sig, SIG_DFL);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, sig);
    ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    ::raise(sig);
    return 128 + sig;
}

namespace {

namespace fs = std::filesystem;

// The PID a lock file holds, for messages; "unknown" when it holds none.
std::string lockHolder(int fd) {
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    std::string pid = n > 0 ? std::string(buf, size_t(n)) : "";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) pid = "unknown";
    return pid;
}

InputError folderInUse(const std::string& folder, const SourceLoc& where, const std::string& pid) {
    return InputError(where, "output folder " + folder + " is in use by another vplpool process (pid " + pid +
                                 ", holding " + kOutputLockName + "); two runs into one folder would mix their "
                                 "frames: wait for it to end, or give this run another folder");
}

// Takes the folder's lock for as long as the returned descriptor stays open;
// throws InputError at `where` naming the PID of the process holding it.
int lockFolder(const std::string& folder, const SourceLoc& where) {
    const std::string path = folder + "/" + kOutputLockName;
    // O_NOFOLLOW: a symbolic link planted under the lock's name is not followed to truncate its target.
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) throw RuntimeFailure("cannot open the lock file '" + path + "': " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const std::string pid = lockHolder(fd);
        ::close(fd);
        if (err != EWOULDBLOCK) throw RuntimeFailure("cannot lock '" + path + "': " + std::strerror(err));
        throw folderInUse(folder, where, pid);
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
        // The lock holds without the PID; only the message of a refused second writer lacks it.
    }
    return fd;
}

}  // namespace

std::optional<std::string> folderLockHolder(const std::string& folder) {
    const std::string path = folder + "/" + kOutputLockName;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) return std::nullopt;  // no lock file: nobody writes there
    std::optional<std::string> holder;
    // Shared: it conflicts with a writer's exclusive lock, and is let go at once.
    if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
        if (errno == EWOULDBLOCK) holder = lockHolder(fd);
    } else {
        ::flock(fd, LOCK_UN);
    }
    ::close(fd);
    return holder;
}

OutputFolders::~OutputFolders() {
    for (const int fd : locks_) ::close(fd);  // the lock files stay: deleting one would race a waiting writer
}

void OutputFolders::check(const Config& cfg, const std::vector<std::string>& sceneFiles,
                          const std::vector<FolderUse>& apart) const {
    const OutputSettings& output = cfg.output;
    const std::string folder = canonicalFolder(output.folder).string();
    if (const auto at = owners_.find(folder); at != owners_.end())
        throw InputError(output.folderWhere, "output folder " + folder + " is where " + at->second +
                                                 ", earlier in this batch, writes its frames; this config would "
                                                 "overwrite them: give it an output.folder of its own");
    checkFolderToWrite(FolderUse{output.folder, output.folderWhere, "output folder"}, sceneFiles,
                       "the scene " + cfg.scenePath + " reads", apart);
    // Another process writing there is found before this one spends time on a probe or metering.
    if (const auto pid = folderLockHolder(output.folder)) throw folderInUse(folder, output.folderWhere, *pid);
}

void OutputFolders::open(const Config& cfg, const std::string& configPath, const std::vector<std::string>& sceneFiles,
                         const std::vector<FolderUse>& apart) {
    check(cfg, sceneFiles, apart);
    const OutputSettings& output = cfg.output;
    const std::string folder = canonicalFolder(output.folder).string();
    ensureWritableFolder(output.folder);
    locks_.push_back(lockFolder(output.folder, output.folderWhere));
    owners_.emplace(folder, configPath.empty() ? "the default config" : configPath);
    const auto ours = [&](const std::string& target) { return isOwnOutputName(output, target); };
    if (const int stale = removeStaleTemporaryFiles(output.folder, ours))
        std::fprintf(stderr, "vplpool: removed %d temporary file(s) that a killed run left in %s\n", stale,
                     output.folder.c_str());
    const auto others = framesOfOtherRuns(output.folder, output, cfg.frames);
    if (!others.empty())
        std::fprintf(stderr,
                     "vplpool: warning: %s holds %zu frame file(s) of an earlier run that this run does not write "
                     "(%s%s); they stay, but run.json and the statistics describe this run alone\n",
                     output.folder.c_str(), others.size(), others.front().c_str(),
                     others.size() > 1 ? (" ... " + others.back()).c_str() : "");
}

const char* signalName(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

int runBatch(const std::vector<std::string>& configs, const char* what,
             const std::function<RunOutcome(const std::string& configPath)>& one) {
    const std::vector<std::string> paths = configs.empty() ? std::vector<std::string>{""} : configs;
    const auto start = std::chrono::steady_clock::now();
    int stopSignal = 0;
    {
        const SignalStop signals;
        std::vector<std::string> failures, notStarted;
        bool anyRuntimeFailure = false;
        std::string stoppedIn;
        int finished = 0, checksFailed = 0;
        long long frames = 0;
        for (const auto& path : paths) {
            const std::string name = path.empty() ? std::string("(default config)") : path;
            if (SignalStop::stopRequested()) {
                notStarted.push_back(name);
                continue;
            }
            try {
                const RunOutcome outcome = one(path);
                frames += outcome.framesWritten;
                if (!outcome.checkPassed) ++checksFailed;
                if (outcome.finished) ++finished;
                else stoppedIn = name;
            } catch (const InputError& e) {
                if (paths.size() == 1) throw;
                failures.push_back(printableText(e.what()));
                std::fprintf(stderr, "vplpool: error: %s\n", failures.back().c_str());
            } catch (const RuntimeFailure& e) {
                if (paths.size() == 1) throw;
                failures.push_back(printableText(e.what()));
                std::fprintf(stderr, "vplpool: failed: %s\n", failures.back().c_str());
                anyRuntimeFailure = true;
            }
        }
        stopSignal = SignalStop::signal();
        if (paths.size() > 1) {
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::fprintf(stderr, "vplpool: batch of %zu %s in %.1f s: %d finished, %lld frame%s written\n", paths.size(),
                         what, seconds, finished, frames, frames == 1 ? "" : "s");
            if (stopSignal) {
                std::fprintf(stderr, "vplpool: batch interrupted by %s: %zu of %zu configs not started\n",
                             signalName(stopSignal), notStarted.size(), paths.size());
                if (!stoppedIn.empty()) std::fprintf(stderr, "  stopped early: %s\n", stoppedIn.c_str());
                for (const auto& n : notStarted) std::fprintf(stderr, "  not started: %s\n", n.c_str());
            }
            if (!failures.empty()) {
                std::fprintf(stderr, "vplpool: %zu of %zu %s failed:\n", failures.size(), paths.size(), what);
                for (const auto& f : failures) std::fprintf(stderr, "  %s\n", f.c_str());
            }
        }
        if (!stopSignal && !failures.empty()) return anyRuntimeFailure ? 1 : 2;
        if (!stopSignal && checksFailed) return kExitPastThreshold;
    }
    // The handlers are restored by now, so the signal ends the process as it would have.
    return stopSignal ? SignalStop::endBySignal(stopSignal) : 0;
}

std::optional<Scene> loadCheckedScene(const Config& cfg) {
    // Ranges from this many frames on take a noticeable time to check.
    constexpr int kFramesWorthSayingChecked = 200000;
    Scene scene = loadScene(cfg);
    // Pooled mode renders, and so checks, the frames a selection skips too, from the sequence's first.
    const int checked = framesCarryState(cfg.render.mode) ? cfg.frames.carriedSpanCount() : cfg.frames.count();
    if (checked >= kFramesWorthSayingChecked)
        std::fprintf(stderr, "vplpool: checking the %d frames before the first render (Ctrl-C stops)\n", checked);
    if (!validateConfigAgainstScene(scene, cfg, &SignalStop::stopRequested)) {
        std::fprintf(stderr, "vplpool: interrupted by %s while checking the %d frames, before writing anything\n",
                     signalName(SignalStop::signal()), checked);
        return std::nullopt;
    }
    for (const auto& w : scene.warnings)
        std::fprintf(stderr, "vplpool: warning: %s: %s\n", printableText(cfg.scenePath).c_str(), printableText(w).c_str());
    return scene;
}

std::optional<RenderInputs> loadRenderInputs(const Config& cfg) {
    std::optional<Scene> scene = loadCheckedScene(cfg);
    if (!scene) return std::nullopt;
    refuseVolumesOnGpu(cfg);
    checkRenderFits(cfg, DeviceLimits{});
    RenderInputs inputs{std::move(*scene), nullptr};
    if (!cfg.render.ocio.config.empty()) inputs.ocio = std::make_unique<OcioDisplay>(cfg.render.ocio);
    return inputs;
}

void refuseVolumesOnGpu(const Config& cfg) {
    if (cfg.volumes.size() <= 1) return;
    throw InputError(cfg.volumes[1].where,
                     "volumes: the GPU renderer renders one volume, this config has " +
                         std::to_string(cfg.volumes.size()) + "; `vplpool reference` renders them all "
                         "(docs/volumes.md)");
}

}  // namespace vpl::cli
