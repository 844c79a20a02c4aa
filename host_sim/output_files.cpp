// SPDX-License-Identifier: MIT
// Output sets: targets checked, temporaries created exclusively under random names, renamed together.
#include "output_files.h"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "tool_error.h"

namespace fixel::host {

namespace {

// Every temporary staged and neither renamed nor removed yet: what the signal handlers remove. Changed only while
// the cleanup signals are held back (SignalHold), so a handler never sees it half-changed; fixel-sim has one thread.
std::list<std::string> g_temporaries;

constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

sigset_t cleanup_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (const int s : kCleanupSignals) sigaddset(&set, s);
  return set;
}

// Holds the cleanup signals back for its lifetime; a signal that arrives meanwhile is delivered at the end.
class SignalHold {
 public:
  SignalHold() {
    const sigset_t set = cleanup_signals();
    pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalHold() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalHold(const SignalHold&) = delete;
  SignalHold& operator=(const SignalHold&) = delete;

 private:
  sigset_t old_{};
};

extern "C" void remove_temporaries_and_reraise(int signal) {
  for (const std::string& temporary : g_temporaries) unlink(temporary.c_str());
  raise(signal);  // SA_RESETHAND restored the default action: the process ends as the signal would have ended it
}

std::string error_text(int error) { return std::strerror(error); }

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "of an unknown kind";
}

struct Target {
  std::string file;   // what is replaced
  bool exists = false;
  mode_t mode = 0;
};

// Where path's bytes go (path, or the regular file a symbolic link there points to), refusing anything else.
Target resolve_target(const std::string& path) {
  struct stat status {};
  if (lstat(path.c_str(), &status) != 0) {
    if (errno == ENOENT) return {path, false, 0};
    fail(path, error_text(errno));
  }
  Target target{path, true, status.st_mode};
  if (S_ISLNK(status.st_mode)) {
    char resolved[PATH_MAX];
    if (realpath(path.c_str(), resolved) == nullptr)
      fail(path, errno == ENOENT   ? "is a symbolic link to a missing file; not followed"
                 : errno == ELOOP ? "is a loop of symbolic links"
                                  : "cannot follow the symbolic link: " + error_text(errno));
    target.file = resolved;
    if (lstat(resolved, &status) != 0) fail(path, "cannot follow the symbolic link: " + error_text(errno));
    target.mode = status.st_mode;
  }
  if (!S_ISREG(target.mode))
    fail(path, (target.file == path ? "is " : "links to " + target.file + ", ") + kind_of(target.mode) +
                   ", not a regular file; not replaced");
  return target;
}

// "<folder>/<name>.<16 random hex digits>.tmp" beside the target, the name shortened so the whole stays a legal
// file name.
std::string temporary_name(const std::string& path, const std::string& target) {
  uint64_t random = 0;
  if (getrandom(&random, sizeof random, 0) != sizeof random)
    fail(path, "no random name for a temporary file: " + error_text(errno));
  const size_t slash = target.rfind('/');
  const size_t name_at = slash == std::string::npos ? 0 : slash + 1;
  char suffix[24];
  std::snprintf(suffix, sizeof suffix, ".%016llx.tmp", static_cast<unsigned long long>(random));
  return target.substr(0, name_at) + target.substr(name_at, 200) + suffix;
}

// 0, or the errno of the failed write.
int write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : EIO;
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return 0;
}

}  // namespace

OutputSet::~OutputSet() {
  for (Staged& s : staged_) remove_temporary(s);
}

void OutputSet::remove_temporary(Staged& s) {
  if (s.temporary == g_temporaries.end()) return;
  const SignalHold hold;
  unlink(s.temporary->c_str());
  g_temporaries.erase(s.temporary);
  s.temporary = g_temporaries.end();
}

int OutputSet::create_temporary(Staged& s) {
  // O_EXCL: never opened through a file or link planted at the name; another name is tried if one is taken.
  for (int attempt = 0; attempt < 16; ++attempt) {
    std::string name = temporary_name(s.path, s.target);
    const SignalHold hold;
    s.temporary = g_temporaries.insert(g_temporaries.end(), std::move(name));
    const int fd = open(s.temporary->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    const int error = errno;
    g_temporaries.erase(s.temporary);
    s.temporary = g_temporaries.end();
    if (error != EEXIST) fail(s.path, "cannot create a temporary file beside it: " + error_text(error));
  }
  fail(s.path, "cannot create a temporary file beside it: every name tried exists");
}

void OutputSet::stage(const std::string& path, std::string_view bytes) {
  const Target target = resolve_target(path);
  staged_.push_back({path, target.file, g_temporaries.end()});
  Staged& s = staged_.back();
  try {
    const int fd = create_temporary(s);
    int error = write_all(fd, bytes);
    // An existing file keeps its permission bits; a new one has 0666 less the umask, as any new file.
    if (error == 0 && target.exists && fchmod(fd, target.mode & 0777) != 0) error = errno;
    if (error == 0 && fsync(fd) != 0) error = errno;  // on disk before the rename makes it the target
    if (close(fd) != 0 && error == 0) error = errno;
    if (error != 0) fail(path, "cannot write: " + error_text(error));
  } catch (...) {
    remove_temporary(s);
    staged_.pop_back();
    throw;
  }
}

void OutputSet::commit() {
  // Held back for the whole renaming: a signal comes after it, when every file is in place. A rename can still fail
  // after every check passed (another process changing the folder meanwhile), leaving the files before it renamed.
  const SignalHold hold;
  for (const Staged& s : staged_)
    if (resolve_target(s.path).file != s.target) fail(s.path, "changed while it was written; not replaced");
  for (Staged& s : staged_) {
    if (std::rename(s.temporary->c_str(), s.target.c_str()) != 0)
      fail(s.path, "cannot rename the temporary file into place: " + error_text(errno));
    g_temporaries.erase(s.temporary);
    s.temporary = g_temporaries.end();
  }
  staged_.clear();
}

void write_file(const std::string& path, std::string_view bytes) {
  OutputSet set;
  set.stage(path, bytes);
  set.commit();
}

void install_output_signal_cleanup() {
  struct sigaction action {};
  action.sa_handler = remove_temporaries_and_reraise;
  action.sa_flags = static_cast<int>(SA_RESETHAND);  // 0x80000000 in an int field
  action.sa_mask = cleanup_signals();
  for (const int s : kCleanupSignals) {
    struct sigaction old {};
    if (sigaction(s, nullptr, &old) == 0 && old.sa_handler != SIG_IGN) sigaction(s, &action, nullptr);
  }
  std::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace fixel::host
