// SPDX-License-Identifier: MIT
// What every fuzz target shares: reading parameters from the fuzzer's bytes, checks that abort (so libFuzzer records
// the input), and a per-process temporary folder for the APIs that only read files.
//
// The targets' bodies are header-only (fuzz_*.h) so that the same code runs under libFuzzer (fuzz_*.cpp) and in
// the replay test tests/test_fuzz_regressions.cpp, which every build compiles, gcc included.
#pragma once
#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <system_error>
#include <vector>

namespace fixel::fuzz {

[[noreturn]] inline void check_failed(const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", file, line, what);
  std::abort();
}

// A property the code under test promises; a violation aborts with the condition's text.
#define FIXEL_FUZZ_CHECK(condition) \
  ((condition) ? void(0) : ::fixel::fuzz::check_failed(#condition, __FILE__, __LINE__))

// Parameters taken from the front of the input, little-endian; past the end every value is 0, so any input is a
// complete description of a test case.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint16_t u16() {
    const uint32_t low = u8();  // one statement each: the order the bytes are taken in is fixed
    return static_cast<uint16_t>(low | uint32_t{u8()} << 8);
  }
  uint32_t u32() {
    const uint32_t low = u16();
    return low | uint32_t{u16()} << 16;
  }
  int32_t i32() { return static_cast<int32_t>(u32()); }
  bool flag() { return (u8() & 1) != 0; }
  // A value in lo..hi (inclusive), from as many bytes as the range needs.
  int32_t range(int32_t lo, int32_t hi) {
    const uint64_t span = uint64_t(int64_t{hi} - lo) + 1;
    const uint64_t raw = span <= 0x100 ? u8() : span <= 0x10000 ? u16() : u32();
    return static_cast<int32_t>(lo + static_cast<int64_t>(raw % span));
  }
  // A size in 1..max, small ones far more often than large: first a power-of-two bound, then a value up to it.
  int32_t size(int32_t max) {
    int bits = 0;
    while ((int64_t{1} << (bits + 1)) <= max) ++bits;
    return range(1, std::min<int32_t>(max, int32_t{1} << range(0, bits)));
  }
  // One of the first `count` values of an enum.
  template <class Enum>
  Enum pick(int count) {
    return static_cast<Enum>(range(0, count - 1));
  }

  std::span<const uint8_t> rest() const { return {data_ + pos_, size_ - pos_}; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

// A fresh folder under the system temp folder, made on first use and removed when the process ends normally.
class ScratchFolder {
 public:
  static const std::string& path() {
    static const ScratchFolder folder;
    return folder.path_;
  }
  // Writes `bytes` to the file `name` in the folder (replacing it) and returns its path.
  static std::string write(const std::string& name, std::span<const uint8_t> bytes) {
    std::string file = path() + "/" + name;
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    FIXEL_FUZZ_CHECK(out.good());
    return file;
  }

 private:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "fixel-fuzz-XXXXXX").string();
    FIXEL_FUZZ_CHECK(mkdtemp(pattern.data()) != nullptr);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string path_;
};

// A baked blob is never accepted at an address that is not 4-byte aligned: `accepts(bytes, size)` (a validator)
// must refuse a copy of it one byte past a word.
template <class Accepts>
void check_refused_misaligned(std::span<const uint8_t> blob, Accepts accepts) {
  std::vector<uint32_t> words(blob.size() / 4 + 2);
  uint8_t* odd = reinterpret_cast<uint8_t*>(words.data()) + 1;
  if (!blob.empty()) std::memcpy(odd, blob.data(), blob.size());
  FIXEL_FUZZ_CHECK(!accepts(odd, blob.size()));
}

}  // namespace fixel::fuzz
