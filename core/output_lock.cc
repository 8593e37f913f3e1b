#include "core/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.h"

namespace stowsim {
namespace {

/// What a lock file says of its holder.
struct Holder {
  bool known = false;  ///< the file held a line "<host> <pid> <command>"
  std::string host;
  long pid = 0;
  std::string command;
};

Holder ReadHolder(int fd) {
  std::string text(512, '\0');
  const ssize_t n = pread(fd, text.data(), text.size(), 0);
  Holder holder;
  if (n <= 0) return holder;
  text.resize(static_cast<size_t>(n));
  std::istringstream line(text.substr(0, text.find('\n')));
  holder.known = static_cast<bool>(line >> holder.host >> holder.pid);
  std::getline(line >> std::ws, holder.command);
  return holder;
}

std::string Describe(const Holder& holder) {
  if (!holder.known) return "another process (the lock file names none)";
  std::string text = "pid " + std::to_string(holder.pid) + " on " + holder.host;
  if (!holder.command.empty()) text += " (`stowsim " + holder.command + "`)";
  return text;
}

[[noreturn]] void Fail(const std::string& what, const std::string& path) {
  throw std::runtime_error("cannot " + what + " " + path + ": " + std::strerror(errno));
}

/// True when `fd` is still the file at `path` (its holder did not remove it
/// between our open and our flock).
bool SameFile(int fd, const std::string& path) {
  struct stat held {
  }, now{};
  return fstat(fd, &held) == 0 && stat(path.c_str(), &now) == 0 && held.st_dev == now.st_dev &&
         held.st_ino == now.st_ino;
}

}  // namespace

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "unknown-host";
  return name;
}

OutputLock::OutputLock(const std::string& dir, const std::string& command, const std::string& name)
    : path_(dir + "/" + name) {
  std::filesystem::create_directories(dir);
  const std::string host = HostName();
  for (int attempt = 0;; ++attempt) {
    const int fd = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) Fail("create the lock file", path_);
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const Holder holder = ReadHolder(fd);
      close(fd);
      errno = error;
      if (error != EWOULDBLOCK) Fail("lock", path_);
      throw OutputLockHeld(path_ + ": held by " + Describe(holder) + ": another run writes into " +
                           dir + "; wait for it to finish, or use another folder");
    }
    if (!SameFile(fd, path_)) {  // released and removed meanwhile: lock the new one
      close(fd);
      if (attempt < 100) continue;
      throw std::runtime_error("cannot lock " + path_ + ": it keeps being replaced");
    }
    const Holder holder = ReadHolder(fd);
    if (holder.known && holder.host != host) {
      close(fd);
      throw OutputLockHeld(path_ + ": held by " + Describe(holder) +
                           ", another host: that run may still write into " + dir +
                           "; remove the file once it is over");
    }
    if (holder.known && holder.pid != static_cast<long>(getpid())) {
      std::fprintf(stderr,
                   "note: %s was left by pid %ld (`stowsim %s`), which is gone; taken over\n",
                   path_.c_str(), holder.pid, holder.command.c_str());
    }
    const std::string line = host + " " + std::to_string(getpid()) + " " + command + "\n";
    if (ftruncate(fd, 0) != 0 ||
        pwrite(fd, line.data(), line.size(), 0) != static_cast<ssize_t>(line.size())) {
      // Held, so no one else uses the file: removed, so that a full disk
      // leaves no lock behind.
      const int error = errno;
      unlink(path_.c_str());
      close(fd);
      errno = error;
      ThrowCannotWrite(path_);
    }
    fd_ = fd;
    return;
  }
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  unlink(path_.c_str());  // before the flock goes, so no one takes a file being removed
  close(fd_);
}

}  // namespace stowsim
