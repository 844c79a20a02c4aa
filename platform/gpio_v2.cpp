// SPDX-License-Identifier: MIT
// GPIO output lines through libgpiod 2's C API (Debian 13, Raspberry Pi OS since bookworm's successor): chips opened
// by path, one line request built from settings, a line config and a request config. platform/CMakeLists.txt
// compiles this file or gpio_v1.cpp, after the libgpiod version pkg-config reports; the messages are
// gpio_errors.cpp's, so a failure reads as it does through libgpiod 1.6.
#include <cerrno>
#include <cstddef>

#include "gpio_chip.h"
#include "gpio_errors.h"

namespace fixel::platform {

namespace {

// libgpiod's objects, each freed by its own function.
template <auto free_fn>
struct Free {
  template <typename T>
  void operator()(T* object) const {
    free_fn(object);
  }
};
template <typename T, auto free_fn>
using Owned = std::unique_ptr<T, Free<free_fn>>;

gpiod_line_value level(bool high) { return high ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE; }

class GpiodLine : public OutputLine {
 public:
  GpiodLine(std::string chip, gpiod_line_request* request, unsigned offset)
      : chip_(std::move(chip)), request_(request), offset_(offset) {}
  ~GpiodLine() override { gpiod_line_request_release(request_); }
  GpiodLine(const GpiodLine&) = delete;
  GpiodLine& operator=(const GpiodLine&) = delete;

  void set(bool high) override {
    if (gpiod_line_request_set_value(request_, offset_, level(high)) < 0)
      gpio_errors::set_failed(chip_, offset_, errno);
  }

 private:
  std::string chip_;  // a request has a file descriptor of its own: the chip may be closed before it
  gpiod_line_request* request_;
  unsigned offset_;
};

}  // namespace

std::unique_ptr<OutputLine> GpioChip::request_output(unsigned line, bool initial) {
  // libgpiod 2 leaves an offset past the chip's last line to the kernel (EINVAL); counted here to say so.
  const Owned<gpiod_chip_info, gpiod_chip_info_free> info(gpiod_chip_get_info(chip_->chip));
  if (!info) gpio_errors::request_failed(chip_->name, line, errno, nullptr);
  const std::size_t lines = gpiod_chip_info_get_num_lines(info.get());
  if (line >= lines) gpio_errors::no_such_line(chip_->name, line, lines);

  const Owned<gpiod_line_settings, gpiod_line_settings_free> settings(gpiod_line_settings_new());
  const Owned<gpiod_line_config, gpiod_line_config_free> line_config(gpiod_line_config_new());
  const Owned<gpiod_request_config, gpiod_request_config_free> request_config(gpiod_request_config_new());
  if (!settings || !line_config || !request_config ||
      gpiod_line_settings_set_direction(settings.get(), GPIOD_LINE_DIRECTION_OUTPUT) < 0 ||
      gpiod_line_settings_set_output_value(settings.get(), level(initial)) < 0 ||
      gpiod_line_config_add_line_settings(line_config.get(), &line, 1, settings.get()) < 0)
    gpio_errors::request_failed(chip_->name, line, errno, nullptr);
  gpiod_request_config_set_consumer(request_config.get(), consumer_.c_str());

  gpiod_line_request* request = gpiod_chip_request_lines(chip_->chip, request_config.get(), line_config.get());
  if (!request) {
    const int err = errno;
    const Owned<gpiod_line_info, gpiod_line_info_free> holder(
        err == EBUSY ? gpiod_chip_get_line_info(chip_->chip, line) : nullptr);
    gpio_errors::request_failed(chip_->name, line, err, holder ? gpiod_line_info_get_consumer(holder.get()) : nullptr);
  }
  return std::make_unique<GpiodLine>(chip_->name, request, line);
}

}  // namespace fixel::platform
