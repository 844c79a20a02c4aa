// SPDX-License-Identifier: MIT
// SPI transport for displays: a write-only byte bus, and its Linux spidev implementation.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace fixel::platform {

// A write-only SPI bus. Chip select is asserted for each transfer; the panel driver switches D/C between transfers.
class SpiBus {
 public:
  virtual ~SpiBus() = default;
  // One transfer of n bytes, 0 < n <= max_transfer().
  virtual void transfer(const uint8_t* data, size_t n) = 0;
  // The largest transfer the bus takes in one go: callers (PanelDisplay::write) split longer data into pieces.
  virtual size_t max_transfer() const { return 4096; }
};

struct SpiConfig {
  std::string device = "/dev/spidev0.0";  // /dev/spidevB.C: bus B, chip select C
  uint8_t mode = 0;                       // SPI mode 0..3 (clock polarity and phase); MIPI-DBI panels use 0
  uint32_t speed_hz = 32'000'000;         // on a Raspberry Pi the core clock over an even divisor is what you get
};

// spidev's per-message limit from its module parameter file (the kernel's bufsiz), 4096 when it cannot be read.
size_t spidev_bufsiz(const std::string& path = "/sys/module/spidev/parameters/bufsiz");

// /dev/spidevB.C, set to the configured mode, 8 bits per word and clock; max_transfer() is spidev's bufsiz.
// Throws DisplayError naming the device and the fix: SPI not enabled, permission, mode or speed refused.
class SpidevBus : public SpiBus {
 public:
  explicit SpidevBus(const SpiConfig& config, size_t bufsiz = spidev_bufsiz());
  ~SpidevBus() override;
  SpidevBus(const SpidevBus&) = delete;
  SpidevBus& operator=(const SpidevBus&) = delete;

  void transfer(const uint8_t* data, size_t n) override;
  size_t max_transfer() const override { return bufsiz_; }

 private:
  SpiConfig config_;
  size_t bufsiz_;
  int fd_ = -1;
};

}  // namespace fixel::platform
