// SPDX-License-Identifier: MIT
// What the displays that draw into memory share (display.h): placing a band, and the messages of a failed open.
#include "display.h"

#include <cerrno>
#include <cstring>

namespace fixel::platform {

void copy_band(const Band& band, const Target& to, const std::string& device) {
  const Target& from = *band.color;
  if (from.format != to.format || from.width != to.width || band.y_begin < 0 || band.y_begin > band.y_end ||
      band.y_end > to.height)
    throw DisplayError(device + ": a band of another format, width or height than the display's; render at " +
                       std::to_string(to.width) + "x" + std::to_string(to.height));
  const size_t row = size_t(to.width) * size_t(bytes_per_pixel(to.format));
  for (int32_t y = band.y_begin; y < band.y_end; ++y)
    std::memcpy(to.pixels + size_t(y) * size_t(to.stride), from.pixels + size_t(y - band.y_begin) * size_t(from.stride),
                row);
}

std::string video_device_open_problem(int error, const std::string& missing, const std::string& kind,
                                      const std::string& example) {
  switch (error) {
    case ENOENT:
    case ENODEV:
    case ENXIO: return "no such device: " + missing;
    case EACCES:
    case EPERM:
      return "permission denied; add your user to the 'video' group (sudo usermod -aG video $USER, then log in "
             "again)";
    case EISDIR: return "not a " + kind + " device (a directory); " + example;
    default: return std::string("cannot open: ") + std::strerror(error);
  }
}

}  // namespace fixel::platform
