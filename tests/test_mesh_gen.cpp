// SPDX-License-Identifier: MIT
// Tests of the procedural meshes: counts, orientation, watertightness, normals, texture coordinates, terrain
// determinism, and the `generate` subcommand's OBJ output.
#include <catch2/catch.hpp>

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "commands.h"
#include "mesh_gen.h"
#include "mesh_io.h"
#include "mesh_uv.h"
#include "temp_dir.h"
#include "tool_error.h"

using namespace fixel::host;
using glm::dvec3;
using fixel::test::TempDir;

namespace {

dvec3 position(const HostMesh& mesh, uint32_t i) {
  const auto& p = mesh.positions[i];
  return {p[0], p[1], p[2]};
}

dvec3 normal(const HostMesh& mesh, uint32_t i) {
  const auto& n = mesh.normals[i];
  return {n[0], n[1], n[2]};
}

dvec3 face_normal(const HostMesh& mesh, const std::array<uint32_t, 3>& t) {
  const dvec3 a = position(mesh, t[0]);
  return glm::cross(position(mesh, t[1]) - a, position(mesh, t[2]) - a);
}

dvec3 centroid(const HostMesh& mesh, const std::array<uint32_t, 3>& t) {
  return (position(mesh, t[0]) + position(mesh, t[1]) + position(mesh, t[2])) / 3.0;
}

// Twice the signed area of a triangle's texture coordinates in (s, t), t down: negative when the texture reads
// counter-clockwise as the triangle does seen from the front, so that the image is not mirrored.
double uv_area(const HostMesh& mesh, const std::array<uint32_t, 3>& t) {
  const auto& a = mesh.uvs[t[0]];
  const auto& b = mesh.uvs[t[1]];
  const auto& c = mesh.uvs[t[2]];
  return (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
}

// What every generated mesh must satisfy: consistent array sizes, indices in range, unit normals, no degenerate
// triangles, each triangle's winding agreeing with its vertex normals (counter-clockwise seen from the front), and
// texture coordinates, if any, not mirrored and within [0, uv_limit] (1 unless the texture repeats).
void check_well_formed(const HostMesh& mesh, double uv_limit = 1) {
  REQUIRE(mesh.normals.size() == mesh.positions.size());
  REQUIRE((mesh.colors.empty() || mesh.colors.size() == mesh.positions.size()));
  REQUIRE((mesh.uvs.empty() || mesh.uvs.size() == mesh.positions.size()));
  for (const auto& uv : mesh.uvs)
    for (double x : uv) REQUIRE((x >= 0 && x <= uv_limit));
  if (!mesh.uvs.empty())
    for (const auto& t : mesh.triangles) REQUIRE(uv_area(mesh, t) < 0);
  REQUIRE(!mesh.triangles.empty());
  for (const auto& n : mesh.normals) REQUIRE(std::abs(glm::length(dvec3{n[0], n[1], n[2]}) - 1) < 1e-12);
  for (const auto& t : mesh.triangles) {
    for (uint32_t i : t) REQUIRE(i < mesh.positions.size());
    const dvec3 n = face_normal(mesh, t);
    REQUIRE(glm::length(n) > 0);
    REQUIRE(glm::dot(n, normal(mesh, t[0]) + normal(mesh, t[1]) + normal(mesh, t[2])) > 0);
  }
}

// Each vertex's index after merging vertices at exactly the same position (flat-shaded meshes split them).
std::vector<uint32_t> weld(const HostMesh& mesh) {
  std::map<std::array<double, 3>, uint32_t> first;
  std::vector<uint32_t> welded;
  for (const auto& p : mesh.positions) welded.push_back(first.try_emplace(p, uint32_t(first.size())).first->second);
  return welded;
}

size_t distinct_positions(const HostMesh& mesh) {
  return std::set<std::array<double, 3>>(mesh.positions.begin(), mesh.positions.end()).size();
}

// Closed and consistently oriented: every directed edge occurs once and its reverse once, so every undirected edge
// is used by exactly two triangles that traverse it in opposite directions. Vertices are first mapped by `ids`.
bool watertight(const HostMesh& mesh, const std::vector<uint32_t>& ids) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{ids[t[size_t(k)]], ids[t[size_t((k + 1) % 3)]]}];
  for (const auto& [edge, uses] : directed)
    if (uses != 1 || directed.count({edge.second, edge.first}) == 0 || directed.at({edge.second, edge.first}) != 1)
      return false;
  return true;
}

bool watertight_by_index(const HostMesh& mesh) {
  std::vector<uint32_t> ids(mesh.positions.size());
  for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
  return watertight(mesh, ids);
}

// For a convex mesh around the origin, outward means the face normal points away from the origin.
void check_outward_convex(const HostMesh& mesh) {
  for (const auto& t : mesh.triangles) REQUIRE(glm::dot(face_normal(mesh, t), centroid(mesh, t)) > 0);
}

void run_cli(const std::vector<std::string>& args) {
  CLI::App app;
  app.require_subcommand(1);
  add_generate_command(app);
  std::vector<const char*> argv{"fixel-sim"};
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(int(argv.size()), argv.data());
}

}  // namespace

TEST_CASE("icosphere counts follow 10*4^n+2 vertices and 20*4^n triangles") {
  for (int level = 0; level <= 4; ++level) {
    const HostMesh mesh = make_icosphere(level, 2.5);
    const size_t four_n = size_t{1} << (2 * level);
    CHECK(mesh.positions.size() == 10 * four_n + 2);
    CHECK(mesh.triangles.size() == 20 * four_n);
    CHECK(distinct_positions(mesh) == mesh.positions.size());  // vertices are shared, never duplicated
  }
  const HostMesh level4 = make_icosphere(4, 1);
  CHECK(level4.positions.size() == 2562);
  CHECK(level4.triangles.size() == 5120);
}

TEST_CASE("icosphere is a closed outward sphere with normals = position / radius") {
  for (int level : {0, 1, 3}) {
    const double radius = 1.75;
    const HostMesh mesh = make_icosphere(level, radius);
    check_well_formed(mesh);
    check_outward_convex(mesh);
    CHECK(watertight_by_index(mesh));
    for (uint32_t i = 0; i < mesh.positions.size(); ++i) {
      REQUIRE(glm::length(position(mesh, i)) == Approx(radius).epsilon(1e-12));
      REQUIRE(glm::length(position(mesh, i) / radius - normal(mesh, i)) < 1e-12);
    }
  }
}

TEST_CASE("cube has 24 vertices, 12 triangles, flat normals and closes up") {
  const double half = 0.75;
  const HostMesh mesh = make_cube(half);
  CHECK(mesh.positions.size() == 24);
  CHECK(mesh.triangles.size() == 12);
  CHECK(distinct_positions(mesh) == 8);
  check_well_formed(mesh);
  check_outward_convex(mesh);
  CHECK(watertight(mesh, weld(mesh)));
  CHECK_FALSE(watertight_by_index(mesh));  // faces do not share vertices: the edges are sharp
  for (const auto& p : mesh.positions)
    for (double c : p) REQUIRE(std::abs(c) == half);
  for (const auto& t : mesh.triangles) {
    const dvec3 n = glm::normalize(face_normal(mesh, t));
    for (uint32_t i : t) REQUIRE(glm::length(normal(mesh, i) - n) < 1e-12);
  }
}

TEST_CASE("cube faces each hold the whole texture, upright, seen from outside") {
  const double half = 0.5;
  const HostMesh mesh = make_cube(half);
  REQUIRE(mesh.uvs.size() == 24);
  check_well_formed(mesh);  // not mirrored
  for (uint32_t face = 0; face < 6; ++face) {
    std::set<std::array<double, 2>> corners;
    for (uint32_t i = 4 * face; i < 4 * face + 4; ++i) {
      corners.insert(mesh.uvs[i]);
      const dvec3 p = position(mesh, i) / half, n = normal(mesh, i);
      // Image up: +Y on the sides, -Z on the top, +Z on the bottom.
      const double up = n.y == 0 ? p.y : -n.y * p.z;
      REQUIRE(mesh.uvs[i][1] == (1 - up) / 2);
    }
    CHECK(corners == std::set<std::array<double, 2>>{{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  }
  // The front face (+Z), seen from +Z: its top-left corner (-x, +y) is the image's (0, 0).
  for (uint32_t i = 0; i < 24; ++i)
    if (normal(mesh, i) == dvec3{0, 0, 1} && mesh.positions[i][0] < 0 && mesh.positions[i][1] > 0)
      CHECK(mesh.uvs[i] == std::array<double, 2>{0, 0});
}

TEST_CASE("uv sphere: closed once its seam and poles are welded, t from the north pole, s eastward") {
  const double radius = 1.5;
  const int segments = 12, rings = 7;
  const HostMesh mesh = make_uv_sphere(radius, segments, rings);
  CHECK(mesh.positions.size() == size_t(2 * segments + (rings - 1) * (segments + 1)));
  CHECK(mesh.triangles.size() == size_t(2 * segments * (rings - 1)));
  check_well_formed(mesh);
  check_outward_convex(mesh);
  CHECK(watertight(mesh, weld(mesh)));
  CHECK_FALSE(watertight_by_index(mesh));  // the seam and the poles are split
  CHECK(distinct_positions(mesh) == size_t(2 + (rings - 1) * segments));
  size_t seam_start = 0, seam_end = 0;
  for (uint32_t i = 0; i < mesh.positions.size(); ++i) {
    const dvec3 p = position(mesh, i);
    const double s = mesh.uvs[i][0], t = mesh.uvs[i][1];
    REQUIRE(glm::length(p) == Approx(radius).epsilon(1e-12));
    REQUIRE(glm::length(p / radius - normal(mesh, i)) < 1e-12);
    REQUIRE(t == Approx(std::acos(p.y / radius) / std::numbers::pi).margin(1e-12));
    if (t == 0 || t == 1) continue;  // a pole
    seam_start += s == 0;
    seam_end += s == 1;
    // Eastward: seen from outside with +Y up, s grows to the right (the direction of up × outward).
    double east = std::atan2(-p.z, p.x) / (2 * std::numbers::pi);
    if (east < 0 || (east < 1e-12 && s == 1)) east += 1;
    REQUIRE(s == Approx(east).margin(1e-12));
  }
  CHECK(seam_start == size_t(rings - 1));
  CHECK(seam_end == size_t(rings - 1));
  CHECK_THROWS_AS(make_uv_sphere(1, 2, 4), ToolError);
  CHECK_THROWS_AS(make_uv_sphere(1, 8, 1), ToolError);
  CHECK_THROWS_AS(make_uv_sphere(0, 8, 4), ToolError);
}

TEST_CASE("torus is closed, outward from its core circle, and has major*minor vertices") {
  const double R = 2, r = 0.5;
  const HostMesh mesh = make_torus(R, r, 12, 7);
  CHECK(mesh.positions.size() == 12 * 7);
  CHECK(mesh.triangles.size() == 2 * 12 * 7);
  check_well_formed(mesh);
  CHECK(watertight_by_index(mesh));
  for (uint32_t i = 0; i < mesh.positions.size(); ++i) {
    const dvec3 p = position(mesh, i);
    const dvec3 core = R * glm::normalize(dvec3{p.x, 0, p.z});
    REQUIRE(glm::length(p - core) == Approx(r).epsilon(1e-12));
  }
  for (const auto& t : mesh.triangles) {
    const dvec3 c = centroid(mesh, t);
    REQUIRE(glm::dot(face_normal(mesh, t), c - R * glm::normalize(dvec3{c.x, 0, c.z})) > 0);
  }
}

TEST_CASE("capped cylinder: smooth side, flat caps with their own vertices, closed") {
  const HostMesh mesh = make_capped_cylinder(0.5, 3, 16);
  check_well_formed(mesh);
  check_outward_convex(mesh);
  CHECK(watertight(mesh, weld(mesh)));
  CHECK_FALSE(watertight_by_index(mesh));  // the rim is split: that is the sharp edge
  size_t side = 0, caps = 0;
  for (uint32_t i = 0; i < mesh.positions.size(); ++i) {
    const dvec3 p = position(mesh, i), n = normal(mesh, i);
    if (std::abs(n.y) == 1) {
      ++caps;
      REQUIRE(p.y == 1.5 * n.y);
    } else {
      ++side;
      REQUIRE(n.y == 0);
      REQUIRE(glm::length(dvec3{p.x, 0, p.z} / 0.5 - n) < 1e-12);
    }
  }
  CHECK(side == 2 * 16);
  CHECK(caps == 2 * 17);
}

TEST_CASE("terrain is deterministic per seed, faces up and carries colours") {
  const int n = 33;
  const double height = 0.6;
  const HostMesh a = make_terrain(n, 4, height, 7);
  CHECK(a.positions.size() == size_t(n * n));
  CHECK(a.triangles.size() == size_t(2 * (n - 1) * (n - 1)));
  check_well_formed(a);
  REQUIRE(a.colors.size() == a.positions.size());

  const HostMesh same = make_terrain(n, 4, height, 7);
  CHECK(same.positions == a.positions);
  CHECK(same.normals == a.normals);
  CHECK(same.colors == a.colors);
  const HostMesh other = make_terrain(n, 4, height, 8);
  CHECK(other.positions != a.positions);

  double low = 1e9, high = -1e9;
  for (const auto& p : a.positions) {
    low = std::min(low, p[1]);
    high = std::max(high, p[1]);
  }
  CHECK(low == 0);
  CHECK(high == Approx(height));
  for (const auto& nrm : a.normals) REQUIRE(nrm[1] > 0);
  for (const auto& t : a.triangles) REQUIRE(face_normal(a, t).y > 0);
  CHECK(std::set<std::array<uint8_t, 4>>(a.colors.begin(), a.colors.end()).size() > 10);
}

TEST_CASE("grid quad is a flat square facing +Y") {
  const HostMesh quad = make_grid_quad(20, 1);
  CHECK(quad.positions.size() == 4);
  CHECK(quad.triangles.size() == 2);
  check_well_formed(quad);
  for (uint32_t i = 0; i < 4; ++i) {
    REQUIRE(normal(quad, i) == dvec3{0, 1, 0});
    REQUIRE(std::abs(quad.positions[i][0]) == 10);
    REQUIRE(std::abs(quad.positions[i][2]) == 10);
  }
  const HostMesh grid = make_grid_quad(2, 5);
  CHECK(grid.positions.size() == 36);
  CHECK(grid.triangles.size() == 50);
  for (const auto& t : grid.triangles) REQUIRE(face_normal(grid, t).y > 0);
  // s along +X, t along +Z (image up is -Z, seen from above): the corners at ±1 are 0 and 1.
  check_well_formed(grid);
  for (uint32_t i = 0; i < 36; ++i) {
    REQUIRE(grid.uvs[i][0] == Approx((grid.positions[i][0] + 1) / 2).margin(1e-15));
    REQUIRE(grid.uvs[i][1] == Approx((grid.positions[i][2] + 1) / 2).margin(1e-15));
  }
}

TEST_CASE("generate --uv-repeat scales the texture coordinates of meshes that have them") {
  const HostMesh floor = generate_mesh("quad", 8);
  const HostMesh plain = generate_mesh("quad");
  REQUIRE(floor.uvs.size() == 4);
  for (size_t i = 0; i < 4; ++i)
    for (size_t k = 0; k < 2; ++k) CHECK(floor.uvs[i][k] == 8 * plain.uvs[i][k]);
  CHECK(std::set<std::array<double, 2>>(floor.uvs.begin(), floor.uvs.end()) ==
        std::set<std::array<double, 2>>{{0, 0}, {8, 0}, {8, 8}, {0, 8}});
  CHECK_THROWS_AS(generate_mesh("icosphere-1", 2), ToolError);  // nothing to repeat
  CHECK(generate_mesh("icosphere-1").uvs.empty());

  TempDir dir;
  const std::string out = dir.file("floor.obj");
  run_cli({"generate", "quad", "--uv-repeat", "8", "-o", out});
  std::ifstream in(out);
  std::set<std::string> vt;
  for (std::string text; std::getline(in, text);)
    if (text.rfind("vt ", 0) == 0) vt.insert(text);
  CHECK(vt == std::set<std::string>{"vt 0 1", "vt 8 1", "vt 0 -7", "vt 8 -7"});  // OBJ's v = 1 - t
  CHECK_THROWS_AS(run_cli({"generate", "quad", "--uv-repeat", "0", "-o", out}), CLI::ValidationError);
  CHECK_THROWS_AS(run_cli({"generate", "torus", "--uv-repeat", "4", "-o", dir.file("t.obj")}), ToolError);
}

// Every corner off the axis has its vertex's (longitude, latitude), s possibly + 1 across the seam; a corner on the
// axis has its triangle's other corners' mean s. A seam copy once went through the axis test as a vertex of the
// input mesh, read beyond its positions.
TEST_CASE("with_spherical_uvs gives each corner its spherical coordinates, no triangle the long way round") {
  const HostMesh sphere = with_spherical_uvs(generate_mesh("icosphere-3"));
  for (const auto& triangle : sphere.triangles) {
    double sum = 0, low = 2, high = -1;
    int off_axis = 0;
    for (const uint32_t i : triangle) {
      const auto& p = sphere.positions[i];
      if (p[0] == 0 && p[2] == 0) continue;
      const double s = 0.5 + std::atan2(p[0], p[2]) / (2 * std::numbers::pi), u = sphere.uvs[i][0];
      REQUIRE((u == Approx(s).margin(1e-12) || u == Approx(s + 1).margin(1e-12)));
      REQUIRE(sphere.uvs[i][1] == Approx(std::acos(p[1]) / std::numbers::pi).margin(1e-12));
      sum += u, ++off_axis;
      low = std::min(low, u), high = std::max(high, u);
    }
    REQUIRE(high - low < 0.5);
    for (const uint32_t i : triangle)
      if (sphere.positions[i][0] == 0 && sphere.positions[i][2] == 0) REQUIRE(sphere.uvs[i][0] == sum / off_axis);
  }
}

// tools/make-meshes.sh bakes fixel-bench's textured icosphere from this OBJ.
TEST_CASE("generate --spherical-uvs writes the mesh with with_spherical_uvs's texture coordinates") {
  const HostMesh expected = with_spherical_uvs(generate_mesh("icosphere-2"));
  TempDir dir;
  const std::string out = dir.file("sphere.obj");
  run_cli({"generate", "icosphere-2", "--spherical-uvs", "-o", out});
  const HostMesh written = load_mesh(out);
  REQUIRE(written.triangles.size() == expected.triangles.size());
  for (size_t k = 0; k < expected.triangles.size(); ++k)
    for (size_t c = 0; c < 3; ++c) {  // corner by corner: the OBJ's texture coordinates belong to its faces
      const auto& want = expected.uvs[expected.triangles[k][c]];
      const auto& got = written.uvs[written.triangles[k][c]];
      REQUIRE(got[0] == Approx(want[0]).margin(1e-8));
      REQUIRE(got[1] == Approx(want[1]).margin(1e-8));
    }
  CHECK_THROWS_AS(run_cli({"generate", "quad", "--spherical-uvs", "--uv-repeat", "2", "-o", out}), CLI::ExcludesError);
  CHECK_THROWS_AS(run_cli({"generate", "test-card", "--spherical-uvs", "-o", dir.file("t.png")}), ToolError);
}

TEST_CASE("the standard set is complete and every mesh in it is well formed") {
  const std::vector<std::string> expected{"cube",        "icosphere-1", "icosphere-2", "icosphere-3",
                                          "icosphere-4", "icosphere-5", "torus",       "torus-20k",
                                          "terrain",     "capped-cylinder", "quad",        "uv-sphere", "floor"};
  CHECK(generator_names() == expected);
  for (const std::string& name : generator_names()) {
    INFO(name);
    check_well_formed(generate_mesh(name), name == "floor" ? 16 : 1);  // the floor repeats its texture 16 times
    CHECK(!generator_description(name).empty());
  }
  CHECK(generate_mesh("icosphere-4").triangles.size() == 5120);
  CHECK(generate_mesh("torus-20k").triangles.size() == 20000);
  CHECK(generate_mesh("quad").triangles.size() == 2);
  CHECK(!generate_mesh("terrain").colors.empty());
  CHECK(generate_mesh("uv-sphere").uvs.size() == 559);
  CHECK(!generate_mesh("cube").uvs.empty());
  CHECK_THROWS_AS(generate_mesh("dodecahedron"), ToolError);
}

TEST_CASE("bad generator parameters are refused") {
  CHECK_THROWS_AS(make_cube(0), ToolError);
  CHECK_THROWS_AS(make_icosphere(-1, 1), ToolError);
  CHECK_THROWS_AS(make_icosphere(9, 1), ToolError);
  CHECK_THROWS_AS(make_torus(1, 1, 8, 8), ToolError);
  CHECK_THROWS_AS(make_torus(1, 0.5, 2, 8), ToolError);
  CHECK_THROWS_AS(make_torus(1, 0.5, 100000, 100000), ToolError);  // beyond the baked format, refused up front
  CHECK_THROWS_AS(make_terrain(1, 1, 1, 0), ToolError);
  CHECK_THROWS_AS(make_capped_cylinder(1, 1, 2), ToolError);
  CHECK_THROWS_AS(make_grid_quad(1, 0), ToolError);
}

TEST_CASE("generate writes the named mesh as an OBJ file") {
  TempDir dir;
  for (const std::string name : {"cube", "terrain"}) {
    const std::string out = dir.file(name + ".obj");
    run_cli({"generate", name, "-o", out});
    const HostMesh mesh = generate_mesh(name);

    std::ifstream in(out);
    std::string line;
    size_t v = 0, vn = 0, vt = 0, f = 0;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string tag;
      fields >> tag;
      if (tag == "v") {
        std::vector<double> values;
        for (double x; fields >> x;) values.push_back(x);
        REQUIRE(values.size() == (mesh.colors.empty() ? 3u : 6u));
        for (size_t k = 0; k < 3; ++k) REQUIRE(values[k] == Approx(mesh.positions[v][k]).margin(1e-8));
        for (size_t k = 3; k < values.size(); ++k)
          REQUIRE(std::lround(values[k] * 255) == mesh.colors[v][k - 3]);
        ++v;
      } else if (tag == "vn") {
        ++vn;
      } else if (tag == "vt") {
        double s = 0, flipped = 0;
        fields >> s >> flipped;
        REQUIRE(s == Approx(mesh.uvs[vt][0]).margin(1e-8));
        REQUIRE(1 - flipped == Approx(mesh.uvs[vt][1]).margin(1e-8));
        ++vt;
      } else if (tag == "f") {
        std::string corner;
        for (size_t k = 0; k < 3; ++k) {
          fields >> corner;
          const std::string index = std::to_string(mesh.triangles[f][k] + 1);
          const std::string middle = mesh.uvs.empty() ? "//" : "/" + index + "/";  // v//vn, or v/vt/vn
          REQUIRE(corner == std::string(index).append(middle).append(index));
        }
        ++f;
      }
    }
    CHECK(v == mesh.positions.size());
    CHECK(vn == mesh.normals.size());
    CHECK(vt == mesh.uvs.size());
    CHECK(f == mesh.triangles.size());
  }
  // Only the outputs: no temporary left behind.
  CHECK(dir.names() == std::set<std::string>{"cube.obj", "terrain.obj"});
}

TEST_CASE("generate rejects unknown names, missing output and unwritable paths") {
  TempDir dir;
  CHECK_THROWS_AS(run_cli({"generate", "dodecahedron", "-o", dir.file("x.obj")}), CLI::ValidationError);
  CHECK_THROWS_AS(run_cli({"generate", "cube"}), CLI::RequiredError);
  CHECK_THROWS_AS(run_cli({"generate", "--list", "cube"}), CLI::ExcludesError);
  CHECK_THROWS_AS(run_cli({"generate", "cube", "-o", dir.file("missing/x.obj")}), ToolError);
  CHECK(dir.names().empty());
}
