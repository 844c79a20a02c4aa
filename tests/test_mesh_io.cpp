// Mesh import (each format, with and without normals), the guards in front of OpenMesh, the mesh report,
// simplification and OBJ output.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mesh_io.h"
#include "temp_dir.h"
#include "tool_error.h"

using namespace fixel::host;
namespace fs = std::filesystem;

namespace {

using Vec3 = std::array<double, 3>;
using fixel::test::TempDir;

double length(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Loading must fail with a ToolError whose message names the file.
void require_rejected(const std::string& path, const std::string& fragment = "") {
  try {
    load_mesh(path);
    FAIL("loaded " << path);
  } catch (const ToolError& e) {
    const std::string message = e.what();
    INFO(message);
    CHECK(message.rfind(path + ": ", 0) == 0);
    if (!fragment.empty()) CHECK(message.find(fragment) != std::string::npos);
  }
}

// A regular tetrahedron centred on the origin: each corner's area-weighted normal points along the corner.
const std::vector<Vec3> tetra = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
const std::vector<std::array<int, 3>> tetra_faces = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};  // outward

// One line of a text mesh file: the items separated by spaces.
template <typename... T>
std::string line(const T&... items) {
  std::ostringstream out;
  ((out << items << ' '), ...);
  std::string text = out.str();
  text.back() = '\n';
  return text;
}

std::string tetra_obj() {
  std::string s = "# tetrahedron\n";
  for (const auto& v : tetra) s += line("v", v[0], v[1], v[2]);
  for (const auto& f : tetra_faces) s += line("f", f[0] + 1, f[1] + 1, f[2] + 1);
  return s;
}

// Vertex lines then "3 a b c" face lines: the body of both an OFF and an ASCII PLY file.
std::string tetra_counted_body() {
  std::string s;
  for (const auto& v : tetra) s += line(v[0], v[1], v[2]);
  for (const auto& f : tetra_faces) s += line(3, f[0], f[1], f[2]);
  return s;
}

std::string tetra_off() { return "OFF\n4 4 6\n" + tetra_counted_body(); }

std::string tetra_ply() {
  return "ply\nformat ascii 1.0\ncomment tetrahedron\nobj_info made by a test\nelement vertex 4\nproperty float "
         "x\nproperty float y\n"
         "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n" +
         tetra_counted_body();
}

template <typename T>
void append(std::string& s, T value) {
  s.append(reinterpret_cast<const char*>(&value), sizeof value);
}

std::string binary_stl(const std::vector<std::array<Vec3, 3>>& triangles) {
  std::string s(80, ' ');
  append(s, static_cast<uint32_t>(triangles.size()));
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) append(s, 0.0f);  // facet normal, unused
    for (const auto& v : t)
      for (double c : v) append(s, static_cast<float>(c));
    append(s, uint16_t{0});
  }
  return s;
}

std::string tetra_stl() {
  std::vector<std::array<Vec3, 3>> triangles;
  triangles.reserve(tetra_faces.size());
  for (const auto& f : tetra_faces)
    triangles.push_back({tetra[size_t(f[0])], tetra[size_t(f[1])], tetra[size_t(f[2])]});
  return binary_stl(triangles);
}

// Checks a loaded tetrahedron: its corners (in any order), outward faces and normals along the corners.
void check_tetra(const HostMesh& mesh) {
  REQUIRE(mesh.positions.size() == 4);
  REQUIRE(mesh.triangles.size() == 4);
  REQUIRE(mesh.normals.size() == 4);
  std::set<Vec3> expected(tetra.begin(), tetra.end()), got(mesh.positions.begin(), mesh.positions.end());
  CHECK(got == expected);
  for (size_t i = 0; i < 4; ++i) {
    const Vec3& p = mesh.positions[i];
    const Vec3& n = mesh.normals[i];
    CHECK(length(n) == Approx(1.0).epsilon(1e-12));
    CHECK(dot(n, p) / length(p) == Approx(1.0).epsilon(1e-9));
  }
  for (const auto& t : mesh.triangles) {
    // Counter-clockwise from outside: the face normal points away from the centre.
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    const Vec3 ab{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, ac{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const Vec3 n{ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]};
    CHECK(dot(n, Vec3{a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]}) > 0);
  }
}

}  // namespace

TEST_CASE("each format loads a tetrahedron and computes its normals", "[mesh_io]") {
  TempDir dir;
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{{"t.obj", tetra_obj()},
                                                                                   {"t.off", tetra_off()},
                                                                                   {"t.ply", tetra_ply()},
                                                                                   {"t.stl", tetra_stl()},
                                                                                   {"T.OBJ", tetra_obj()}}) {
    INFO(name);
    bool had_normals = true;
    const HostMesh mesh = load_mesh(dir.write(name, text), &had_normals);
    CHECK_FALSE(had_normals);
    CHECK(mesh.colors.empty());
    check_tetra(mesh);
  }
}

TEST_CASE("a quad cube is triangulated and its corner normals point out of the corners", "[mesh_io]") {
  TempDir dir;
  std::string obj;
  for (int i = 0; i < 8; ++i) obj += line("v", i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  // Vertex i+1 is corner (x, y, z) with bits 1, 2, 4; quads counter-clockwise from outside.
  obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  bool had_normals = true;
  const HostMesh mesh = load_mesh(dir.write("cube.obj", obj), &had_normals);
  CHECK_FALSE(had_normals);
  REQUIRE(mesh.positions.size() == 8);
  CHECK(mesh.triangles.size() == 12);
  const MeshReport report = inspect_mesh(mesh, had_normals);
  CHECK(report.boundary_edges == 0);
  CHECK(report.non_manifold_edges == 0);
  CHECK(report.degenerate_faces == 0);
  CHECK(report.min == Vec3{-1, -1, -1});
  CHECK(report.max == Vec3{1, 1, 1});
  for (size_t i = 0; i < 8; ++i) {
    const Vec3& p = mesh.positions[i];
    const Vec3& n = mesh.normals[i];
    CHECK(length(n) == Approx(1.0).epsilon(1e-12));
    for (int k = 0; k < 3; ++k) CHECK(n[size_t(k)] * p[size_t(k)] > 0);  // into the corner's octant
    // One or two triangles of each of the three faces meet at a corner: weights 1..2, so within ~20° of the diagonal.
    CHECK(dot(n, p) / length(p) > 0.94);
  }
}

TEST_CASE("normals and colours in the file are kept", "[mesh_io]") {
  TempDir dir;
  const std::vector<Vec3> normals = {{0, 0, 2}, {0, 3, 0}, {4, 0, 0}, {0, 0, -1}};  // unnormalized on purpose
  SECTION("OBJ v//n") {
    std::string obj;
    for (size_t i = 0; i < 4; ++i)
      obj += line("v", tetra[i][0], tetra[i][1], tetra[i][2]) + line("vn", normals[i][0], normals[i][1], normals[i][2]);
    for (const auto& f : tetra_faces) {
      obj += "f";
      for (int v : f) {  // appended piece by piece: GCC 12 -O3 sees `" " + std::string` as an overlapping memcpy
        const std::string index = std::to_string(v + 1);
        obj.append(" ").append(index).append("//").append(index);
      }
      obj += "\n";
    }
    bool had_normals = false;
    const HostMesh mesh = load_mesh(dir.write("n.obj", obj), &had_normals);
    CHECK(had_normals);
    REQUIRE(mesh.normals.size() == 4);
    for (size_t i = 0; i < 4; ++i) {
      const Vec3 expected = normals[i];
      CHECK(dot(mesh.normals[i], expected) / length(expected) == Approx(1.0));
    }
  }
  SECTION("NOFF") {
    std::string off = "NOFF\n4 4 0\n";
    for (size_t i = 0; i < 4; ++i)
      off += line(tetra[i][0], tetra[i][1], tetra[i][2], normals[i][0], normals[i][1], normals[i][2]);
    for (const auto& f : tetra_faces) off += line(3, f[0], f[1], f[2]);
    bool had_normals = false;
    const HostMesh mesh = load_mesh(dir.write("n.off", off), &had_normals);
    CHECK(had_normals);
    for (size_t i = 0; i < 4; ++i) CHECK(dot(mesh.normals[i], normals[i]) / length(normals[i]) == Approx(1.0));
  }
  SECTION("binary PLY with normals and colours") {
    std::string ply =
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
        "property uchar green\nproperty uchar blue\nelement face 4\n"
        "property list uchar int vertex_indices\nend_header\n";
    for (size_t i = 0; i < 4; ++i) {
      for (double c : tetra[i]) append(ply, static_cast<float>(c));
      for (double c : normals[i]) append(ply, static_cast<float>(c));
      for (uint8_t c : {uint8_t(10 * i), uint8_t(100 + i), uint8_t(200 + i)}) append(ply, c);
    }
    for (const auto& f : tetra_faces) {
      append(ply, uint8_t{3});
      for (int v : f) append(ply, int32_t{v});
    }
    bool had_normals = false;
    const HostMesh mesh = load_mesh(dir.write("n.ply", ply), &had_normals);
    CHECK(had_normals);
    REQUIRE(mesh.colors.size() == 4);
    for (size_t i = 0; i < 4; ++i) {
      CHECK(mesh.positions[i] == tetra[i]);
      CHECK(dot(mesh.normals[i], normals[i]) / length(normals[i]) == Approx(1.0));
      CHECK(mesh.colors[i] == std::array<uint8_t, 4>{uint8_t(10 * i), uint8_t(100 + i), uint8_t(200 + i), 255});
    }
    CHECK(mesh.triangles.size() == 4);
  }
}

TEST_CASE("files OpenMesh would mishandle are refused, naming the file", "[mesh_io]") {
  TempDir dir;
  require_rejected(dir.path + "/missing.obj", "no such file");
  require_rejected(dir.write("empty.obj", ""), "empty");
  fs::create_directory(dir.path + "/folder.obj");
  require_rejected(dir.path + "/folder.obj", "directory");
  require_rejected(dir.write("mesh.xyz", tetra_obj()), "unknown mesh format");
  require_rejected(dir.write("noextension", tetra_obj()), "unknown mesh format");

  // STL: a binary file whose size disagrees with its count.
  const std::string stl = tetra_stl();
  require_rejected(dir.write("truncated.stl", stl.substr(0, stl.size() - 7)), "truncated");
  std::string overcount = stl;
  const uint32_t huge = 1000000000;
  std::memcpy(overcount.data() + 80, &huge, 4);
  require_rejected(dir.write("overcount.stl", overcount));

  // OFF: counts far beyond the file, a face with a huge vertex count, an index out of range.
  require_rejected(dir.write("billion.off", "OFF\n1000000000 1 0\n0 0 0\n"), "1000000000");
  require_rejected(dir.write("faces.off", "OFF\n3 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  require_rejected(dir.write("bigface.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n"));
  require_rejected(dir.write("index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "vertex");
  require_rejected(dir.write("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"), "vertex 1");
  require_rejected(dir.write("inline.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  require_rejected(dir.write("binary.off", "OFF BINARY\n"), "binary OFF");
  // COFF float colours outside [0, 1] (undefined behaviour in OpenMesh's float-to-byte cast), or not numbers.
  const std::string coff_faces = "1 0 0\n0 1 0\n3 0 1 2\n";
  require_rejected(dir.write("bright.off", "COFF\n3 1 0\n0 0 0 1.5 0.5 0\n" + coff_faces), "vertex 0: float colour");
  require_rejected(dir.write("dark.off", "COFF\n3 1 0\n0 0 0 0.5 -0.1 0 1\n" + coff_faces), "vertex 0: float colour");
  require_rejected(dir.write("word.off", "COFF\n3 1 0\n0 0 0 0.5 red 0\n" + coff_faces), "vertex 0: float colour");
  // Five or six items are read as three or four floats, whatever they look like.
  require_rejected(dir.write("five.off", "COFF\n3 1 0\n0 0 0 12 1 0 5 1\n" + coff_faces), "vertex 0: float colour");
  {  // in range, and integer channels (0..255, converted without harm), load
    const std::string ok = dir.write("colours.off", "COFF\n3 1 0\n0 0 0 1.0 0.5 0\n1 0 0 255 128 0\n0 1 0 0.25 1 1\n3 0 1 2\n");
    REQUIRE(load_mesh(ok).colors.size() == 3);
  }

  // OBJ: out-of-range, zero and too-negative indices, a broken vertex line.
  require_rejected(dir.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), "beyond");
  require_rejected(dir.write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), "bad face corner");
  require_rejected(dir.write("relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"), "relative");
  require_rejected(dir.write("normal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n"), "normal");
  require_rejected(dir.write("vertex.obj", "v 0 zero 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "line 1");
  require_rejected(dir.write("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "no faces");

  // PLY: a header OpenMesh would loop on, counts beyond the file, lists running off the end.
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\n";
  std::string body;
  for (int i = 0; i < 9; ++i) append(body, float(i == 3 || i == 7));
  require_rejected(dir.write("noend.ply", head), "end_header");
  require_rejected(dir.write("version.ply", "ply\nformat ascii one\nend_header\n"), "format");  // reader would spin
  require_rejected(dir.write("info.ply", "ply\nformat ascii 1.0\nobj_info no element here\nend_header\n"),
                   "'element' inside");
  require_rejected(dir.write("count.ply",
                             "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\n"
                             "property float y\nproperty float z\nend_header\n0 0 0\n"));
  std::string long_list = head + "end_header\n" + body;
  append(long_list, uint8_t{200});  // 200 indices promised, 3 given
  for (int32_t v : {0, 1, 2}) append(long_list, v);
  require_rejected(dir.write("list.ply", long_list), "past the end");
  std::string bad_index = head + "end_header\n" + body;
  append(bad_index, uint8_t{3});
  for (int32_t v : {0, 1, 7}) append(bad_index, v);
  require_rejected(dir.write("index.ply", bad_index), "refers to vertex");
  std::string good = head + "end_header\n" + body;
  append(good, uint8_t{3});
  for (int32_t v : {0, 1, 2}) append(good, v);
  CHECK(load_mesh(dir.write("good.ply", good)).triangles.size() == 1);  // the same file, intact, loads

  // OpenMesh finds binary PLY data by a fixed offset from the last header token: a comment or trailing spaces
  // just before end_header shift it. CRLF line ends are fine.
  auto with_tail = [&](const std::string& tail) {
    std::string file = head.substr(0, head.size() - 1) + tail + body;
    append(file, uint8_t{3});
    for (int32_t v : {0, 1, 2}) append(file, v);
    return file;
  };
  require_rejected(dir.write("comment.ply", with_tail("\ncomment last\nend_header\n")), "end_header");
  require_rejected(dir.write("space.ply", with_tail(" \nend_header\n")), "end_header");
  const HostMesh crlf = load_mesh(dir.write("crlf.ply", with_tail("\r\nend_header\r\n")));
  REQUIRE(crlf.positions.size() == 3);
  CHECK(crlf.positions[1] == Vec3{1, 0, 0});

  // Non-finite coordinates: NaN in a binary STL, a float overflow in OBJ (OpenMesh reads OBJ into floats).
  std::vector<std::array<Vec3, 3>> nan_triangle = {{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, std::nan(""), 0}}};
  std::string nan_ply = head + "end_header\n" + body;  // a NaN the reader lets through
  const float nan = std::nanf("");
  std::memcpy(nan_ply.data() + head.size() + 11 + 4 * 4, &nan, 4);
  append(nan_ply, uint8_t{3});
  for (int32_t v : {0, 1, 2}) append(nan_ply, v);
  require_rejected(dir.write("nan.ply", nan_ply), "vertex 1 has a non-finite coordinate");
  require_rejected(dir.write("nan.stl", binary_stl(nan_triangle)), "non-finite coordinate");
  require_rejected(dir.write("inf.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n"), "line 2");
  require_rejected(dir.write("big.ply",
                             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                             "end_header\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n"),
                   "out of range");

  // Garbage bytes under every extension.
  std::mt19937 random(7);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(random());
  for (const char* ext : {".obj", ".off", ".ply", ".stl", ".fxm"})
    require_rejected(dir.write(std::string("garbage") + ext, garbage));
}

TEST_CASE("the report counts unused vertices, degenerate faces and edge kinds", "[mesh_io]") {
  HostMesh mesh;
  // A square of two triangles (0 1 2, 0 2 3), a third triangle on edge 0-2 (non-manifold: three faces),
  // a collinear triangle (degenerate by area), a repeated-index triangle, and an unused vertex 7.
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}, {2, 0, 0}, {3, 0, 0}, {9, 9, 9}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 4, 2}, {1, 5, 6}, {3, 3, 1}};
  compute_vertex_normals(mesh);
  const MeshReport r = inspect_mesh(mesh, false);
  CHECK(r.vertices == 8);
  CHECK(r.triangles == 5);
  CHECK(r.unused_vertices == 1);
  CHECK(r.degenerate_faces == 2);
  CHECK(r.non_manifold_edges == 1);
  // Edges: 0-2 has three faces; 0-1 1-2 2-3 3-0 0-4 4-2 one each; 1-5 5-6 6-1 one each.
  CHECK(r.boundary_edges == 9);
  CHECK(r.min == Vec3{0, 0, 0});
  CHECK(r.max == Vec3{9, 9, 9});
  CHECK_FALSE(r.had_normals);
  for (const auto& n : mesh.normals) CHECK(length(n) == Approx(1.0));
}

TEST_CASE("a non-manifold edge in a file survives OpenMesh's splitting", "[mesh_io]") {
  // Three triangles on edge 0-1: OpenMesh puts the third on copies of its vertices, the loader folds them back.
  TempDir dir;
  const std::string off = "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  const HostMesh mesh = load_mesh(dir.write("fin.off", off));
  CHECK(mesh.positions.size() == 5);
  REQUIRE(mesh.triangles.size() == 3);
  CHECK(mesh.triangles[2] == std::array<uint32_t, 3>{0, 1, 4});
  const MeshReport r = inspect_mesh(mesh);
  CHECK(r.non_manifold_edges == 1);
  CHECK(r.boundary_edges == 6);
  CHECK(r.unused_vertices == 0);
}

TEST_CASE("OBJ output loads back with its normals", "[mesh_io]") {
  TempDir dir;
  HostMesh mesh;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> coordinate(-5, 5);
  for (int i = 0; i < 30; ++i) mesh.positions.push_back({coordinate(random), coordinate(random), coordinate(random)});
  for (uint32_t i = 0; i + 2 < 30; ++i) mesh.triangles.push_back({i, i + 1, i + 2});
  compute_vertex_normals(mesh);
  const std::string path = dir.path + "/out.obj";
  write_obj(path, mesh);
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}) == 1);  // no temporary left
  bool had_normals = false;
  const HostMesh back = load_mesh(path, &had_normals);
  CHECK(had_normals);
  REQUIRE(back.positions.size() == mesh.positions.size());
  REQUIRE(back.triangles == mesh.triangles);
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    for (size_t k = 0; k < 3; ++k) {
      CHECK(back.positions[i][k] == Approx(mesh.positions[i][k]).margin(1e-5));  // OpenMesh reads OBJ as float
      CHECK(back.normals[i][k] == Approx(mesh.normals[i][k]).margin(1e-6));
    }
  CHECK_THROWS_AS(write_obj(dir.path + "/no/such/dir/out.obj", mesh), ToolError);
}

TEST_CASE("Wuson.off loads and simplifies to about 1000 faces", "[mesh_io]") {
  const std::string path = "/usr/share/assimp/models/OFF/Wuson.off";
  if (!fs::exists(path)) {
    WARN("skipped: " << path << " is not installed (package assimp-testmodels)");
    return;
  }
  bool had_normals = true;
  const HostMesh mesh = load_mesh(path, &had_normals);
  CHECK_FALSE(had_normals);
  REQUIRE(mesh.triangles.size() > 3000);
  const HostMesh simple = simplify_mesh(mesh, 1000);
  CHECK(simple.triangles.size() <= 1000);
  CHECK(simple.triangles.size() >= 996);
  CHECK(simple.positions.size() < mesh.positions.size());
  REQUIRE(simple.normals.size() == simple.positions.size());
  for (const auto& n : simple.normals) CHECK(length(n) == Approx(1.0).epsilon(1e-12));
  for (const auto& t : simple.triangles)
    for (uint32_t v : t) CHECK(v < simple.positions.size());
  // The shape survives: same bounding box to within a few percent.
  const MeshReport before = inspect_mesh(mesh), after = inspect_mesh(simple);
  for (size_t k = 0; k < 3; ++k) {
    const double extent = before.max[k] - before.min[k];
    CHECK(std::fabs(after.min[k] - before.min[k]) < 0.05 * extent);
    CHECK(std::fabs(after.max[k] - before.max[k]) < 0.05 * extent);
  }
}

TEST_CASE("damaged files are refused or loaded, never crash", "[mesh_io]") {
  // Every file here is a valid one with a few bytes changed or cut off: loading must end in a mesh or a ToolError.
  TempDir dir;
  std::string ply_binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty float z\nelement face 4\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (const auto& v : tetra)
    for (double c : v) append(ply_binary, static_cast<float>(c));
  for (const auto& f : tetra_faces) {
    append(ply_binary, uint8_t{3});
    for (int v : f) append(ply_binary, int32_t{v});
  }
  const std::vector<std::pair<std::string, std::string>> originals = {
      {".obj", tetra_obj()}, {".off", tetra_off()}, {".ply", tetra_ply()}, {".ply", ply_binary}, {".stl", tetra_stl()}};
  std::mt19937 random(11);
  int loaded = 0, refused = 0;
  for (const auto& [ext, original] : originals) {
    for (int round = 0; round < 150; ++round) {
      std::string damaged = original;
      const int changes = 1 + int(random() % 4);
      for (int c = 0; c < changes; ++c) {
        const size_t at = random() % damaged.size();
        switch (random() % 4) {
          case 0: damaged[at] = static_cast<char>(random()); break;        // any byte
          case 1: damaged[at] = "0123456789-. \n/"[random() % 15]; break;  // plausible text
          case 2: damaged.resize(std::max<size_t>(at, 1)); break;          // cut off
          default: damaged.insert(at, std::to_string(random())); break;    // a long number
        }
      }
      const std::string path = dir.write("damaged" + ext, damaged);
      try {
        const HostMesh mesh = load_mesh(path);
        for (const auto& t : mesh.triangles)
          for (uint32_t v : t) REQUIRE(v < mesh.positions.size());
        ++loaded;
      } catch (const ToolError& e) {
        REQUIRE(std::string(e.what()).rfind(path + ": ", 0) == 0);
        ++refused;
      }
    }
  }
  CHECK(refused > 0);
  CHECK(loaded > 0);
}
