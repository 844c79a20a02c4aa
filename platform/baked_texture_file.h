// SPDX-License-Identifier: MIT
// A baked texture file (.fxt) read into aligned memory and validated: what fixel-run and fixel-sim sample from.
#pragma once
#include <fixel/texture.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fixel::platform {

// "FILE: problem" for a texture file that cannot be used.
struct TextureFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The largest texture file read: the largest valid texture (2048 × 2048 RGB888 with all its levels) is 16.8 MB, so
// anything past 32 MiB is refused before it is read whole.
inline constexpr size_t max_baked_texture_bytes = size_t{32} << 20;

class BakedTextureFile {
 public:
  // A regular file or a FIFO (read once, to its end); anything else is refused before it is opened. Throws
  // TextureFileError "path: problem", the validator's complaint in texture_error_text's words.
  explicit BakedTextureFile(const std::string& path);
  // From bytes already in memory (copied into aligned storage); `name` is used in messages.
  BakedTextureFile(const uint8_t* data, size_t size, const std::string& name);
  BakedTextureFile(BakedTextureFile&&) = default;  // the view points into the moved buffer, which stays where it is
  BakedTextureFile(const BakedTextureFile&) = delete;
  BakedTextureFile& operator=(const BakedTextureFile&) = delete;

  const TextureView& view() const { return view_; }
  const uint8_t* data() const { return reinterpret_cast<const uint8_t*>(words_.data()); }
  size_t size() const { return size_; }

 private:
  void store(const uint8_t* data, size_t size);
  void validate(const std::string& name);
  std::vector<uint32_t> words_;  // 4-byte aligned, as validate_texture requires
  size_t size_ = 0;
  TextureView view_;
};

// The textures' views, nullptr for an object without one: what SceneRenderer and the reference take.
std::vector<const TextureView*> texture_views(const std::vector<std::optional<BakedTextureFile>>& textures);

}  // namespace fixel::platform
