// SPDX-License-Identifier: MIT
// The OpenMesh side of mesh import and simplification (mesh_openmesh.cpp, mesh_off.cpp); not part of the public
// interface (mesh_io.h). Include it first: see the diagnostic region below.
#pragma once

// OpenMesh's vectors leave their elements uninitialized by design, and GCC flags the copies OpenMesh makes of
// them inside the standard library; the region has to open before the first standard header is read.
#pragma GCC diagnostic push
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning, and warns about the unknown name
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <streambuf>
#include <string>
#include <string_view>

#pragma GCC diagnostic pop

namespace fixel::host::meshio {

struct OmTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  using Color = OpenMesh::Vec4uc;
  // Status on vertices also lets the importer mark the vertices it duplicates to split non-manifold faces.
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Color | OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<OmTraits>;

// OpenMesh reports through its own streams and, in places, std::cerr; a tool's only output on failure is its one
// ToolError line. The OpenMesh streams are silenced for good, std::cerr while an instance lives.
class QuietOpenMesh {
 public:
  QuietOpenMesh();
  ~QuietOpenMesh();
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  std::streambuf* saved_;
};

// An ASCII OFF file ([ST][C][N]OFF) in memory, checked and handed to OpenMesh's importer as OpenMesh's OFF reader
// would (that reader's stream entry reads with the header flags of whatever OFF file it last opened by name).
// Tells what the file gave besides positions.
OpenMesh::IO::Options read_off(const std::string& path, std::string_view text, OmMesh& om);

}  // namespace fixel::host::meshio
