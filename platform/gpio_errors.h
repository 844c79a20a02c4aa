// SPDX-License-Identifier: MIT
// What both libgpiod bindings (gpio_v1.cpp for libgpiod 1.6, gpio_v2.cpp for 2.x) share: how a chip name becomes a
// device path, and every failure's message, so the same failure reads the same whichever library the build found.
#pragma once
#include <cstddef>
#include <string>

namespace fixel::platform::gpio_errors {

// "gpiochip0", "0" or "/dev/gpiochip0" → "/dev/gpiochip0".
std::string chip_path(const std::string& name);

// "gpiochip0: line 25", the start of every message about one line.
std::string line_name(const std::string& chip, unsigned line);

// Each throws DisplayError; err is the errno of the failed call.
[[noreturn]] void chip_open_failed(const std::string& chip, int err);
[[noreturn]] void no_such_line(const std::string& chip, unsigned line, std::size_t chip_lines);
// owner: the consumer holding the line, when the request failed with EBUSY and the library could tell (or null).
[[noreturn]] void request_failed(const std::string& chip, unsigned line, int err, const char* owner);
[[noreturn]] void set_failed(const std::string& chip, unsigned line, int err);

}  // namespace fixel::platform::gpio_errors
