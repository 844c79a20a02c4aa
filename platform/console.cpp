// SPDX-License-Identifier: MIT
// Console graphics mode: KDGETMODE, KDSETMODE KD_GRAPHICS, and the restore a signal handler can run.
#include "console.h"

#include <fcntl.h>
#include <linux/kd.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace fixel::platform {

namespace {

// The process-wide state restore_now() needs (see console.h): written before `armed` is set, read only after it is
// taken back, so a handler interrupting the constructor sees either nothing or the whole of it.
struct SavedMode {
  ConsoleDevice* device = nullptr;
  int handle = -1;
  int mode = KD_TEXT;
};
SavedMode saved;
std::atomic<bool> armed{false};
static_assert(std::atomic<bool>::is_always_lock_free, "restore_now() must not take a lock");

int result(int r) { return r < 0 ? -errno : r; }

}  // namespace

int SystemConsoleDevice::open(const std::string& path) {
  return result(::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC));
}

int SystemConsoleDevice::get_mode(int handle, int& mode) { return result(::ioctl(handle, KDGETMODE, &mode)); }

int SystemConsoleDevice::set_mode(int handle, int mode) {
  return result(::ioctl(handle, KDSETMODE, static_cast<unsigned long>(mode)));
}

void SystemConsoleDevice::close(int handle) { ::close(handle); }

ConsoleDevice& system_console_device() {
  static SystemConsoleDevice device;
  return device;
}

ConsoleGraphicsMode::ConsoleGraphicsMode(const std::string& tty, ConsoleDevice& device) : device_(device) {
  if (armed.load()) {
    warning_ = tty + ": the console is already in graphics mode for this program";
    return;
  }
  const std::string fallback = "/dev/tty";
  std::string problems;
  for (const std::string* path : {&tty, &fallback}) {
    if (path == &fallback && tty == fallback) break;
    const std::string problem = switch_to_graphics(*path);
    if (problem.empty()) return;
    problems += (problems.empty() ? "" : "; ") + problem;
  }
  warning_ = problems +
             "; the text console stays on and may draw over the frames (run on a virtual console, as root or in the "
             "'tty' group)";
}

std::string ConsoleGraphicsMode::switch_to_graphics(const std::string& path) {
  const int handle = device_.open(path);
  if (handle < 0) return path + ": " + std::strerror(-handle);
  int mode = KD_TEXT;
  if (const int r = device_.get_mode(handle, mode); r != 0) {
    device_.close(handle);
    return path + ": not a virtual console (KDGETMODE: " + std::strerror(-r) + ")";
  }
  // Armed before the switch, so a signal arriving in between still restores (a no-op if the switch never happened).
  saved = {&device_, handle, mode};
  armed.store(true);
  if (const int r = device_.set_mode(handle, KD_GRAPHICS); r != 0) {
    armed.store(false);
    device_.close(handle);
    return path + ": KDSETMODE: " + std::strerror(-r);
  }
  handle_ = handle;
  return {};
}

ConsoleGraphicsMode::~ConsoleGraphicsMode() {
  if (handle_ < 0) return;
  restore_now();
  device_.close(handle_);
}

void ConsoleGraphicsMode::restore_now() {
  if (armed.exchange(false)) saved.device->set_mode(saved.handle, saved.mode);
}

}  // namespace fixel::platform
