// A fault shim for the kill sweep (tests/faults/kill_sweep_test.cc): a shared
// library the tests put in front of libc with LD_PRELOAD when they run the
// stowsim program. It is never linked into stowsim. It sees the calls by which
// a process changes files: write, pwrite, writev and pwritev on a regular file,
// and rename. Those are the points where what a process leaves on disk can
// change, so "killed at the n-th" enumerates every state a kill can leave.
// STOWSIM_FAULT says what it does with them:
//   count:PATH  counts them and writes the count to PATH when the process exits;
//   kill:N      the process kills itself (SIGKILL) at the N-th (1-based), before
//               it runs;
//   enospc:N    the N-th write and every later one fail with ENOSPC, as on a full
//               disk (renames go through; they need no space).
// Unset, or anything else, it passes every call through. Writes to pipes and
// terminals (progress, messages) are never counted. Linked into a test
// program instead (tests/faults/kill_points_test.cc, which the sanitizer job
// runs), it is set by stowsim_fault_shim_set (fault_shim.h) in a forked child.
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

enum class Mode { kOff, kCount, kKill, kEnospc };

/// Trivially destructible: the count is written after static destructors ran.
struct Config {
  Mode mode = Mode::kOff;
  long long n = 0;
  char count_path[4096] = {};
};

Config Parse(const char* spec) {
  Config c;
  if (spec == nullptr) return c;
  const std::string s(spec);
  if (s.rfind("count:", 0) == 0) {
    c.mode = Mode::kCount;
    std::snprintf(c.count_path, sizeof c.count_path, "%s", s.c_str() + 6);
  } else if (s.rfind("kill:", 0) == 0) {
    c.mode = Mode::kKill;
    c.n = std::atoll(s.c_str() + 5);
  } else if (s.rfind("enospc:", 0) == 0) {
    c.mode = Mode::kEnospc;
    c.n = std::atoll(s.c_str() + 7);
  }
  return c;
}

Config& Settings() {
  static Config config = Parse(std::getenv("STOWSIM_FAULT"));
  return config;
}

std::atomic<long long> events{0};

template <typename F>
F Next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

bool IsRegularFile(int fd) {
  struct stat st;
  return fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

/// Counts one call that changes a file; false when it must fail with ENOSPC.
bool Passes(bool is_write) {
  const Config& c = Settings();
  const long long n = ++events;
  if (c.mode == Mode::kKill && n == c.n) kill(getpid(), SIGKILL);
  return !(is_write && c.mode == Mode::kEnospc && n >= c.n);
}

/// Whether a write to `fd` is one of the counted calls and must fail.
bool WriteFails(int fd) {
  if (Settings().mode == Mode::kOff || !IsRegularFile(fd)) return false;
  if (Passes(true)) return false;
  errno = ENOSPC;
  return true;
}

void CountRename() {
  if (Settings().mode != Mode::kOff) Passes(false);
}

/// count:PATH writes the count when the process exits normally.
__attribute__((destructor)) void WriteCount() {
  const Config& c = Settings();
  if (c.mode != Mode::kCount) return;
  char text[32];
  const int length = std::snprintf(text, sizeof text, "%lld\n", events.load());
  const int fd = open(c.count_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  static auto real = Next<ssize_t (*)(int, const void*, size_t)>("write");
  (void)!real(fd, text, static_cast<size_t>(length));
  close(fd);
}

}  // namespace

extern "C" {

void stowsim_fault_shim_set(const char* spec) {
  Settings() = Parse(spec);
  events = 0;
}

ssize_t write(int fd, const void* buf, size_t count) {
  static auto real = Next<ssize_t (*)(int, const void*, size_t)>("write");
  return WriteFails(fd) ? -1 : real(fd, buf, count);
}

ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  static auto real = Next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  return WriteFails(fd) ? -1 : real(fd, buf, count, offset);
}

ssize_t pwrite64(int fd, const void* buf, size_t count, off64_t offset) {
  static auto real = Next<ssize_t (*)(int, const void*, size_t, off64_t)>("pwrite64");
  return WriteFails(fd) ? -1 : real(fd, buf, count, offset);
}

ssize_t writev(int fd, const struct iovec* iov, int iovcnt) {
  static auto real = Next<ssize_t (*)(int, const struct iovec*, int)>("writev");
  return WriteFails(fd) ? -1 : real(fd, iov, iovcnt);
}

ssize_t pwritev(int fd, const struct iovec* iov, int iovcnt, off_t offset) {
  static auto real = Next<ssize_t (*)(int, const struct iovec*, int, off_t)>("pwritev");
  return WriteFails(fd) ? -1 : real(fd, iov, iovcnt, offset);
}

int rename(const char* from, const char* to) {
  static auto real = Next<int (*)(const char*, const char*)>("rename");
  CountRename();
  return real(from, to);
}

int renameat(int from_dir, const char* from, int to_dir, const char* to) {
  static auto real = Next<int (*)(int, const char*, int, const char*)>("renameat");
  CountRename();
  return real(from_dir, from, to_dir, to);
}

}  // extern "C"
