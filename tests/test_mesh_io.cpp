// SPDX-License-Identifier: MIT
// Mesh import (each format, with and without normals; the file read once, its first kilobytes checked), texture
// coordinates (OBJ corners, seams, PLY vertices), the guards in front of OpenMesh, the mesh report, simplification
// (never growing a mesh), mesh --faces and OBJ output.
#include <catch2/catch.hpp>

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bake.h"
#include "commands.h"
#include "fixel/mesh.h"
#include "mesh_gen.h"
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

// What load_mesh(path) did in a forked child: "loaded N triangles", the ToolError's message, or "no answer" when the
// child hung (it is ended by an alarm after 10 s). path is a FIFO this process feeds with `bytes` once; with
// hold_open the writing end stays open after them, so a reader that wants more than it was sent waits forever.
std::string load_through_fifo(const std::string& path, const std::string& bytes, bool hold_open) {
  REQUIRE(bytes.size() < 60000);  // fits a pipe's buffer: the writes below never block
  REQUIRE(::mkfifo(path.c_str(), 0600) == 0);
  int answer[2];
  REQUIRE(::pipe(answer) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(answer[0]);
    ::alarm(10);
    std::string outcome;
    try {
      outcome = "loaded " + std::to_string(load_mesh(path).triangles.size()) + " triangles";
    } catch (const std::exception& e) {
      outcome = e.what();
    }
    (void)!::write(answer[1], outcome.data(), outcome.size());
    ::_exit(0);  // not exit(): the parent's Catch session must not run on in the child
  }
  ::close(answer[1]);
  // The writing end opens once the child has opened the reading end; a child that never does is given 10 s.
  int fifo = -1;
  for (int tries = 0; fifo < 0 && tries < 10000; ++tries) {
    fifo = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fifo < 0) ::usleep(1000);
  }
  const auto old_pipe_handler = ::signal(SIGPIPE, SIG_IGN);  // a reader that stops early closes its end
  if (fifo >= 0) {
    (void)!::write(fifo, bytes.data(), bytes.size());
    if (!hold_open) ::close(fifo);
  }
  std::string outcome;
  char buffer[512];
  for (ssize_t n; (n = ::read(answer[0], buffer, sizeof buffer)) != 0;)
    if (n > 0) outcome.append(buffer, size_t(n));
  ::close(answer[0]);
  if (fifo >= 0 && hold_open) ::close(fifo);
  ::signal(SIGPIPE, old_pipe_handler);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return outcome.empty() ? "no answer" : outcome;
}

// text as UTF-16 little-endian (ASCII only), with or without a byte-order mark.
std::string utf16(const std::string& text, bool mark) {
  std::string out = mark ? "\xFF\xFE" : "";
  for (char c : text) out += std::string{c, '\0'};
  return out;
}

// An ASCII STL of the tetrahedron.
std::string tetra_ascii_stl() {
  std::string s = "solid tetra\n";
  for (const auto& f : tetra_faces) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int v : f) s += line("vertex", tetra[size_t(v)][0], tetra[size_t(v)][1], tetra[size_t(v)][2]);
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid tetra\n";
}

// Runs `fixel-sim mesh ARGS` in this process; returns what it printed on standard output.
std::string run_mesh_command(const std::string& args) {
  CLI::App app;
  app.require_subcommand(1);
  add_mesh_command(app);
  std::fflush(stdout);
  FILE* capture = std::tmpfile();
  REQUIRE(capture != nullptr);
  const int saved = ::dup(1);
  ::dup2(::fileno(capture), 1);
  try {
    app.parse("mesh " + args, false);
  } catch (...) {
    std::fflush(stdout);
    ::dup2(saved, 1);
    throw;
  }
  std::fflush(stdout);
  ::dup2(saved, 1);
  ::close(saved);
  std::string out;
  std::rewind(capture);
  for (int c; (c = std::fgetc(capture)) != EOF;) out += static_cast<char>(c);
  std::fclose(capture);
  return out;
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
    CHECK(mesh.uvs.empty());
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
  fs::create_symlink("loop-b.obj", dir.path + "/loop-a.obj");
  fs::create_symlink("loop-a.obj", dir.path + "/loop-b.obj");
  require_rejected(dir.path + "/loop-a.obj", "symbolic links");  // not "no such file"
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
  // A colour is three or four channels, integers 0..255 or numbers in [0, 1] (OpenMesh read five items as three
  // floats and left a vertex with one or two unset).
  require_rejected(dir.write("five.off", "COFF\n3 1 0\n0 0 0 12 1 0 5 1\n" + coff_faces), "vertex 0: a colour of 3 or 4");
  require_rejected(dir.write("one.off", "COFF\n3 1 0\n0 0 0 7\n" + coff_faces), "vertex 0: a colour of 3 or 4");
  require_rejected(dir.write("byte.off", "COFF\n3 1 0\n0 0 0 256 0 0\n" + coff_faces), "vertex 0: integer colour");
  {  // in range, and integer channels (0..255, converted without harm), load
    const std::string ok = dir.write("colours.off", "COFF\n3 1 0\n0 0 0 1.0 0.5 0\n1 0 0 255 128 0\n0 1 0 0.25 1 1\n3 0 1 2\n");
    const auto colours = load_mesh(ok).colors;
    REQUIRE(colours.size() == 3);
    CHECK(colours[0] == std::array<uint8_t, 4>{255, 128, 0, 255});  // c · 255 + 0.5, truncated
    CHECK(colours[1] == std::array<uint8_t, 4>{255, 128, 0, 255});
    CHECK(colours[2] == std::array<uint8_t, 4>{64, 255, 255, 255});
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

TEST_CASE("a mesh file is read once: a FIFO fed once loads in every format", "[mesh_io]") {
  // A FIFO's bytes can be read only once; a reader that checked the bytes and then opened the file again to parse
  // it would wait forever on the second open.
  TempDir dir;
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{{"t.obj", tetra_obj()},
                                                                                   {"t.off", tetra_off()},
                                                                                   {"t.ply", tetra_ply()},
                                                                                   {"t.stl", tetra_stl()},
                                                                                   {"a.stl", tetra_ascii_stl()}}) {
    INFO(name);
    CHECK(load_through_fifo(dir.file(name), text, false) == "loaded 4 triangles");
  }
}

TEST_CASE("NUL bytes and UTF-16 text are refused as not the format, from the first kilobytes", "[mesh_io]") {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> formats = {
      {".obj", "not an OBJ file"}, {".off", "not an OFF file"}, {".ply", "not a PLY file"}, {".stl", "not an STL file"}};
  SECTION("a 500 MB file of NUL bytes is refused without being read") {
    for (const auto& [ext, message] : formats) {
      const std::string path = dir.file("zeros" + ext);
      const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0600);
      REQUIRE(fd >= 0);
      REQUIRE(::ftruncate(fd, off_t{500} << 20) == 0);  // sparse: no disk used
      ::close(fd);
      const auto start = std::chrono::steady_clock::now();
      require_rejected(path, message + " (only NUL bytes");
      // Reading it all took 6.7 s and 1.5 GB; the first kilobytes take microseconds.
      CHECK(std::chrono::steady_clock::now() - start < std::chrono::milliseconds(500));
    }
  }
  SECTION("a reader of text formats stops after the first kilobytes of NULs") {
    // The FIFO stays open after 50,000 NULs: a reader that wanted the rest would never return.
    for (const auto& [ext, message] : formats) {
      if (ext == ".stl") continue;  // a binary STL is told from its size, which a FIFO has only at its end
      INFO(ext);
      CHECK(load_through_fifo(dir.file("held" + ext), std::string(50000, '\0'), true).find(message + " (only NUL") !=
            std::string::npos);
    }
  }
  SECTION("UTF-16 text, with or without a byte-order mark") {
    const std::vector<std::string> texts = {tetra_obj(), tetra_off(), tetra_ply(), tetra_ascii_stl()};
    for (size_t i = 0; i < formats.size(); ++i)
      for (const bool mark : {true, false}) {
        INFO(formats[i].first << (mark ? " with" : " without") << " a mark");
        require_rejected(dir.write("wide" + formats[i].first, utf16(texts[i], mark)), formats[i].second + " (UTF-16");
      }
  }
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

TEST_CASE("simplification never grows a mesh: non-manifold meshes on the 7 vertices of a double bowtie", "[mesh_io]") {
  // Faces OpenMesh's half-edge structure cannot take (non-manifold, or wound against their neighbours) went onto
  // copies of their vertices for the decimator and came back as extra vertices and boundary edges: a 7-vertex mesh
  // of 5 triangles came back with 12 vertices and 12 boundary edges. Every small mesh on these 7 vertices, at
  // every target, must come back with no more vertices, boundary edges or triangles than it had.
  HostMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, -1, 0}};
  std::mt19937 random(5);
  for (int round = 0; round < 1000; ++round) {
    mesh.triangles = {{4, 5, 3}, {3, 0, 1}, {4, 3, 0}, {3, 5, 4}, {3, 5, 6}};  // round 0: the one above
    if (round > 0) {
      mesh.triangles.resize(2 + random() % 4);
      for (auto& t : mesh.triangles) {
        do {
          t = {uint32_t(random() % 7), uint32_t(random() % 7), uint32_t(random() % 7)};
        } while (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]);
      }
    }
    compute_vertex_normals(mesh);
    const MeshReport before = inspect_mesh(mesh);
    for (size_t target = 0; target < mesh.triangles.size(); ++target) {
      const HostMesh simple = simplify_mesh(mesh, target);
      const MeshReport after = inspect_mesh(simple);
      INFO("round " << round << ", target " << target);
      REQUIRE(after.vertices <= before.vertices);
      REQUIRE(after.boundary_edges <= before.boundary_edges);
      REQUIRE(after.triangles <= before.triangles);
      for (const auto& t : simple.triangles)
        for (uint32_t v : t) REQUIRE(v < simple.positions.size());
    }
  }
}

TEST_CASE("mesh --faces reports what simplification did", "[mesh_io]") {
  TempDir dir;
  const std::string small = dir.write("tetra.obj", tetra_obj());
  const std::string untouched = run_mesh_command(small + " --faces 10");
  INFO(untouched);
  CHECK(untouched.find("not simplified: the mesh has 4 faces, no more than --faces 10") != std::string::npos);
  CHECK(untouched.find("simplified to") == std::string::npos);  // it said "simplified to about 10 faces"

  const std::string sphere = dir.path + "/sphere.obj";
  write_obj(sphere, make_icosphere(2, 1));  // 320 faces
  const size_t faces = simplify_mesh(load_mesh(sphere), 100).triangles.size();
  const std::string simplified = run_mesh_command(sphere + " --faces 100");
  INFO(simplified);
  CHECK(simplified.find("simplified to " + std::to_string(faces) + " faces (--faces 100): ") != std::string::npos);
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
  // A stated test dependency (tools/deps.sh installs it, CI runs deps.sh): missing, the test fails, unless
  // FIXEL_NO_ASSIMP_MODELS is set by someone who chose to go without it.
  const std::string path = "/usr/share/assimp/models/OFF/Wuson.off";
  if (!fs::exists(path) && std::getenv("FIXEL_NO_ASSIMP_MODELS") != nullptr) {
    WARN("skipped as FIXEL_NO_ASSIMP_MODELS asks: " << path << " is not installed (package assimp-testmodels)");
    return;
  }
  INFO(path << " comes with the package assimp-testmodels (tools/deps.sh)");
  REQUIRE(fs::exists(path));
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

namespace {

using Uv = std::array<double, 2>;
using Corner = std::pair<Vec3, Uv>;  // a face corner's position and (s, t)

// The triangles as sets of corners, which neither the loader's vertex numbers nor its corner order change.
std::multiset<std::set<Corner>> corner_sets(const HostMesh& mesh) {
  REQUIRE(mesh.uvs.size() == mesh.positions.size());
  std::multiset<std::set<Corner>> sets;
  for (const auto& t : mesh.triangles) {
    std::set<Corner> corners;
    for (const uint32_t v : t) corners.insert({mesh.positions[v], mesh.uvs[v]});
    sets.insert(corners);
  }
  return sets;
}

// An OBJ file of positions, vt records and triangles of (v, vt) corners (1-based), and the corner sets it must give:
// (s, t) = (u, 1 − v).
struct TexturedObj {
  std::vector<Vec3> positions;
  std::vector<Uv> records;
  std::vector<std::array<std::array<int, 2>, 3>> faces;

  std::string text() const {
    std::string s;
    for (const auto& p : positions) s += line("v", p[0], p[1], p[2]);
    char vt[64];
    for (const auto& r : records) {
      std::snprintf(vt, sizeof vt, "vt %.17g %.17g\n", r[0], r[1]);
      s += vt;
    }
    for (const auto& f : faces) {
      s += "f";
      for (const auto& c : f) {  // appended piece by piece: GCC 12's -Wrestrict misfires on " " + to_string(...)
        s += ' ';
        s += std::to_string(c[0]);
        s += '/';
        s += std::to_string(c[1]);
      }
      s += "\n";
    }
    return s;
  }
  std::multiset<std::set<Corner>> expected() const {
    std::multiset<std::set<Corner>> sets;
    for (const auto& f : faces) {
      std::set<Corner> corners;
      for (const auto& c : f) {
        const Uv& r = records[size_t(c[1] - 1)];
        corners.insert({positions[size_t(c[0] - 1)], {r[0], 1 - r[1]}});
      }
      sets.insert(corners);
    }
    return sets;
  }
};

// Two triangles on the edge of vertices 2 and 3; the second names vt 4 and 5 there (the first names vt 3 and 2).
TexturedObj two_triangles(const Uv& at_3, const Uv& at_2) {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}},
          {{0.125, 0.25}, {0.875, 0.25}, {0.125, 0.75}, at_3, at_2, {0.875, 0.75}},
          {{{{1, 1}, {2, 2}, {3, 3}}}, {{{2, 5}, {4, 6}, {3, 4}}}}};
}

}  // namespace

TEST_CASE("OBJ texture coordinates round-trip through import, bake and unbake", "[mesh_io]") {
  TempDir dir;
  // The cube as quads, each face naming vt 1..4 (face 6 by relative indices): each corner, in three faces with
  // three different coordinates, becomes three vertices.
  std::string obj;
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i) {
    corners.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0});
    obj += line("v", corners.back()[0], corners.back()[1], corners.back()[2]);
  }
  const std::vector<Uv> records{{0.123457, 0.2}, {0.9, 0.333333}, {0.8, 0.987654}, {0.05, 0.75}};  // as line() prints
  for (const auto& r : records) obj += line("vt", r[0], r[1]);
  const std::vector<std::array<int, 4>> quads{{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5},
                                              {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
  std::map<Vec3, std::set<Uv>> expected;  // position → the (s, t) its corners name
  for (size_t f = 0; f < quads.size(); ++f) {
    obj += "f";
    for (int k = 0; k < 4; ++k) {
      const int vt = f == 5 ? k - 4 : k + 1;
      obj += " " + std::to_string(quads[f][size_t(k)]) + "/" + std::to_string(vt);
      const Uv& r = records[size_t(k)];
      expected[corners[size_t(quads[f][size_t(k)] - 1)]].insert({r[0], 1 - r[1]});
    }
    obj += "\n";
  }
  const HostMesh mesh = load_mesh(dir.write("cube.obj", obj));
  size_t pairs = 0;
  for (const auto& [position, uvs] : expected) pairs += uvs.size();
  CHECK(mesh.positions.size() == pairs);
  CHECK(mesh.triangles.size() == 12);
  REQUIRE(mesh.uvs.size() == mesh.positions.size());
  // Every triangle of a quad takes the quad's corners' coordinates (OpenMesh's own set only one triangle's).
  std::map<Vec3, std::set<Uv>> got;
  for (const auto& t : mesh.triangles)
    for (const uint32_t v : t) got[mesh.positions[v]].insert(mesh.uvs[v]);
  CHECK(got == expected);
  for (const auto& t : mesh.triangles) {
    std::set<Uv> distinct;
    for (const uint32_t v : t) distinct.insert(mesh.uvs[v]);
    CHECK(distinct.size() == 3);  // three different corners of one quad
  }

  const std::vector<uint8_t> blob = bake_mesh(mesh, "cube.obj");
  const HostMesh back = unbake(blob.data(), blob.size(), "cube.fxm");
  REQUIRE(back.uvs.size() == mesh.uvs.size());
  std::map<Vec3, std::vector<Uv>> baked;
  for (size_t i = 0; i < back.positions.size(); ++i) {
    Vec3 p = back.positions[i];
    for (double& c : p) c = std::round(c);  // the cube's corners, within a quantization step
    baked[p].push_back(back.uvs[i]);
  }
  for (const auto& [position, uvs] : expected) {
    INFO(position[0] << " " << position[1] << " " << position[2]);
    REQUIRE(baked[position].size() == uvs.size());
    for (const Uv& uv : baked[position]) {
      double nearest = 1;
      for (const Uv& want : uvs)
        nearest = std::min(nearest, std::max(std::fabs(uv[0] - want[0]), std::fabs(uv[1] - want[1])));
      CHECK(nearest <= std::ldexp(1.0, -17));
    }
  }
}

TEST_CASE("a vertex faces name with different texture coordinates is split, with the same ones shared", "[mesh_io]") {
  TempDir dir;
  const TexturedObj seam = two_triangles({0.5, 0.5}, {0.625, 0.5});  // vertices 2 and 3 differ between the faces
  const HostMesh split = load_mesh(dir.write("seam.obj", seam.text()));
  CHECK(split.positions.size() == 6);
  CHECK(corner_sets(split) == seam.expected());
  // A split vertex keeps its position and its (smooth) normal.
  for (size_t i = 4; i < 6; ++i) {
    size_t same = 0;
    for (size_t j = 0; j < 4; ++j)
      same += split.positions[j] == split.positions[i] && split.normals[j] == split.normals[i];
    CHECK(same == 1);
  }
  const TexturedObj shared = two_triangles({0.125, 0.75}, {0.875, 0.25});  // the first face's at vertices 3 and 2
  const HostMesh whole = load_mesh(dir.write("shared.obj", shared.text()));
  CHECK(whole.positions.size() == 4);
  CHECK(corner_sets(whole) == shared.expected());
}

TEST_CASE("texture coordinates survive OpenMesh's copies for a non-manifold face", "[mesh_io]") {
  // Three triangles on edge 1-2: OpenMesh puts the third on copies of its vertices.
  TempDir dir;
  const TexturedObj fin{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                        {{0.1, 0.1}, {0.2, 0.1}, {0.3, 0.1}, {0.4, 0.2}, {0.5, 0.2}, {0.6, 0.2},
                         {0.7, 0.3}, {0.8, 0.3}, {0.9, 0.3}},
                        {{{{1, 1}, {2, 2}, {3, 3}}}, {{{2, 4}, {1, 5}, {4, 6}}}, {{{1, 7}, {2, 8}, {5, 9}}}}};
  const HostMesh mesh = load_mesh(dir.write("fin.obj", fin.text()));
  CHECK(corner_sets(mesh) == fin.expected());
  CHECK(mesh.positions.size() == 9);  // vertices 1 and 2 in three faces with three coordinates each
}

TEST_CASE("PLY vertex texture coordinates load under each name, ASCII and binary", "[mesh_io]") {
  TempDir dir;
  const std::vector<Uv> uv{{0, 0}, {0.25, 0.5}, {1, 0.75}, {0.5, 1}};
  std::map<Vec3, Uv> expected;
  for (size_t i = 0; i < 4; ++i) expected[tetra[i]] = {uv[i][0], 1 - uv[i][1]};
  auto check = [&](const HostMesh& mesh) {
    check_tetra(mesh);
    REQUIRE(mesh.uvs.size() == 4);
    for (size_t i = 0; i < 4; ++i) CHECK(mesh.uvs[i] == expected[mesh.positions[i]]);
  };
  for (const auto& [u, v] : std::vector<std::pair<std::string, std::string>>{
           {"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}}) {
    INFO(u);
    std::string ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                      "property float ";
    ply += u;
    ply += "\nproperty float ";
    ply += v;
    ply += "\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n";
    for (size_t i = 0; i < 4; ++i) ply += line(tetra[i][0], tetra[i][1], tetra[i][2], uv[i][0], uv[i][1]);
    for (const auto& f : tetra_faces) ply += line(3, f[0], f[1], f[2]);
    check(load_mesh(dir.write("t-" + u + ".ply", ply)));
  }
  // Binary, renamed in place: the body must stay where the reader looks for it.
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                    "property float z\nproperty float texture_u\nproperty float texture_v\nelement face 4\n"
                    "property list uchar int vertex_indices\nend_header\n";
  for (size_t i = 0; i < 4; ++i) {
    for (double c : tetra[i]) append(ply, float(c));
    append(ply, float(uv[i][0]));
    append(ply, float(uv[i][1]));
  }
  for (const auto& f : tetra_faces) {
    append(ply, uint8_t{3});
    for (int index : f) append(ply, int32_t(index));
  }
  check(load_mesh(dir.write("binary.ply", ply)));

  const std::string header = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                             "property float z\n";
  std::string body = "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
  for (size_t i = 0; i < 4; ++i) body += line(tetra[i][0], tetra[i][1], tetra[i][2], 0.5);
  for (const auto& f : tetra_faces) body += line(3, f[0], f[1], f[2]);
  require_rejected(dir.write("u-only.ply", header + "property float u\n" + body), "need both u and v");
}

TEST_CASE("bad OBJ texture coordinates are refused with the line and the problem", "[mesh_io]") {
  TempDir dir;
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::string vt = "vt 0 0\nvt 1 0\nvt 0 1\n";
  auto refused = [&](const std::string& name, const std::string& text, const std::string& message) {
    const std::string path = dir.write(name, text);
    try {
      load_mesh(path);
      FAIL("loaded " << name);
    } catch (const ToolError& e) {
      CHECK(std::string(e.what()) == path + ": " + message);
    }
  };
  refused("word.obj", v + "vt 0.5 abc\n" + "f 1/1 2/1 3/1\n", "line 4: 'abc' is not a number");
  refused("one.obj", v + "vt 0.5\n" + "f 1/1 2/1 3/1\n", "line 4: vt needs two or three numbers");
  refused("four.obj", v + "vt 0.5 0.5 0 1\n" + "f 1/1 2/1 3/1\n", "line 4: vt needs two or three numbers");
  refused("float.obj", v + "vt 1e39 0\n" + "f 1/1 2/1 3/1\n", "line 4: '1e39' is out of range");
  refused("beyond.obj", v + vt + "f 1/1 2/2 3/4\n", "line 7: texture coordinate index 4 is beyond the 3 in the file");
  refused("before.obj", v + vt + "f 1/1 2/2 3/-4\n",
          "line 7: relative texture coordinate index -4 reaches before the first");
  refused("zero.obj", v + vt + "f 1/1 2/2 3/0\n", "line 7: bad face corner '3/0'");
  refused("mixed.obj", v + vt + "f 1/1 2/2 3/3\nf 1 3 2\n",
          "some face corners have texture coordinates and some do not");
  refused("mixed-face.obj", v + vt + "f 1/1 2/2 3//1\nvn 0 0 1\n",
          "some face corners have texture coordinates and some do not");
  refused("far.obj", v + "vt 32768 0\n" + "f 1/1 2/1 3/1\n",
          "texture coordinate (32768, 0) is outside the Q16.16 range: |s| and |t| = |1 - v| must be below 32768");
  refused("far-t.obj", v + "vt 0 -32767\n" + "f 1/1 2/1 3/1\n",
          "texture coordinate (0, -32767) is outside the Q16.16 range: |s| and |t| = |1 - v| must be below 32768");
  // Within range: t = 1 − v, so v may reach 32768 upwards; a w is read and ignored; vt no face uses are no uvs.
  CHECK(load_mesh(dir.write("near.obj", v + "vt -32767.5 32768.5 0.25\n" + "f 1/1 2/1 3/1\n")).uvs[0] ==
        Uv{-32767.5, -32767.5});
  CHECK(load_mesh(dir.write("unused.obj", v + vt + "f 1 2 3\n")).uvs.empty());
}

TEST_CASE("OBJ output writes vt and v/vt/vn corners that load back", "[mesh_io]") {
  TempDir dir;
  const HostMesh mesh = generate_mesh("uv-sphere");
  const std::string text = obj_text(mesh);
  CHECK(text.find("\nvt 0.015625 1\n") != std::string::npos);  // the north pole's first: OBJ's v = 1 − t
  CHECK(text.find("\nf 1/1/1 ") != std::string::npos);
  const std::string path = dir.file("sphere.obj");
  write_obj(path, mesh);
  const HostMesh back = load_mesh(path);
  REQUIRE(back.positions.size() == mesh.positions.size());
  REQUIRE(back.triangles == mesh.triangles);
  REQUIRE(back.uvs.size() == mesh.uvs.size());
  for (size_t i = 0; i < mesh.uvs.size(); ++i)
    for (size_t k = 0; k < 2; ++k) REQUIRE(back.uvs[i][k] == Approx(mesh.uvs[i][k]).margin(1e-9));
  CHECK_THROWS_AS(simplify_mesh(mesh, 100), ToolError);  // the decimator would drop them
}
