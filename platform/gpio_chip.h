// SPDX-License-Identifier: MIT
// The open chip behind a GpioChip, for gpio_chip.cpp and the two bindings (gpio_v1.cpp, gpio_v2.cpp): opening and
// closing a chip by its path is the same call in libgpiod 1.6 and 2.x.
#pragma once
#include <gpiod.h>

#include <string>

#include "gpio.h"

namespace fixel::platform {

struct GpioChip::Handle {
  gpiod_chip* chip = nullptr;
  std::string name;  // as the user gave it, for messages
  ~Handle() {
    if (chip) gpiod_chip_close(chip);
  }
};

}  // namespace fixel::platform
