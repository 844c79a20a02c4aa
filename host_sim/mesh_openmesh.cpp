// SPDX-License-Identifier: MIT
// The OpenMesh side: reading a checked file held in memory through OpenMesh's readers (the OFF reader is the
// project's own, mesh_off.cpp), turning OpenMesh's mesh into a HostMesh, and simplification.
#include "mesh_openmesh.h"  // first: it opens a diagnostic region before any standard header

#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// The readers' importer, noting what it takes to give each face corner its texture coordinate: which add_face call
// made each face and with which vertices, and which vertex each copy made for a non-manifold face stands for.
// OpenMesh's own per-halfedge OBJ coordinates cannot serve: it sets them on one triangle of a polygon only, and
// misplaces them on such copies.
class CornerImporter : public OpenMesh::IO::ImporterT<OmMesh> {
 public:
  explicit CornerImporter(OmMesh& om) : ImporterT(om), om_(om) {}

  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    const size_t vertices = om_.n_vertices();
    const OpenMesh::FaceHandle fh = ImporterT::add_face(indices);
    for (size_t j = 0; vertices + j < om_.n_vertices(); ++j) copies_[vertices + j] = indices[j].idx();
    if (record_calls) {
      face_call.resize(om_.n_faces(), uint32_t(call_starts.size() - 1));
      call_vertices.insert(call_vertices.end(), indices.begin(), indices.end());
      call_starts.push_back(call_vertices.size());
    }
    return fh;
  }

  // The vertex of the file that vertex i is, or stands for.
  int original(int i) const {
    const auto it = copies_.find(size_t(i));
    return it == copies_.end() ? i : it->second;
  }

  bool record_calls = false;         // the calls below are kept only when set (they cost memory)
  std::vector<uint32_t> face_call;  // per face: the add_face call that made it
  std::vector<OpenMesh::VertexHandle> call_vertices;
  std::vector<size_t> call_starts{0};  // each call's first vertex in call_vertices, and one past the last

 private:
  OmMesh& om_;
  std::map<size_t, int> copies_;
};

// The reader fills options with what the file gave; *corner_normals: whether every OBJ corner names a normal,
// *texcoords: the OBJ corners' texture coordinates.
OpenMesh::IO::Options read_with_openmesh(const std::string& path, const std::string& ext, std::string bytes,
                                         CornerImporter& importer, bool* corner_normals, ObjTexcoords* texcoords) {
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor;
  // The STL stream reader cannot tell binary from ASCII (its file reader measures the file): it is told.
  if (ext == ".stl" && prescan_stl(path, bytes)) options += OpenMesh::IO::Options::Binary;
  if (ext == ".ply") {
    prescan_ply(path, bytes);
    options += OpenMesh::IO::Options::VertexTexCoord;  // per vertex; the OBJ corners' come from the pre-scan
  }
  if (ext == ".obj") bytes = prescan_obj(path, std::move(bytes), corner_normals, texcoords);
  importer.record_calls = !texcoords->corners.empty();
  std::istringstream stream(std::move(bytes));  // the checked bytes themselves, moved, not copied
  bool read = false;
  try {
    QuietOpenMesh quiet;
    read = OpenMesh::IO::IOManager().read(stream, ext, importer, options);
  } catch (const std::exception& e) {
    fail(path, std::string("cannot read: ") + e.what());
  }
  if (!read) fail(path, "cannot read: OpenMesh rejected the file");
  return options;
}

using Uv = std::array<double, 2>;
using CornerUvs = std::vector<std::array<Uv, 3>>;  // per triangle, as from_openmesh orders triangles and corners

// A file's (u, v), v up from the image's bottom, as HostMesh's (s, t), t down from its top; refused beyond Q16.16.
Uv host_uv(const std::string& path, double u, double v) {
  const Uv uv{u, 1 - v};
  if (!(std::fabs(uv[0]) < 32768 && std::fabs(uv[1]) < 32768)) {
    char text[96];
    std::snprintf(text, sizeof text, "texture coordinate (%g, %g)", u, v);
    fail(path, std::string(text) + " is outside the Q16.16 range: |s| and |t| = |1 - v| must be below 32768");
  }
  return uv;
}

// The corners' coordinates of an OBJ file: each face's corner takes the vt of the file's corner at that vertex
// in the face the add_face call came from (the calls are the file's faces of three or more distinct vertices).
CornerUvs obj_corner_uvs(const std::string& path, const OmMesh& om, const CornerImporter& importer,
                         const ObjTexcoords& obj) {
  if (importer.call_vertices.size() != obj.corners.size())
    fail(path, "internal error: the reader's faces differ from the pre-scan's");
  for (size_t i = 0; i < obj.corners.size(); ++i)
    if (uint32_t(importer.call_vertices[i].idx()) != obj.corners[i][0])
      fail(path, "internal error: the reader's faces differ from the pre-scan's");
  CornerUvs corners;
  for (const auto& fh : om.faces()) {
    const uint32_t call = importer.face_call[size_t(fh.idx())];
    auto& uvs = corners.emplace_back();
    size_t k = 0;
    for (const auto& vh : om.fv_range(fh)) {
      const auto vertex = uint32_t(importer.original(vh.idx()));
      const auto first = obj.corners.begin() + std::ptrdiff_t(obj.face_starts[call]);
      const auto last = obj.corners.begin() + std::ptrdiff_t(obj.face_starts[call + 1]);
      const auto c = std::find_if(first, last, [&](const auto& corner) { return corner[0] == vertex; });
      if (c == last) fail(path, "internal error: a face has a vertex its corners do not name");
      const Uv& record = obj.records[(*c)[1]];
      uvs[k++] = host_uv(path, record[0], record[1]);
    }
  }
  return corners;
}

// The corners' coordinates of a PLY file: each its vertex's, a non-manifold face's copy taking the vertex's.
CornerUvs ply_corner_uvs(const std::string& path, const OmMesh& om, const CornerImporter& importer) {
  CornerUvs corners;
  for (const auto& fh : om.faces()) {
    auto& uvs = corners.emplace_back();
    size_t k = 0;
    for (const auto& vh : om.fv_range(fh)) {
      const auto& uv = om.texcoord2D(OmMesh::VertexHandle(importer.original(vh.idx())));
      uvs[k++] = host_uv(path, uv[0], uv[1]);
    }
  }
  return corners;
}

// Gives every face corner its coordinate, splitting a vertex that faces use with different ones (a seam) into one
// vertex per coordinate. A vertex no face uses gets (0, 0).
void set_corner_uvs(HostMesh& mesh, const CornerUvs& corners) {
  const size_t n = mesh.positions.size();
  mesh.uvs.assign(n, {0, 0});
  std::vector<bool> given(n, false);
  std::map<std::pair<uint32_t, Uv>, uint32_t> splits;
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (size_t k = 0; k < 3; ++k) {
      uint32_t& v = mesh.triangles[t][k];
      const Uv& uv = corners[t][k];
      if (!given[v]) {
        given[v] = true;
        mesh.uvs[v] = uv;
      }
      if (mesh.uvs[v] == uv) continue;
      const auto [it, inserted] = splits.try_emplace({v, uv}, uint32_t(mesh.positions.size()));
      if (inserted) {
        mesh.positions.push_back(mesh.positions[v]);
        mesh.normals.push_back(mesh.normals[v]);
        if (!mesh.colors.empty()) mesh.colors.push_back(mesh.colors[v]);
        mesh.uvs.push_back(uv);
      }
      v = it->second;
    }
}

}  // namespace

HostMesh import_mesh(const std::string& path, const std::string& ext, std::string bytes, bool* had_normals) {
  OmMesh om;
  bool corner_normals = true;
  ObjTexcoords obj;
  OpenMesh::IO::Options options;
  CornerImporter importer(om);
  if (ext == ".off") {
    QuietOpenMesh quiet;  // the importer reports non-manifold faces on omerr
    options = read_off(path, bytes, om);
  } else {
    if (ext == ".ply") om.request_vertex_texcoords2D();
    options = read_with_openmesh(path, ext, std::move(bytes), importer, &corner_normals, &obj);
  }
  // The STL reader hands back the options it was given; STL has no vertex normals or colours.
  const bool stl = ext == ".stl";
  const bool normals = !stl && options.vertex_has_normal() && corner_normals;
  HostMesh mesh = from_openmesh(path, om, normals, !stl && options.vertex_has_color());
  if (!obj.corners.empty()) set_corner_uvs(mesh, obj_corner_uvs(path, om, importer, obj));
  if (ext == ".ply" && options.vertex_has_texcoord()) set_corner_uvs(mesh, ply_corner_uvs(path, om, importer));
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
  // The decimator would drop them, and the seams they split.
  if (!mesh.uvs.empty()) throw ToolError("simplify: a mesh with texture coordinates cannot be simplified");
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
