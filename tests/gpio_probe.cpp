// SPDX-License-Identifier: MIT
// gpio-probe CHIP [LINE...]: opens CHIP and requests each LINE as an output, low, through the GPIO binding this build
// compiled (platform/gpio_v1.cpp or gpio_v2.cpp), then sets each high; prints "ok" or the binding's message, which is
// how tests/gpio_libgpiod2.cmake sees that both bindings say the same for the same failure.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "display.h"
#include "gpio.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: gpio-probe CHIP [LINE...]\n");
    return 2;
  }
  try {
    fixel::platform::GpioChip chip(argv[1], "gpio-probe");
    std::vector<std::unique_ptr<fixel::platform::OutputLine>> lines;
    for (int i = 2; i < argc; ++i) lines.push_back(chip.request_output(unsigned(std::stoul(argv[i])), false));
    for (auto& line : lines) line->set(true);
  } catch (const fixel::platform::DisplayError& e) {
    std::printf("%s\n", e.what());
    return 1;
  } catch (const std::logic_error&) {  // std::stoul's invalid_argument and out_of_range
    std::fprintf(stderr, "gpio-probe: a LINE is not a line number\n");
    return 2;
  }
  std::printf("ok\n");
  return 0;
}
