// SPDX-License-Identifier: MIT
// Baked mesh files: size-checked read, then firmware_core's own validator decides.
#include "baked_mesh_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace fixel::platform {

std::string baked_mesh_too_large(size_t bytes) {
  if (bytes <= max_baked_mesh_bytes) return "";
  return std::to_string(bytes) + " bytes, more than the " + std::to_string(max_baked_mesh_bytes) + " (" +
         std::to_string(max_baked_mesh_bytes >> 20) + " MiB) a baked mesh may be";
}

BakedMeshFile::BakedMeshFile(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw MeshFileError(path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw MeshFileError(path + ": not a regular file");
  if (st.st_size == 0) throw MeshFileError(path + ": empty file");
  if (const std::string e = baked_mesh_too_large(size_t(st.st_size)); !e.empty()) throw MeshFileError(path + ": " + e);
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
  if (const std::string e = baked_mesh_too_large(size); !e.empty()) throw MeshFileError(name + ": " + e);
  size_ = size;
  words_.resize((size + 3) / 4);
  if (size) std::memcpy(words_.data(), data, size);
  validate(name);
}

void BakedMeshFile::validate(const std::string& name) {
  const MeshError e = validate_mesh(words_.data(), size_, &view_);
  if (e != MeshError::ok) throw MeshFileError(name + ": " + mesh_error_text(e));
}

std::vector<MeshView> views(const std::vector<BakedMeshFile>& meshes) {
  std::vector<MeshView> out;
  out.reserve(meshes.size());
  for (const BakedMeshFile& m : meshes) out.push_back(m.view());
  return out;
}

}  // namespace fixel::platform
