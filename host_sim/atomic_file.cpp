// Atomic output files: a temporary file beside the target, written whole, then renamed over it.
#include "atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "tool_error.h"

namespace fixel::host {

void write_file_atomic(const std::string& path, const std::string& data) {
  // The temporary name is unique to this process; 0666 lets the umask decide the permissions as for any file.
  const std::string temp = path + ".tmp-" + std::to_string(getpid());
  const int fd = open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail(path, std::string("cannot create a temporary file: ") + std::strerror(errno));
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const int saved = errno;
  const bool closed = close(fd) == 0;
  if (done != data.size() || !closed || std::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = done != data.size() ? saved : errno;
    unlink(temp.c_str());
    fail(path, std::string("cannot write: ") + std::strerror(error));
  }
}

}  // namespace fixel::host
