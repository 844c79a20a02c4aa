// Baked mesh files: size-checked read, then firmware_core's own validator decides.
#include "baked_mesh_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace fixel::platform {

BakedMeshFile::BakedMeshFile(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw MeshFileError(path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw MeshFileError(path + ": not a regular file");
  if (st.st_size == 0) throw MeshFileError(path + ": empty file");
  if (size_t(st.st_size) > max_baked_mesh_bytes) throw MeshFileError(path + ": larger than 256 MiB");
  size_ = size_t(st.st_size);
  words_.resize((size_ + 3) / 4);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw MeshFileError(path + ": " + std::strerror(errno));
  const size_t got = std::fread(words_.data(), 1, size_, f);
  std::fclose(f);
  if (got != size_) throw MeshFileError(path + ": could not read the whole file");
  validate(path);
}

BakedMeshFile::BakedMeshFile(const uint8_t* data, size_t size, const std::string& name) {
  if (size > max_baked_mesh_bytes) throw MeshFileError(name + ": larger than 256 MiB");
  size_ = size;
  words_.resize((size + 3) / 4);
  if (size) std::memcpy(words_.data(), data, size);
  validate(name);
}

void BakedMeshFile::validate(const std::string& name) {
  const MeshError e = validate_mesh(words_.data(), size_, &view_);
  if (e != MeshError::ok) throw MeshFileError(name + ": " + mesh_error_text(e));
}

}  // namespace fixel::platform
