// SPDX-License-Identifier: MIT
// Console graphics mode: switches the Linux virtual console to KD_GRAPHICS while frames are on the framebuffer, so
// the text console's cursor and messages do not draw over them, and switches it back on every way out.
//
// Restoring must also happen on fixel-run's stop signals (run_loop.h), or the console stays dead; restore_now() is
// async-signal-safe for a signal handler to call. The mode to restore is therefore kept in one process-wide static
// (console.cpp), beside run_loop.cpp's stop flag the only such state in the hosted layer: a signal handler can reach
// nothing else. One ConsoleGraphicsMode at a time.
#pragma once
#include <string>

namespace fixel::platform {

// The console operations, behind a seam so tests can check the sequence of mode changes. 0 or −errno.
class ConsoleDevice {
 public:
  virtual ~ConsoleDevice() = default;
  virtual int open(const std::string& path) = 0;  // a handle >= 0
  virtual int get_mode(int handle, int& mode) = 0;  // KDGETMODE
  virtual int set_mode(int handle, int mode) = 0;   // KDSETMODE; must be async-signal-safe
  virtual void close(int handle) = 0;
};

// The real console: open(2) write-only (enough for the ioctls, and all the 'tty' group may do on /dev/tty0), ioctl(2).
class SystemConsoleDevice final : public ConsoleDevice {
 public:
  int open(const std::string& path) override;
  int get_mode(int handle, int& mode) override;
  int set_mode(int handle, int mode) override;
  void close(int handle) override;
};
ConsoleDevice& system_console_device();

class ConsoleGraphicsMode {
 public:
  // Tries `tty`, then /dev/tty (the controlling terminal). Never throws for a console it cannot switch: active() is
  // false and warning() says why, for the caller to print before carrying on.
  explicit ConsoleGraphicsMode(const std::string& tty = "/dev/tty0", ConsoleDevice& device = system_console_device());
  ~ConsoleGraphicsMode();  // restores the mode found
  ConsoleGraphicsMode(const ConsoleGraphicsMode&) = delete;
  ConsoleGraphicsMode& operator=(const ConsoleGraphicsMode&) = delete;

  bool active() const { return handle_ >= 0; }
  const std::string& warning() const { return warning_; }

  // Puts the console back in the mode it was found in, at most once; async-signal-safe.
  static void restore_now();

 private:
  std::string switch_to_graphics(const std::string& path);  // "" on success, else what went wrong

  ConsoleDevice& device_;
  int handle_ = -1;
  std::string warning_;
};

}  // namespace fixel::platform
