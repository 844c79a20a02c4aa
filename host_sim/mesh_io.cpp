// SPDX-License-Identifier: MIT
// Mesh import: the file is read once, its first kilobytes are checked before the rest is read, and the bytes read
// are the bytes parsed (one file per format: mesh_obj.cpp, mesh_off.cpp, mesh_ply.cpp, mesh_stl.cpp; OpenMesh in
// mesh_openmesh.cpp). Also inspection and OBJ output.
//
// OpenMesh's readers trust their input: a huge count in a header makes them reserve gigabytes or loop for hours,
// an out-of-range OBJ index makes them write out of bounds, a PLY header without end_header makes them spin. So
// every file is read into memory and pre-scanned, mirroring how the OpenMesh reader will tokenize it, and only a
// file the reader will handle sanely is handed on, as those same bytes.
#include "mesh_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <unordered_map>

#include "bake.h"
#include "fixel/mesh.h"
#include "mesh_scan.h"
#include "output_files.h"
#include "tool_error.h"
#include "vec3d.h"

namespace fixel::host {

namespace {

using meshio::not_text;

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The kind of file at path, refused unless it is a regular file or a FIFO (a pipe is read once, to its end).
void check_file_kind(const std::string& path, const struct stat& st) {
  if (S_ISDIR(st.st_mode)) fail(path, "is a directory, not a mesh file");
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) fail(path, "not a regular file");
  if (S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) >= kMaxMeshFileBytes)
    fail(path, "file is " + std::to_string(st.st_size) + " bytes; mesh files must be under 512 MiB");
}

// An open file, closed on every way out.
class OpenFile {
 public:
  explicit OpenFile(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
      fail(path, errno == ENOENT ? std::string("no such file") : "cannot open: " + std::string(std::strerror(errno)));
    check_file_kind(path, st);  // before opening: opening a device can have effects
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
    if (fd_ < 0) fail(path, "cannot open: " + std::string(std::strerror(errno)));
    if (::fstat(fd_, &st_) != 0) fail(path, "cannot read: " + std::string(std::strerror(errno)));
    check_file_kind(path, st_);  // what was opened is what counts
  }
  ~OpenFile() { ::close(fd_); }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;

  bool regular() const { return S_ISREG(st_.st_mode); }
  size_t size() const { return static_cast<size_t>(st_.st_size); }

  // Appends up to `limit` bytes in all to bytes, stopping early only at the end of the file.
  void read_to(const std::string& path, std::string& bytes, size_t limit) const {
    while (bytes.size() < limit) {
      const size_t had = bytes.size();
      // Up to the capacity reserved for a regular file's size, or twice as much as so far for a FIFO.
      bytes.resize(std::min(limit, std::max({bytes.capacity(), had * 2, size_t{4096}})));
      const ssize_t n = ::read(fd_, bytes.data() + had, bytes.size() - had);
      if (n < 0 && errno == EINTR) {
        bytes.resize(had);
        continue;
      }
      if (n < 0) fail(path, "cannot read: " + std::string(std::strerror(errno)));
      bytes.resize(had + static_cast<size_t>(n));
      if (n == 0) return;
    }
  }

 private:
  int fd_ = -1;
  struct stat st_ {};
};

// "an OBJ", "a PLY"...: the format's name for a message.
std::string format_name(const std::string& ext) {
  std::string name = ext.substr(1);
  for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return (name == "PLY" ? "a " : "an ") + name;
}

// The first kilobytes decide whether the file can be the format at all: its first line must be text (a binary
// STL, told by its size, excepted; a FIFO's size is known only at its end). So a file of NUL bytes or UTF-16 text
// is refused as not the format before the rest is read.
void check_start(const std::string& path, const std::string& ext, std::string_view head, const OpenFile& file) {
  if (ext == ".fxm") return;
  if (ext == ".stl") {
    if (!file.regular()) return;
    const meshio::StlKind kind = meshio::stl_kind(head, file.size());
    if (kind == meshio::StlKind::binary) return;
    if (kind == meshio::StlKind::neither) meshio::refuse_stl(path, head, file.size());
  }
  if (const auto problem = not_text(head.substr(0, head.find('\n'))))
    fail(path, "not " + format_name(ext) + " file (" + *problem + ")");
}

// The whole file, read once: a first chunk, checked, then the rest, under the size limit.
std::string read_mesh_file(const std::string& path, const std::string& ext) {
  const OpenFile file(path);
  std::string bytes;
  file.read_to(path, bytes, 4096);
  if (bytes.empty()) fail(path, "empty file");
  check_start(path, ext, bytes, file);
  // Room for the whole file only once its start is accepted: reserving 500 MB for a sparse file of NULs took half
  // a second under AddressSanitizer, where the refusal takes microseconds. + 1: the read that finds the end.
  if (file.regular()) bytes.reserve(std::min(file.size(), kMaxMeshFileBytes) + 1);
  file.read_to(path, bytes, kMaxMeshFileBytes);
  if (bytes.size() >= kMaxMeshFileBytes) fail(path, "more than 512 MiB; mesh files must be under 512 MiB");
  return bytes;
}

HostMesh load_baked(const std::string& path, const std::string& bytes, bool* had_normals) {
  HostMesh mesh = unbake(bytes.data(), bytes.size(), path);
  if (had_normals) *had_normals = true;
  return mesh;
}

using platform::cross;
using platform::dot;
using platform::operator-;  // NOLINT(misc-unused-using-decls): the a - b below need it; tidy 14 misses operator uses

}  // namespace

HostMesh load_mesh(const std::string& path, bool* had_normals) {
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl" && ext != ".fxm")
    fail(path, "unknown mesh format " + meshio::shown(ext) + " (expected .obj, .ply, .off, .stl or .fxm)");
  std::string bytes = read_mesh_file(path, ext);
  if (ext == ".fxm") return load_baked(path, bytes, had_normals);
  return meshio::import_mesh(path, ext, std::move(bytes), had_normals);
}

void compute_vertex_normals(HostMesh& mesh) {
  std::vector<std::array<double, 3>> sum(mesh.positions.size(), {0, 0, 0});
  for (const auto& t : mesh.triangles) {
    const auto n = cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (uint32_t v : t)
      for (int k = 0; k < 3; ++k) sum[v][static_cast<size_t>(k)] += n[static_cast<size_t>(k)];
  }
  mesh.normals.resize(mesh.positions.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double length = std::sqrt(dot(sum[i], sum[i]));
    mesh.normals[i] = length > 0 && std::isfinite(length)
                          ? std::array<double, 3>{sum[i][0] / length, sum[i][1] / length, sum[i][2] / length}
                          : std::array<double, 3>{0, 0, 1};
  }
}

MeshReport inspect_mesh(const HostMesh& mesh, bool had_normals) {
  MeshReport report;
  report.vertices = mesh.positions.size();
  report.triangles = mesh.triangles.size();
  report.had_normals = had_normals;
  if (!mesh.positions.empty()) report.min = report.max = mesh.positions[0];
  for (const auto& p : mesh.positions)
    for (size_t k = 0; k < 3; ++k) {
      report.min[k] = std::min(report.min[k], p[k]);
      report.max[k] = std::max(report.max[k], p[k]);
    }
  std::vector<bool> used(mesh.positions.size(), false);
  std::unordered_map<uint64_t, uint32_t> edge_faces;  // undirected edge (low << 32 | high) → faces using it
  for (const auto& t : mesh.triangles) {
    for (uint32_t v : t) used[v] = true;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++report.degenerate_faces;
      continue;
    }
    const auto& a = mesh.positions[t[0]];
    const auto& b = mesh.positions[t[1]];
    const auto& c = mesh.positions[t[2]];
    // Zero area relative to the triangle's size: sin(angle) below 1e-12 is as good as collinear.
    const auto n = cross(b - a, c - a);
    const double longest = std::max({dot(b - a, b - a), dot(c - b, c - b), dot(a - c, a - c)});
    if (std::sqrt(dot(n, n)) <= 1e-12 * longest) ++report.degenerate_faces;
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = t[static_cast<size_t>(k)], w = t[static_cast<size_t>((k + 1) % 3)];
      ++edge_faces[(uint64_t{std::min(u, w)} << 32) | std::max(u, w)];
    }
  }
  report.unused_vertices = static_cast<size_t>(std::count(used.begin(), used.end(), false));
  for (const auto& [edge, faces] : edge_faces) {
    if (faces == 1) ++report.boundary_edges;
    if (faces > 2) ++report.non_manifold_edges;
  }
  return report;
}


std::string obj_text(const HostMesh& mesh) {
  std::string text = "# " + std::to_string(mesh.positions.size()) + " vertices, " +
                     std::to_string(mesh.triangles.size()) + " triangles\n";
  char line[160];
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    int n = std::snprintf(line, sizeof line, "v %.9g %.9g %.9g", p[0], p[1], p[2]);
    if (!mesh.colors.empty()) {
      const auto& c = mesh.colors[i];
      n += std::snprintf(line + n, sizeof line - static_cast<size_t>(n), " %.9g %.9g %.9g", c[0] / 255.0, c[1] / 255.0,
                         c[2] / 255.0);
    }
    text.append(line, static_cast<size_t>(n)).push_back('\n');
  }
  for (const auto& nrm : mesh.normals) {
    const int n = std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", nrm[0], nrm[1], nrm[2]);
    text.append(line, static_cast<size_t>(n));
  }
  for (const auto& uv : mesh.uvs) {  // OBJ's v runs up from the image's bottom
    const int n = std::snprintf(line, sizeof line, "vt %.9g %.9g\n", uv[0], 1 - uv[1]);
    text.append(line, static_cast<size_t>(n));
  }
  for (const auto& t : mesh.triangles) {
    const unsigned a = t[0] + 1, b = t[1] + 1, c = t[2] + 1;
    const int n = mesh.uvs.empty()
                      ? std::snprintf(line, sizeof line, "f %u//%u %u//%u %u//%u\n", a, a, b, b, c, c)
                      : std::snprintf(line, sizeof line, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", a, a, a, b, b, b, c, c, c);
    text.append(line, static_cast<size_t>(n));
  }
  return text;
}

void write_obj(const std::string& path, const HostMesh& mesh) { write_file(path, obj_text(mesh)); }

}  // namespace fixel::host
