// SPDX-License-Identifier: MIT
// Baking: HostMesh → blob → validate_mesh → dequantize round trips within the quantization bound, every
// validator error reached by damaging a baked blob, refusals, and the .fxm and header writers.
#include <catch2/catch.hpp>

#include <algorithm>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bake.h"
#include "fixel/mesh.h"
#include "mesh_io.h"
#include "output_files.h"
#include "temp_dir.h"
#include "tool_error.h"

using namespace fixel;
using namespace fixel::host;
namespace fs = std::filesystem;
using fixel::test::TempDir;

namespace {

// Random points in an off-centre box with strips of triangles over them, optionally coloured.
HostMesh random_mesh(size_t vertices, std::array<double, 3> low, std::array<double, 3> high, bool colors,
                     uint32_t seed) {
  std::mt19937 random(seed);
  HostMesh mesh;
  for (size_t i = 0; i < vertices; ++i) {
    std::array<double, 3> p{};
    for (size_t k = 0; k < 3; ++k) p[k] = std::uniform_real_distribution<double>(low[k], high[k])(random);
    mesh.positions.push_back(p);
    if (colors) mesh.colors.push_back({uint8_t(random()), uint8_t(random()), uint8_t(random()), uint8_t(random())});
  }
  for (uint32_t i = 0; i + 2 < vertices; i += 2) mesh.triangles.push_back({i, i + 1, i + 2});
  compute_vertex_normals(mesh);
  return mesh;
}

// A blob copied into 4-byte aligned memory, as firmware would hold it.
struct Aligned {
  std::vector<uint32_t> words;
  size_t size;
  explicit Aligned(const std::vector<uint8_t>& blob) : words((blob.size() + 3) / 4), size(blob.size()) {
    std::memcpy(words.data(), blob.data(), blob.size());
  }
  MeshHeader& header() { return *reinterpret_cast<MeshHeader*>(words.data()); }
  MeshError validate(MeshView* view) const { return validate_mesh(words.data(), size, view); }
};

void check_round_trip(const HostMesh& mesh) {
  std::vector<uint32_t> numbers;
  const std::vector<uint8_t> blob = bake_mesh(mesh, "mesh", &numbers);
  REQUIRE(numbers.size() == mesh.positions.size());
  Aligned aligned(blob);
  MeshView view;
  REQUIRE(aligned.validate(&view) == MeshError::ok);
  const MeshHeader& h = *view.header;
  CHECK(h.vertex_count == mesh.positions.size());
  CHECK(h.triangle_count == mesh.triangles.size());
  CHECK(bool(h.flags & mesh_wide_indices) == (mesh.positions.size() > 65535));
  CHECK(bool(h.flags & mesh_has_colors) == !mesh.colors.empty());

  // The step is the smallest power of two that fits the largest deviation from the centre in 32767 steps.
  const int e = h.position_exponent;
  const double step = std::ldexp(1.0, e);
  CHECK(baked_position_step(view) == step);
  int largest_q = 0;
  double deviation = 0;
  for (size_t i = 0; i < mesh.positions.size() * 3; ++i)
    largest_q = std::max(largest_q, std::abs(int(view.positions[i])));
  for (const auto& p : mesh.positions)
    for (size_t k = 0; k < 3; ++k) deviation = std::max(deviation, std::fabs(p[k] - h.center[k] / 65536.0));
  CHECK(deviation / step <= 32767);
  if (e > -30) {
    CHECK(deviation / (step / 2) > 32767);
    CHECK(largest_q >= 16384);
  }
  CHECK(largest_q <= 32767);

  const HostMesh back = dequantize(view);
  REQUIRE(back.positions.size() == mesh.positions.size());
  // The triangles come back in the clusters' order: the same triangles, each with its vertices in order, and the
  // vertices renumbered in the order those triangles first use them.
  auto sorted = [](std::vector<std::array<uint32_t, 3>> t) {
    std::sort(t.begin(), t.end());
    return t;
  };
  std::vector<std::array<uint32_t, 3>> renumbered = mesh.triangles;
  for (auto& t : renumbered)
    for (uint32_t& v : t) v = numbers[v];
  CHECK(sorted(back.triangles) == sorted(renumbered));
  uint32_t next = 0;
  bool first_use_order = true;
  for (const auto& t : back.triangles)
    for (const uint32_t v : t)
      if (v == next)
        ++next;
      else
        first_use_order = first_use_order && v < next;
  CHECK(first_use_order);
  REQUIRE(h.cluster_count >= 1);
  for (uint32_t k = 0; k < h.cluster_count; ++k) CHECK(view.clusters[k].triangle_count <= 32);
  if (!mesh.colors.empty())
    for (size_t i = 0; i < mesh.colors.size(); ++i) REQUIRE(back.colors[numbers[i]] == mesh.colors[i]);
  // Worst cases, checked once (a CHECK per coordinate would slow the 70000-vertex case down).
  double position_error = 0, normal_error = 0, farthest = 0;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    double d2 = 0;
    const size_t j = numbers[i];
    for (size_t k = 0; k < 3; ++k) {
      position_error = std::max(position_error, std::fabs(back.positions[j][k] - mesh.positions[i][k]));
      normal_error = std::max(normal_error, std::fabs(back.normals[j][k] - mesh.normals[i][k]));
      d2 += std::pow(back.positions[j][k] - h.bound_center[k] / 65536.0, 2);
    }
    farthest = std::max(farthest, std::sqrt(d2));
  }
  CHECK(position_error <= step / 2);
  CHECK(normal_error <= 2.0 / 16384);
  CHECK(farthest <= h.bound_radius / 65536.0);                // the sphere bounds every dequantized vertex
  CHECK(h.bound_radius / 65536.0 <= farthest + 1.0 / 65536);  // and is no bigger than it must be
}

}  // namespace

TEST_CASE("baking round-trips within half a quantization step", "[bake]") {
  SECTION("small, off-centre, coloured") { check_round_trip(random_mesh(50, {10, -3, 100}, {12, 5, 101}, true, 1)); }
  SECTION("large extent") { check_round_trip(random_mesh(200, {-30000, -20, -5}, {30000, 20, 5}, false, 2)); }
  SECTION("tiny extent") { check_round_trip(random_mesh(20, {1, 1, 1}, {1.0001, 1.0001, 1.0001}, false, 3)); }
  SECTION("wide indices above 65535 vertices") {
    check_round_trip(random_mesh(70001, {-1, -1, -1}, {1, 1, 1}, true, 4));
  }
  SECTION("all vertices at one point") {
    HostMesh mesh;
    mesh.positions = {{2, 3, 4}, {2, 3, 4}, {2, 3, 4}};
    mesh.normals = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}};
    mesh.triangles = {{0, 1, 2}};
    check_round_trip(mesh);
  }
}

TEST_CASE("a zero normal in a baked mesh is replaced from the faces", "[bake]") {
  HostMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  compute_vertex_normals(mesh);
  Aligned aligned(bake_mesh(mesh));
  MeshView view;
  REQUIRE(aligned.validate(&view) == MeshError::ok);
  std::memset(reinterpret_cast<uint8_t*>(aligned.words.data()) + aligned.header().normals_offset, 0, 6);
  const HostMesh back = dequantize(view);
  CHECK(back.normals[0] == std::array<double, 3>{0, 0, 1});  // the triangle faces +Z
  CHECK(back.normals[1] == std::array<double, 3>{0, 0, 1});
}

TEST_CASE("every validator error is reached by damaging a baked blob", "[bake]") {
  const std::vector<uint8_t> blob = bake_mesh(random_mesh(40, {-1, -1, -1}, {1, 1, 1}, true, 5));
  MeshView view;
  REQUIRE(Aligned(blob).validate(&view) == MeshError::ok);
  auto damaged = [&](auto change) {
    Aligned a(blob);
    change(a);
    return a.validate(&view);
  };
  CHECK(damaged([](Aligned& a) { a.size = 10; }) == MeshError::too_small);
  CHECK(damaged([](Aligned& a) { a.header().magic ^= 1; }) == MeshError::bad_magic);
  CHECK(damaged([](Aligned& a) { a.header().version = mesh_version + 1; }) == MeshError::bad_version);
  CHECK(damaged([](Aligned& a) { a.header().version = 0; }) == MeshError::bad_version);
  CHECK(damaged([](Aligned& a) { a.header().version = 1; }) == MeshError::bad_clusters);  // v1 has no clusters
  CHECK(damaged([](Aligned& a) { a.header().cluster_count = a.header().triangle_count + 1; }) ==
        MeshError::bad_clusters);
  CHECK(damaged([](Aligned& a) { a.header().flags |= 0x80; }) == MeshError::bad_flags);
  CHECK(damaged([](Aligned& a) { a.header().vertex_count = 0; }) == MeshError::bad_counts);
  CHECK(damaged([](Aligned& a) { a.header().triangle_count = mesh_max_triangles + 1; }) == MeshError::bad_counts);
  CHECK(damaged([](Aligned& a) { a.header().position_exponent = 16; }) == MeshError::bad_exponent);
  CHECK(damaged([](Aligned& a) { a.header().position_exponent = -31; }) == MeshError::bad_exponent);
  CHECK(damaged([](Aligned& a) { a.header().bound_radius = -1; }) == MeshError::bad_bounds);
  // The sphere must hold every vertex (the renderer skips outcodes for a sphere inside the frustum).
  CHECK(damaged([](Aligned& a) { a.header().bound_radius = a.header().bound_radius * 9 / 10; }) == MeshError::bad_bounds);
  CHECK(damaged([](Aligned& a) { a.header().bound_center[1] += a.header().bound_radius / 8; }) == MeshError::bad_bounds);
  CHECK(damaged([](Aligned& a) { a.header().normals_offset += 4; }) == MeshError::bad_layout);
  CHECK(damaged([](Aligned& a) { a.header().colors_offset = 0; }) == MeshError::bad_layout);
  CHECK(damaged([](Aligned& a) { a.header().vertex_count += 1; }) == MeshError::bad_layout);
  CHECK(damaged([](Aligned& a) { a.header().total_bytes += 4; }) == MeshError::bad_layout);
  CHECK(damaged([](Aligned& a) { a.size -= 4; }) == MeshError::size_mismatch);  // truncated
  CHECK(damaged([](Aligned& a) {
          auto* indices =
              reinterpret_cast<uint16_t*>(reinterpret_cast<uint8_t*>(a.words.data()) + a.header().indices_offset);
          indices[5] = uint16_t(a.header().vertex_count);
        }) == MeshError::index_out_of_range);
  // Clusters: they must tile the triangles, and their spheres and cones hold them.
  REQUIRE(Aligned(blob).header().cluster_count >= 2);
  auto cluster = [](Aligned& a, uint32_t k) -> MeshCluster& {
    return reinterpret_cast<MeshCluster*>(reinterpret_cast<uint8_t*>(a.words.data()) + a.header().indices_offset +
                                          ((a.header().triangle_count * 6 + 3) & ~3u))[k];
  };
  CHECK(damaged([&](Aligned& a) { cluster(a, 1).first_triangle += 1; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).triangle_count = 0; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).triangle_count += 1; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).radius = cluster(a, 0).radius * 9 / 10; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).center[0] += int16_t(cluster(a, 0).radius / 4 + 1); }) ==
        MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).radius = mesh_max_cluster_radius + 1; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).cone_sine = 0; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).cone_sine = mesh_cone_one + 1; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) { cluster(a, 0).zero = 1; }) == MeshError::bad_clusters);
  CHECK(damaged([&](Aligned& a) {
          for (int16_t& c : cluster(a, 0).axis) c = int16_t(-c);
        }) == MeshError::bad_clusters);
  // Misaligned: the same bytes one byte into a buffer.
  std::vector<uint32_t> shifted(blob.size() / 4 + 2);
  auto* bytes = reinterpret_cast<uint8_t*>(shifted.data()) + 1;
  std::memcpy(bytes, blob.data(), blob.size());
  CHECK(validate_mesh(bytes, blob.size(), &view) == MeshError::misaligned);

  // unbake names the blob and the complaint.
  std::vector<uint8_t> bad = blob;
  bad[0] ^= 0xFF;
  try {
    unbake(bad.data(), bad.size(), "thing.fxm");
    FAIL("bad magic accepted");
  } catch (const ToolError& e) {
    CHECK(std::string(e.what()) ==
          std::string("thing.fxm: not a valid baked mesh: ") + mesh_error_text(MeshError::bad_magic));
  }
}

TEST_CASE("meshes the format cannot hold are refused", "[bake]") {
  auto refused = [](const HostMesh& mesh, const std::string& fragment) {
    try {
      bake_mesh(mesh, "m.obj");
      FAIL("baked");
    } catch (const ToolError& e) {
      const std::string message = e.what();
      INFO(message);
      CHECK(message.rfind("m.obj: ", 0) == 0);
      CHECK(message.find(fragment) != std::string::npos);
    }
  };
  const HostMesh good = random_mesh(10, {0, 0, 0}, {1, 1, 1}, false, 6);
  refused(HostMesh{}, "without");
  HostMesh far = good;
  far.positions[3][1] = 32768;
  refused(far, "Q16.16");
  HostMesh nan = good;
  nan.positions[2][0] = std::nan("");
  refused(nan, "non-finite");
  HostMesh index = good;
  index.triangles[1][2] = 10;
  refused(index, "refers to vertex 10");
  HostMesh normals = good;
  normals.normals.pop_back();
  refused(normals, "normal");
  HostMesh zero = good;
  zero.normals[0] = {0, 0, 0};
  refused(zero, "normal");
  HostMesh uvs = good;
  uvs.uvs.assign(good.positions.size(), {0.5, 0.5});
  uvs.uvs[4] = {0.25, -32768};
  refused(uvs, "vertex 4 has texture coordinate");
  uvs.uvs[4] = {std::nan(""), 0};
  refused(uvs, "vertex 4 has texture coordinate");
  uvs.uvs.pop_back();
  refused(uvs, "one texture coordinate per vertex");
  // Corners of ±30000 fit Q16.16 one by one, but the bounding radius (about 52000) does not.
  HostMesh wide;
  wide.positions = {{-30000, -30000, -30000}, {30000, 30000, 30000}, {30000, -30000, 0}};
  wide.triangles = {{0, 1, 2}};
  compute_vertex_normals(wide);
  refused(wide, "radius");
}

TEST_CASE("baked files and headers hold the blob", "[bake]") {
  TempDir dir;
  const HostMesh mesh = random_mesh(33, {-2, 0, 5}, {2, 1, 6}, true, 7);
  const std::vector<uint8_t> blob = bake_mesh(mesh);

  const std::string fxm = dir.path + "/m.fxm";
  write_file(fxm, std::string(blob.begin(), blob.end()));  // an .fxm file is the blob
  std::ifstream in(fxm, std::ios::binary);
  const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(file == blob);
  bool had_normals = false;
  const HostMesh loaded = load_mesh(fxm, &had_normals);
  CHECK(had_normals);
  CHECK(loaded.triangles == mesh.triangles);
  CHECK(loaded.colors == mesh.colors);

  const std::string header = dir.path + "/m.h";
  write_file(header, baked_header(header, blob, "test_mesh"));
  std::ifstream hin(header);
  const std::string text((std::istreambuf_iterator<char>(hin)), std::istreambuf_iterator<char>());
  CHECK(text.find("alignas(4) inline constexpr unsigned char test_mesh[] = {") != std::string::npos);
  CHECK(text.find("inline constexpr unsigned test_mesh_size = " + std::to_string(blob.size()) + ";") !=
        std::string::npos);
  // The bytes, read back from the initializer, are the blob, 16 to a line.
  const size_t open = text.find("= {\n") + 4, close = text.find("};");
  std::istringstream body(text.substr(open, close - open));
  std::vector<uint8_t> bytes;
  std::string line;
  while (std::getline(body, line)) {
    std::istringstream items(line);
    std::string item;
    size_t on_line = 0;
    while (items >> item) {
      bytes.push_back(uint8_t(std::stoul(item, nullptr, 16)));
      ++on_line;
    }
    CHECK(on_line <= 16);
  }
  CHECK(bytes == blob);

  // And it is C++ a compiler accepts, holding those bytes: the compiler this suite was built with, so the check
  // runs wherever the tests do.
  const std::string check = dir.path + "/check.cpp";
  std::ofstream(check) << "#include \"m.h\"\n"
                       << "static_assert(sizeof(test_mesh) == test_mesh_size);\n"
                       << "static_assert(test_mesh[0] == 0x46 && test_mesh[test_mesh_size - 1] == " << int(blob.back())
                       << ");\n";
  CHECK(std::system((std::string(FIXEL_TEST_CXX) + " -std=c++17 -fsyntax-only -Wall -Werror " + check).c_str()) == 0);
  fs::remove(check);

  CHECK_THROWS_AS(baked_header(dir.path + "/x.h", blob, "2bad"), ToolError);
  CHECK_THROWS_AS(baked_header(dir.path + "/x.h", blob, "no-dash"), ToolError);
  std::vector<uint8_t> broken = blob;
  broken.pop_back();
  CHECK_THROWS_AS(baked_header(dir.path + "/x.h", broken, "ok_name"), ToolError);
  CHECK_FALSE(fs::exists(dir.path + "/x.h"));
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}) == 2);  // no temporaries
}

namespace {

HostMesh textured_mesh(size_t vertices, uint32_t seed) {
  HostMesh mesh = random_mesh(vertices, {-1, -1, -1}, {1, 1, 1}, false, seed);
  for (auto& t : mesh.triangles)  // first used last: the baker's numbering moves every vertex
    for (uint32_t& v : t) v = uint32_t(vertices - 1 - v);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uv(-40, 40);
  for (size_t i = 0; i < vertices; ++i) mesh.uvs.push_back({uv(random), uv(random)});
  mesh.uvs[0] = {32767.99999, -32767.99999};  // the Q16.16 limits round to the largest raw values
  return mesh;
}

}  // namespace

TEST_CASE("texture coordinates bake to the nearest Q16.16, renumbered with their vertices", "[bake]") {
  const HostMesh mesh = textured_mesh(300, 11);
  std::vector<uint32_t> numbers;
  const std::vector<uint8_t> blob = bake_mesh(mesh, "mesh", &numbers);
  Aligned aligned(blob);
  MeshView view;
  REQUIRE(aligned.validate(&view) == MeshError::ok);
  CHECK(view.header->version == 3);
  CHECK((view.header->flags & mesh_has_uvs) != 0);
  CHECK(blob.size() == baked_mesh_size(300, uint32_t(mesh.triangles.size()), false, false,
                                       view.header->cluster_count, true));
  REQUIRE(view.uvs != nullptr);
  size_t moved = 0;
  for (size_t i = 0; i < 300; ++i) {
    moved += numbers[i] != i;
    for (size_t k = 0; k < 2; ++k)
      REQUIRE(view.uvs[2 * numbers[i] + k] == std::lround(mesh.uvs[i][k] * 65536));
  }
  CHECK(moved > 0);  // the clusters renumbered the vertices, so the uvs had to move with them
  CHECK(view.uvs[2 * numbers[0]] == 2147483647);
  CHECK(view.uv_bits == 31);

  const HostMesh back = dequantize(view);
  REQUIRE(back.uvs.size() == 300);
  double error = 0;
  for (size_t i = 0; i < 300; ++i)
    for (size_t k = 0; k < 2; ++k) error = std::max(error, std::fabs(back.uvs[numbers[i]][k] - mesh.uvs[i][k]));
  CHECK(error <= std::ldexp(1.0, -17));
  CHECK(error > 0);

  // Without texture coordinates: no flag, no section, the same version.
  const std::vector<uint8_t> plain = bake_mesh(random_mesh(300, {-1, -1, -1}, {1, 1, 1}, false, 11));
  Aligned plain_aligned(plain);
  REQUIRE(plain_aligned.validate(&view) == MeshError::ok);
  CHECK(view.header->version == mesh_version);
  CHECK((view.header->flags & mesh_has_uvs) == 0);
  CHECK(view.uvs == nullptr);
  CHECK(dequantize(view).uvs.empty());
}

TEST_CASE("the validator refuses texture coordinates before version 3 and a uvs section cut short", "[bake]") {
  const std::vector<uint8_t> blob = bake_mesh(textured_mesh(40, 12));
  MeshView view;
  auto damaged = [&](auto change) {
    Aligned a(blob);
    change(a);
    return a.validate(&view);
  };
  REQUIRE(damaged([](Aligned&) {}) == MeshError::ok);
  CHECK(damaged([](Aligned& a) { a.header().version = 2; }) == MeshError::bad_flags);
  CHECK(damaged([](Aligned& a) { a.size -= 8; }) == MeshError::size_mismatch);  // the last vertex's (s, t) missing
  CHECK(damaged([](Aligned& a) {
          a.header().total_bytes -= 8;
          a.size -= 8;
        }) == MeshError::bad_layout);
  CHECK(damaged([](Aligned& a) { a.header().flags &= uint16_t(~mesh_has_uvs); }) == MeshError::bad_layout);
}

TEST_CASE("version 2 meshes, without texture coordinates, still load", "[bake]") {
  const HostMesh mesh = random_mesh(50, {-1, -1, -1}, {1, 1, 1}, true, 13);
  const std::vector<uint8_t> blob = bake_mesh(mesh);
  Aligned v2(blob);
  v2.header().version = 2;  // the layout of version 2 is version 3's without the flag
  MeshView view;
  REQUIRE(v2.validate(&view) == MeshError::ok);
  CHECK(view.uvs == nullptr);
  const HostMesh back = dequantize(view);
  CHECK(back.positions == unbake(blob.data(), blob.size(), "v3").positions);
  CHECK(back.colors.size() == 50);
  // And every mesh of meshes/, whichever version it was baked at.
  size_t meshes = 0;
  for (const auto& entry : fs::directory_iterator(FIXEL_SOURCE_DIR "/meshes")) {
    if (entry.path().extension() != ".fxm") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    INFO(entry.path());
    CHECK_FALSE(unbake(file.data(), file.size(), entry.path().string()).positions.empty());
    ++meshes;
  }
  CHECK(meshes >= 11);
}
