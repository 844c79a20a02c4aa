// SPDX-License-Identifier: MIT
// Baked texture files: the file's kind and size checked before anything is read, then firmware_core's own validator
// decides.
#include "baked_texture_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fixel::platform {

namespace {

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw TextureFileError(path + ": " + what);
}

std::string beyond_limit() {
  return "more than the " + std::to_string(max_baked_texture_bytes >> 20) + " MiB a baked texture file may be";
}

// Only a regular file or a FIFO: opening a device can have effects, and a directory holds no texture.
void check_kind(const std::string& path, const struct stat& st) {
  if (S_ISDIR(st.st_mode)) refuse(path, "is a directory, not a texture file");
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) refuse(path, "not a regular file or a FIFO");
  if (S_ISREG(st.st_mode) && size_t(st.st_size) > max_baked_texture_bytes)
    refuse(path, std::to_string(st.st_size) + " bytes, " + beyond_limit());
}

// An open file, closed on every way out.
class InputFile {
 public:
  explicit InputFile(const std::string& path) : path_(path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) refuse(path, std::strerror(errno));
    check_kind(path, st);  // before opening
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
    if (fd_ < 0) refuse(path, std::strerror(errno));
    if (::fstat(fd_, &st) != 0) refuse(path, std::strerror(errno));
    check_kind(path, st);  // what was opened is what counts
  }
  ~InputFile() { ::close(fd_); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  // Everything to the end of the file, refused once past the limit (a FIFO's size is known only at its end).
  std::vector<uint8_t> read_all() const {
    std::vector<uint8_t> bytes;
    for (;;) {
      const size_t had = bytes.size();
      bytes.resize(had + 65536);
      ssize_t n = 0;
      do n = ::read(fd_, bytes.data() + had, bytes.size() - had);
      while (n < 0 && errno == EINTR);
      if (n < 0) refuse(path_, "cannot read: " + std::string(std::strerror(errno)));
      bytes.resize(had + size_t(n));
      if (n == 0) return bytes;
      if (bytes.size() > max_baked_texture_bytes) refuse(path_, beyond_limit());
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace

BakedTextureFile::BakedTextureFile(const std::string& path) {
  const std::vector<uint8_t> bytes = InputFile(path).read_all();
  if (bytes.empty()) refuse(path, "empty file");
  store(bytes.data(), bytes.size());
  validate(path);
}

BakedTextureFile::BakedTextureFile(const uint8_t* data, size_t size, const std::string& name) {
  if (size > max_baked_texture_bytes) refuse(name, std::to_string(size) + " bytes, " + beyond_limit());
  store(data, size);
  validate(name);
}

void BakedTextureFile::store(const uint8_t* data, size_t size) {
  size_ = size;
  words_.resize((size + 3) / 4);
  if (size) std::memcpy(words_.data(), data, size);
}

void BakedTextureFile::validate(const std::string& name) {
  const TextureError e = validate_texture(words_.data(), size_, &view_);
  if (e != TextureError::ok) refuse(name, texture_error_text(e));
}

std::vector<const TextureView*> texture_views(const std::vector<std::optional<BakedTextureFile>>& textures) {
  std::vector<const TextureView*> views;
  views.reserve(textures.size());
  for (const auto& t : textures) views.push_back(t ? &t->view() : nullptr);
  return views;
}

}  // namespace fixel::platform
