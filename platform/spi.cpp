// SPDX-License-Identifier: MIT
// spidev transport: open and configure /dev/spidevB.C, one SPI_IOC_MESSAGE per transfer of at most bufsiz.
#include "spi.h"

#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "display.h"

namespace fixel::platform {

size_t spidev_bufsiz(const std::string& path) {
  constexpr size_t fallback = 4096;  // spidev's default
  std::ifstream in(path);
  unsigned long value = 0;
  if (!(in >> value) || value == 0 || value > (1ul << 24)) return fallback;  // unreadable or not believable
  return size_t(value);
}

SpidevBus::SpidevBus(const SpiConfig& config, size_t bufsiz) : config_(config), bufsiz_(std::max<size_t>(bufsiz, 1)) {
  const std::string& dev = config_.device;
  if (config_.mode > 3) throw DisplayError(dev + ": SPI mode " + std::to_string(config_.mode) + " is not 0..3");
  if (config_.speed_hz == 0) throw DisplayError(dev + ": the SPI clock must be above 0 Hz");
  fd_ = ::open(dev.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    if (err == ENOENT)
      throw DisplayError(dev + ": no such device — enable SPI: dtparam=spi=on in /boot/firmware/config.txt "
                               "(/boot/config.txt before Debian 12), then reboot");
    if (err == EACCES || err == EPERM)
      throw DisplayError(dev + ": permission denied — add the user to group spi (sudo usermod -aG spi $USER, "
                               "then log in again)");
    throw DisplayError(dev + ": cannot open (" + std::strerror(err) + ")");
  }
  // From here on a failure must close the descriptor: the destructor does not run for a throwing constructor.
  const auto refuse = [&](const std::string& what) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    // A kernel answers ENOTTY for an ioctl the file does not have; qemu-user answers ENOSYS for one it cannot
    // translate (then nothing here can work either).
    const bool not_spidev = err == ENOTTY || err == ENOSYS;
    throw DisplayError(dev + ": " + what + " refused (" + std::strerror(err) + ")" +
                       (not_spidev ? " — not an SPI device: use /dev/spidevB.C" : ""));
  };
  const uint8_t mode = config_.mode;
  const uint8_t bits = 8;  // the Raspberry Pi's controller does only 8-bit words
  const uint32_t speed = config_.speed_hz;
  if (::ioctl(fd_, SPI_IOC_WR_MODE, &mode) < 0) refuse("SPI mode " + std::to_string(mode));
  if (::ioctl(fd_, SPI_IOC_WR_BITS_PER_WORD, &bits) < 0) refuse("8 bits per word");
  if (::ioctl(fd_, SPI_IOC_WR_MAX_SPEED_HZ, &speed) < 0) refuse("SPI clock " + std::to_string(speed) + " Hz");
}

SpidevBus::~SpidevBus() {
  if (fd_ >= 0) ::close(fd_);
}

void SpidevBus::transfer(const uint8_t* data, size_t n) {
  spi_ioc_transfer t{};
  t.tx_buf = reinterpret_cast<uintptr_t>(data);
  t.len = uint32_t(n);
  t.speed_hz = config_.speed_hz;
  t.bits_per_word = 8;
  if (::ioctl(fd_, SPI_IOC_MESSAGE(1), &t) < 0) {
    const int err = errno;
    throw DisplayError(config_.device + ": SPI transfer of " + std::to_string(n) + " bytes failed (" +
                       std::strerror(err) + ")" +
                       (err == EMSGSIZE ? " — over spidev's bufsiz: check /sys/module/spidev/parameters/bufsiz" : ""));
  }
}

}  // namespace fixel::platform
