// SPDX-License-Identifier: MIT
// GPIO output lines (a panel's D/C, reset and backlight), behind a small interface so the panel driver can be tested
// with recording lines, and so that both libgpiod APIs are bound here (below) without touching its users.
//
// Two bindings, one compiled (platform/CMakeLists.txt picks it from libgpiod's pkg-config version): gpio_v1.cpp for
// libgpiod 1.6 (Debian 12), gpio_v2.cpp for libgpiod 2 (Debian 13, Raspberry Pi OS), whose API is another (chips by
// path, line requests built from settings objects). Every libgpiod call is in those two; every message they give is
// in gpio_errors.cpp, so both read alike.
#pragma once
#include <memory>
#include <string>

namespace fixel::platform {

class OutputLine {
 public:
  virtual ~OutputLine() = default;
  virtual void set(bool high) = 0;
};

// A GPIO chip: "gpiochip0", "0" or "/dev/gpiochip0". Lines requested from it are released when their OutputLine is
// destroyed; they may outlive the GpioChip object. Failures throw DisplayError naming the
// chip and what to do (no such chip, permission, no such line, line in use by another consumer).
class GpioChip {
 public:
  explicit GpioChip(const std::string& name, std::string consumer = "fixel-run");
  ~GpioChip();
  GpioChip(const GpioChip&) = delete;
  GpioChip& operator=(const GpioChip&) = delete;

  std::unique_ptr<OutputLine> request_output(unsigned line, bool initial);

  struct Handle;  // the open chip (gpio_v1.cpp, gpio_v2.cpp)

 private:
  std::shared_ptr<Handle> chip_;
  std::string consumer_;
};

}  // namespace fixel::platform
