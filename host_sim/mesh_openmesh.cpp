// SPDX-License-Identifier: MIT
// The OpenMesh side: reading a checked file held in memory through OpenMesh's readers (the OFF reader is the
// project's own, mesh_off.cpp), turning OpenMesh's mesh into a HostMesh, and simplification.
#include "mesh_openmesh.h"  // first: it opens a diagnostic region before any standard header

#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "mesh_io.h"
#include "mesh_scan.h"
#include "tool_error.h"

namespace fixel::host {

namespace meshio {

QuietOpenMesh::QuietOpenMesh() {
  static const bool silenced = [] {
    omerr().disable();
    omout().disable();
    omlog().disable();
    return true;
  }();
  (void)silenced;
  saved_ = std::cerr.rdbuf(nullptr);
}

QuietOpenMesh::~QuietOpenMesh() { std::cerr.rdbuf(saved_); }

namespace {

// The importer splits a face it cannot add to the half-edge structure (a non-manifold one) onto fresh copies of
// its vertices, which carry no normal or colour. A copy is folded back onto the vertex it copies when that is
// unambiguous (one unmarked vertex at that position), so the mesh keeps the file's connectivity; any other copy
// stays a vertex of its own, with a computed normal and the colour of a vertex at its position.
HostMesh from_openmesh(const std::string& path, OmMesh& om, bool file_normals, bool file_colors) {
  struct Original {
    uint32_t vertex;  // index in the HostMesh
    bool unique;
  };
  const size_t n = om.n_vertices();
  auto handle = [](size_t i) { return OmMesh::VertexHandle(static_cast<int>(i)); };
  auto position = [&](size_t i) {
    const auto& p = om.point(handle(i));
    return std::array<double, 3>{p[0], p[1], p[2]};
  };
  HostMesh mesh;
  std::vector<bool> file_normal;  // per HostMesh vertex: the normal is the file's
  std::vector<uint32_t> remap(n);
  std::map<std::array<double, 3>, Original> originals;
  auto add_vertex = [&](size_t i, bool normal_from_file) {
    remap[i] = static_cast<uint32_t>(mesh.positions.size());
    mesh.positions.push_back(position(i));
    const auto& normal = om.normal(handle(i));
    const double length = normal.norm();
    const bool usable = normal_from_file && std::isfinite(length) && length > 0;
    file_normal.push_back(usable);
    mesh.normals.push_back(usable ? std::array<double, 3>{normal[0] / length, normal[1] / length, normal[2] / length}
                                  : std::array<double, 3>{0, 0, 1});
    if (file_colors) {
      const auto& c = om.color(handle(i));
      mesh.colors.push_back({c[0], c[1], c[2], c[3]});
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const auto p = position(i);
    for (double c : p)
      if (!std::isfinite(c)) fail(path, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    if (om.status(handle(i)).fixed_nonmanifold()) continue;
    add_vertex(i, file_normals);
    const auto [it, inserted] = originals.try_emplace(p, Original{remap[i], true});
    if (!inserted) it->second.unique = false;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!om.status(handle(i)).fixed_nonmanifold()) continue;
    const auto it = originals.find(position(i));
    if (it != originals.end() && it->second.unique) {
      remap[i] = it->second.vertex;
      continue;
    }
    add_vertex(i, false);
    if (file_colors && it != originals.end()) mesh.colors.back() = mesh.colors[it->second.vertex];
  }
  for (const auto& fh : om.faces()) {
    std::array<uint32_t, 3> t{};
    size_t k = 0;
    for (const auto& v : om.fv_range(fh)) t[k++] = remap[static_cast<size_t>(v.idx())];
    mesh.triangles.push_back(t);
  }
  if (mesh.triangles.empty()) fail(path, "no faces");
  // Area-weighted normals wherever the file gave none.
  if (std::find(file_normal.begin(), file_normal.end(), false) != file_normal.end()) {
    HostMesh computed = mesh;
    compute_vertex_normals(computed);
    for (size_t i = 0; i < mesh.normals.size(); ++i)
      if (!file_normal[i]) mesh.normals[i] = computed.normals[i];
  }
  return mesh;
}

}  // namespace

namespace {

// The reader fills options with what the file gave; *corner_normals: whether every OBJ corner names a normal.
OpenMesh::IO::Options read_with_openmesh(const std::string& path, const std::string& ext, std::string bytes,
                                         OmMesh& om, bool* corner_normals) {
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor;
  // The STL stream reader cannot tell binary from ASCII (its file reader measures the file): it is told.
  if (ext == ".stl" && prescan_stl(path, bytes)) options += OpenMesh::IO::Options::Binary;
  if (ext == ".ply") prescan_ply(path, bytes);
  if (ext == ".obj") bytes = prescan_obj(path, std::move(bytes), corner_normals);
  std::istringstream stream(std::move(bytes));  // the checked bytes themselves, moved, not copied
  bool read = false;
  try {
    QuietOpenMesh quiet;
    read = OpenMesh::IO::read_mesh(om, stream, ext, options);
  } catch (const std::exception& e) {
    fail(path, std::string("cannot read: ") + e.what());
  }
  if (!read) fail(path, "cannot read: OpenMesh rejected the file");
  return options;
}

}  // namespace

HostMesh import_mesh(const std::string& path, const std::string& ext, std::string bytes, bool* had_normals) {
  OmMesh om;
  bool corner_normals = true;
  OpenMesh::IO::Options options;
  if (ext == ".off") {
    QuietOpenMesh quiet;  // the importer reports non-manifold faces on omerr
    options = read_off(path, bytes, om);
  } else {
    options = read_with_openmesh(path, ext, std::move(bytes), om, &corner_normals);
  }
  // The STL reader hands back the options it was given; STL has no vertex normals or colours.
  const bool stl = ext == ".stl";
  const bool normals = !stl && options.vertex_has_normal() && corner_normals;
  HostMesh mesh = from_openmesh(path, om, normals, !stl && options.vertex_has_color());
  if (had_normals) *had_normals = normals;
  return mesh;
}

namespace {

// The mesh in OpenMesh, for the decimator; degenerate (repeated-index) triangles are left out. A face the
// half-edge structure cannot take (a non-manifold one) goes onto its own copies of its vertices; the copies and the
// vertices they copy are locked, so the decimator keeps that seam where it is and each copy folds back onto its
// vertex afterwards. Returns, per OpenMesh vertex, the mesh's vertex it stands for.
std::vector<int> to_openmesh(const HostMesh& mesh, OmMesh& om) {
  const bool colors = !mesh.colors.empty();
  std::vector<int> original;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    const auto vh = om.add_vertex(OmMesh::Point(p[0], p[1], p[2]));
    if (colors)
      om.set_color(vh, OmMesh::Color(mesh.colors[i][0], mesh.colors[i][1], mesh.colors[i][2], mesh.colors[i][3]));
    original.push_back(vh.idx());
  }
  QuietOpenMesh quiet;  // add_face reports non-manifold faces on omerr
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    std::array<OmMesh::VertexHandle, 3> v;
    for (size_t k = 0; k < 3; ++k) v[k] = OmMesh::VertexHandle(static_cast<int>(t[k]));
    if (om.add_face(v[0], v[1], v[2]).is_valid()) continue;
    for (auto& vh : v) {
      const OmMesh::Point point = om.point(vh);  // a copy: add_vertex may move the point it would refer to
      const auto copy = om.add_vertex(point);
      if (colors) om.set_color(copy, om.color(vh));
      om.status(vh).set_locked(true);
      om.status(copy).set_locked(true);
      original.push_back(vh.idx());
      vh = copy;
    }
    om.add_face(v[0], v[1], v[2]);
  }
  return original;
}

// The decimated mesh with each copy folded back onto its vertex: no more vertices than the input, and the seams
// of non-manifold faces as they were.
HostMesh from_decimated(OmMesh& om, const std::vector<int>& original, bool colors) {
  HostMesh out;
  std::vector<uint32_t> index(original.size());
  for (size_t i = 0; i < original.size(); ++i) {
    const OmMesh::VertexHandle vh(static_cast<int>(i));
    if (static_cast<size_t>(original[i]) != i) {
      index[i] = index[static_cast<size_t>(original[i])];  // a copy comes after the vertex it copies
      continue;
    }
    if (om.status(vh).deleted()) continue;
    index[i] = static_cast<uint32_t>(out.positions.size());
    const auto& p = om.point(vh);
    out.positions.push_back({p[0], p[1], p[2]});
    if (colors) {
      const auto& c = om.color(vh);
      out.colors.push_back({c[0], c[1], c[2], c[3]});
    }
  }
  for (const auto& fh : om.faces()) {  // deleted faces are skipped
    std::array<uint32_t, 3> t{};
    size_t k = 0;
    for (const auto& v : om.fv_range(fh)) t[k++] = index[static_cast<size_t>(v.idx())];
    out.triangles.push_back(t);
  }
  compute_vertex_normals(out);
  return out;
}

}  // namespace

}  // namespace meshio

HostMesh simplify_mesh(const HostMesh& mesh, size_t target_faces) {
  if (target_faces >= mesh.triangles.size()) return mesh;
  meshio::OmMesh om;
  const std::vector<int> original = meshio::to_openmesh(mesh, om);
  OpenMesh::Decimater::DecimaterT<meshio::OmMesh> decimater(om);
  OpenMesh::Decimater::ModQuadricT<meshio::OmMesh>::Handle quadric;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  if (!decimater.initialize()) throw ToolError("simplify: the decimater could not be set up");
  decimater.decimate_to_faces(0, target_faces);
  return meshio::from_decimated(om, original, !mesh.colors.empty());
}

}  // namespace fixel::host
