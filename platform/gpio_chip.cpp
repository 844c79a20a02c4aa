// SPDX-License-Identifier: MIT
// Opening a GPIO chip, the same in both libgpiod bindings; requesting its lines is each binding's own.
#include "gpio_chip.h"

#include <cerrno>

#include "gpio_errors.h"

namespace fixel::platform {

GpioChip::GpioChip(const std::string& name, std::string consumer) : consumer_(std::move(consumer)) {
  auto handle = std::make_shared<Handle>();
  handle->name = name;
  handle->chip = gpiod_chip_open(gpio_errors::chip_path(name).c_str());
  if (!handle->chip) gpio_errors::chip_open_failed(name, errno);
  chip_ = std::move(handle);
}

GpioChip::~GpioChip() = default;

}  // namespace fixel::platform
