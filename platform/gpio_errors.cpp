// SPDX-License-Identifier: MIT
#include "gpio_errors.h"

#include <cerrno>
#include <cstring>

#include "display.h"

namespace fixel::platform::gpio_errors {

namespace {

bool permission_error(int err) { return err == EACCES || err == EPERM; }

const char* group_gpio_hint() {
  return "add the user to group gpio (sudo usermod -aG gpio $USER, then log in again)";
}

}  // namespace

std::string chip_path(const std::string& name) {
  if (!name.empty() && name.front() == '/') return name;
  if (!name.empty() && name.find_first_not_of("0123456789") == std::string::npos) return "/dev/gpiochip" + name;
  return "/dev/" + name;
}

std::string line_name(const std::string& chip, unsigned line) { return chip + ": line " + std::to_string(line); }

void chip_open_failed(const std::string& chip, int err) {
  const std::string list = " — list the chips with gpiodetect (package gpiod)";
  if (err == ENOENT) throw DisplayError(chip + ": no such GPIO chip" + list);
  if (permission_error(err)) throw DisplayError(chip + ": permission denied — " + group_gpio_hint());
  // A file that is not a GPIO chip: libgpiod 1.6 says ENOTTY, 2.x ENODEV for another subsystem's character device.
  if (err == ENOTTY || err == ENODEV) throw DisplayError(chip + ": not a usable GPIO chip (not a GPIO device)" + list);
  throw DisplayError(chip + ": not a usable GPIO chip (" + std::strerror(err) + ")");
}

void no_such_line(const std::string& chip, unsigned line, std::size_t chip_lines) {
  throw DisplayError(line_name(chip, line) + " does not exist (the chip has " + std::to_string(chip_lines) +
                     " lines)");
}

void request_failed(const std::string& chip, unsigned line, int err, const char* owner) {
  const std::string what = line_name(chip, line);
  if (err == EBUSY) {
    const std::string holder = owner && *owner ? owner : "another consumer";
    throw DisplayError(what + " is in use by " + holder + " — free it or wire the signal to another line");
  }
  if (permission_error(err)) throw DisplayError(what + ": permission denied — " + group_gpio_hint());
  throw DisplayError(what + " cannot be requested as an output (" + std::strerror(err) + ")");
}

void set_failed(const std::string& chip, unsigned line, int err) {
  throw DisplayError(chip + ": setting line " + std::to_string(line) + " failed (" + std::strerror(err) + ")");
}

}  // namespace fixel::platform::gpio_errors
