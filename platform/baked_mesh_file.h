// SPDX-License-Identifier: MIT
// A baked mesh file (.fxm) read into aligned memory and validated: what fixel-run draws from.
#pragma once
#include <fixel/mesh.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fixel::platform {

// "FILE: problem" for a mesh file that cannot be used.
struct MeshFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The largest baked mesh fixel-run and fixel-sim load, and so the largest `fixel-sim mesh` bakes.
inline constexpr size_t max_baked_mesh_bytes = size_t{1} << 28;

// "" when a baked mesh of `bytes` may be loaded; otherwise "N bytes, more than the ... a baked mesh may be": the one
// rule, in the same words, for the loader and the baker.
std::string baked_mesh_too_large(size_t bytes);

class BakedMeshFile {
 public:
  explicit BakedMeshFile(const std::string& path);  // throws MeshFileError
  // From bytes already in memory (copied into aligned storage); `name` is used in messages.
  BakedMeshFile(const uint8_t* data, size_t size, const std::string& name);
  BakedMeshFile(BakedMeshFile&&) = default;  // the view points into the moved buffer, which stays where it is
  BakedMeshFile(const BakedMeshFile&) = delete;
  BakedMeshFile& operator=(const BakedMeshFile&) = delete;
  const MeshView& view() const { return view_; }

 private:
  void validate(const std::string& name);
  std::vector<uint32_t> words_;  // 4-byte aligned, as validate_mesh requires
  size_t size_ = 0;
  MeshView view_;
};

// The meshes' views, in order (a scene's objects draw them).
std::vector<MeshView> views(const std::vector<BakedMeshFile>& meshes);

}  // namespace fixel::platform
