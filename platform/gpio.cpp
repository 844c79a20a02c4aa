// GPIO output lines through libgpiod 1.6's C API: the only file that calls libgpiod.
#include "gpio.h"

#include <gpiod.h>

#include <cerrno>
#include <cstring>

#include "display.h"

namespace fixel::platform {

namespace {

std::string chip_path(const std::string& name) {
  if (!name.empty() && name.front() == '/') return name;
  if (!name.empty() && name.find_first_not_of("0123456789") == std::string::npos) return "/dev/gpiochip" + name;
  return "/dev/" + name;
}

bool permission_error(int err) { return err == EACCES || err == EPERM; }

const char* group_gpio_hint() {
  return "add the user to group gpio (sudo usermod -aG gpio $USER, then log in again)";
}

}  // namespace

struct GpioChip::Handle {
  gpiod_chip* chip = nullptr;
  std::string name;
  ~Handle() {
    if (chip) gpiod_chip_close(chip);
  }
};

namespace {

class GpiodLine : public OutputLine {
 public:
  GpiodLine(std::shared_ptr<GpioChip::Handle> chip, gpiod_line* line, unsigned offset)
      : chip_(std::move(chip)), line_(line), offset_(offset) {}
  ~GpiodLine() override { gpiod_line_release(line_); }
  GpiodLine(const GpiodLine&) = delete;
  GpiodLine& operator=(const GpiodLine&) = delete;

  void set(bool high) override {
    if (gpiod_line_set_value(line_, high ? 1 : 0) < 0)
      throw DisplayError(chip_->name + ": setting line " + std::to_string(offset_) + " failed (" +
                         std::strerror(errno) + ")");
  }

 private:
  std::shared_ptr<GpioChip::Handle> chip_;  // the line's memory belongs to the chip: keep it open
  gpiod_line* line_;
  unsigned offset_;
};

}  // namespace

GpioChip::GpioChip(const std::string& name, std::string consumer) : consumer_(std::move(consumer)) {
  auto handle = std::make_shared<Handle>();
  handle->name = name;
  handle->chip = gpiod_chip_open(chip_path(name).c_str());
  if (!handle->chip) {
    const int err = errno;
    if (err == ENOENT)
      throw DisplayError(name + ": no such GPIO chip — list the chips with gpiodetect (package gpiod)");
    if (permission_error(err)) throw DisplayError(name + ": permission denied — " + group_gpio_hint());
    throw DisplayError(name + ": not a usable GPIO chip (" + std::strerror(err) + ")");
  }
  chip_ = std::move(handle);
}

GpioChip::~GpioChip() = default;

std::unique_ptr<OutputLine> GpioChip::request_output(unsigned line, bool initial) {
  const std::string what = chip_->name + ": line " + std::to_string(line);
  gpiod_line* l = gpiod_chip_get_line(chip_->chip, line);
  if (!l)
    throw DisplayError(what + " does not exist (the chip has " +
                       std::to_string(gpiod_chip_num_lines(chip_->chip)) + " lines)");
  if (gpiod_line_request_output(l, consumer_.c_str(), initial ? 1 : 0) < 0) {
    const int err = errno;
    if (err == EBUSY) {
      gpiod_line_update(l);
      const char* owner = gpiod_line_consumer(l);
      throw DisplayError(what + " is in use by " + (owner ? std::string(owner) : std::string("another consumer")) +
                         " — free it or wire the signal to another line");
    }
    if (permission_error(err)) throw DisplayError(what + ": permission denied — " + group_gpio_hint());
    throw DisplayError(what + " cannot be requested as an output (" + std::strerror(err) + ")");
  }
  return std::make_unique<GpiodLine>(chip_, l, line);
}

}  // namespace fixel::platform
