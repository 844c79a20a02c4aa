// GPIO output lines (a panel's D/C, reset and backlight), behind a small interface so the panel driver can be tested
// with recording lines and so another libgpiod API could be bound here without touching its users.
//
// The binding is libgpiod 1.6 (Debian 12); every libgpiod call is in gpio.cpp. libgpiod 2 changed the API (chips by
// path, line requests built from settings objects), so a binding for it would be a second gpio.cpp chosen by CMake
// from the pkg-config version.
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
// destroyed; they keep the chip open, so they may outlive the GpioChip object. Failures throw DisplayError naming the
// chip and what to do (no such chip, permission, no such line, line in use by another consumer).
class GpioChip {
 public:
  explicit GpioChip(const std::string& name, std::string consumer = "fixel-run");
  ~GpioChip();
  GpioChip(const GpioChip&) = delete;
  GpioChip& operator=(const GpioChip&) = delete;

  std::unique_ptr<OutputLine> request_output(unsigned line, bool initial);

  struct Handle;  // the open chip (gpio.cpp)

 private:
  std::shared_ptr<Handle> chip_;
  std::string consumer_;
};

}  // namespace fixel::platform
