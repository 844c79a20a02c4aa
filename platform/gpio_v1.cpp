// SPDX-License-Identifier: MIT
// GPIO output lines through libgpiod 1.6's C API (Debian 12). platform/CMakeLists.txt compiles this file or
// gpio_v2.cpp, after the libgpiod version pkg-config reports; the messages are gpio_errors.cpp's.
#include <cerrno>

#include "gpio_chip.h"
#include "gpio_errors.h"

namespace fixel::platform {

namespace {

class GpiodLine : public OutputLine {
 public:
  GpiodLine(std::shared_ptr<GpioChip::Handle> chip, gpiod_line* line, unsigned offset)
      : chip_(std::move(chip)), line_(line), offset_(offset) {}
  ~GpiodLine() override { gpiod_line_release(line_); }
  GpiodLine(const GpiodLine&) = delete;
  GpiodLine& operator=(const GpiodLine&) = delete;

  void set(bool high) override {
    if (gpiod_line_set_value(line_, high ? 1 : 0) < 0) gpio_errors::set_failed(chip_->name, offset_, errno);
  }

 private:
  std::shared_ptr<GpioChip::Handle> chip_;  // the line's memory belongs to the chip: keep it open
  gpiod_line* line_;
  unsigned offset_;
};

}  // namespace

std::unique_ptr<OutputLine> GpioChip::request_output(unsigned line, bool initial) {
  gpiod_line* l = gpiod_chip_get_line(chip_->chip, line);
  if (!l) gpio_errors::no_such_line(chip_->name, line, gpiod_chip_num_lines(chip_->chip));
  if (gpiod_line_request_output(l, consumer_.c_str(), initial ? 1 : 0) < 0) {
    const int err = errno;
    const char* owner = nullptr;
    if (err == EBUSY && gpiod_line_update(l) == 0) owner = gpiod_line_consumer(l);
    gpio_errors::request_failed(chip_->name, line, err, owner);
  }
  return std::make_unique<GpiodLine>(chip_, l, line);
}

}  // namespace fixel::platform
