// A library the farm merge's kill test preloads (LD_PRELOAD) into vplpool: it
// counts the calls that change the file system (rename, link, unlink, remove,
// rmdir, mkdir, and the symlink/at forms) and ends the process with SIGKILL
// just before the N-th one ($VPLPOOL_KILL_AT_CALL=N), so that a test can stop
// a merge between every two of its steps, deterministically, instead of at
// random times that mostly fall in the program's start. With
// $VPLPOOL_CALL_LOG=FILE it appends "CALL PATH" per call there, so the test
// knows the steps before it kills.
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace {

std::atomic<long> g_calls{0};

template <class F>
F real(const char* name) {
    return reinterpret_cast<F>(::dlsym(RTLD_NEXT, name));
}

// Counts one call, logs it, and ends the process when it is the one to stop before.
void step(const char* call, const char* path) {
    static const long killAt = [] {
        const char* v = std::getenv("VPLPOOL_KILL_AT_CALL");
        return v ? std::atol(v) : 0L;
    }();
    static const char* log = std::getenv("VPLPOOL_CALL_LOG");
    const long n = ++g_calls;
    if (log) {
        char line[4200];
        const int len = std::snprintf(line, sizeof line, "%s %s\n", call, path ? path : "");
        const int fd = ::open(log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
        if (fd >= 0 && len > 0) {
            (void)!::write(fd, line, std::size_t(len) < sizeof line ? std::size_t(len) : sizeof line - 1);
        }
        if (fd >= 0) ::close(fd);
    }
    if (killAt > 0 && n == killAt) ::raise(SIGKILL);
}

}  // namespace

extern "C" {

int rename(const char* from, const char* to) {
    step("rename", to);
    return real<int (*)(const char*, const char*)>("rename")(from, to);
}
int renameat(int a, const char* from, int b, const char* to) {
    step("rename", to);
    return real<int (*)(int, const char*, int, const char*)>("renameat")(a, from, b, to);
}
int link(const char* from, const char* to) {
    step("link", to);
    return real<int (*)(const char*, const char*)>("link")(from, to);
}
int linkat(int a, const char* from, int b, const char* to, int flags) {
    step("link", to);
    return real<int (*)(int, const char*, int, const char*, int)>("linkat")(a, from, b, to, flags);
}
int unlink(const char* path) {
    step("unlink", path);
    return real<int (*)(const char*)>("unlink")(path);
}
int unlinkat(int dir, const char* path, int flags) {
    step("unlink", path);
    return real<int (*)(int, const char*, int)>("unlinkat")(dir, path, flags);
}
int remove(const char* path) {
    step("unlink", path);
    return real<int (*)(const char*)>("remove")(path);
}
int rmdir(const char* path) {
    step("rmdir", path);
    return real<int (*)(const char*)>("rmdir")(path);
}
int mkdir(const char* path, mode_t mode) {
    step("mkdir", path);
    return real<int (*)(const char*, mode_t)>("mkdir")(path, mode);
}

}  // extern "C"
