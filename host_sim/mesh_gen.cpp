// SPDX-License-Identifier: MIT
// The project's own procedural meshes and `fixel-sim generate`, which writes them as OBJ files.
#include "mesh_gen.h"

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <unordered_map>

#include "commands.h"
#include "image.h"
#include "mesh_io.h"
#include "mesh_uv.h"
#include "texture_gen.h"
#include "tool_error.h"

namespace fixel::host {
namespace {

using glm::dvec3;

// A generated mesh must fit the baked format (2^24 vertices and triangles at most, fixel/mesh.h), so refuse anything
// bigger before allocating it.
void require_size(const char* who, int64_t vertices, int64_t triangles) {
  constexpr int64_t limit = int64_t{1} << 24;
  if (vertices > limit || triangles > limit)
    fail(who, "too many vertices or triangles for a baked mesh");
}

uint32_t add_vertex(HostMesh& mesh, dvec3 position, dvec3 normal) {
  mesh.positions.push_back({position.x, position.y, position.z});
  mesh.normals.push_back({normal.x, normal.y, normal.z});
  return static_cast<uint32_t>(mesh.positions.size() - 1);
}

// The triangles of quad a-b-c-d, given counter-clockwise.
void add_quad(HostMesh& mesh, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  mesh.triangles.push_back({a, b, c});
  mesh.triangles.push_back({a, c, d});
}

// --- Value noise for the terrain -------------------------------------------------------------------------------
// Only integer hashing and basic double arithmetic, so the same seed gives the same heights everywhere.

// The murmur3 finalizer: every input bit changes about half the output bits.
uint32_t mix(uint32_t h) {
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

// Written out rather than std::lerp, whose rounding is the library's choice.
double blend(double a, double b, double t) { return a + (b - a) * t; }

// A value in [0, 1) for lattice point (x, z) of one noise layer.
double lattice_value(uint32_t x, uint32_t z, uint32_t layer_seed) {
  return mix(mix(mix(layer_seed) ^ x) ^ z) * (1.0 / 4294967296.0);
}

// Bilinear interpolation of lattice values with a smoothstep weight, so the surface has no creases; u, v ≥ 0.
double value_noise(double u, double v, uint32_t layer_seed) {
  const double fu = std::floor(u), fv = std::floor(v);
  const auto x = static_cast<uint32_t>(fu), z = static_cast<uint32_t>(fv);
  const double su = (u - fu) * (u - fu) * (3 - 2 * (u - fu));
  const double sv = (v - fv) * (v - fv) * (3 - 2 * (v - fv));
  const double near_row = blend(lattice_value(x, z, layer_seed), lattice_value(x + 1, z, layer_seed), su);
  const double far_row = blend(lattice_value(x, z + 1, layer_seed), lattice_value(x + 1, z + 1, layer_seed), su);
  return blend(near_row, far_row, sv);
}

// Five octaves of value noise over (u, v) in [0, 1]²: hills with rougher detail on top.
double fractal_noise(double u, double v, uint32_t seed) {
  double sum = 0, amplitude = 1, frequency = 3;
  for (uint32_t octave = 0; octave < 5; ++octave) {
    sum += amplitude * value_noise(u * frequency, v * frequency, mix(seed ^ mix(octave + 1)));
    amplitude *= 0.5;
    frequency *= 2;
  }
  return sum;
}

// Water, sand, grass, rock, snow by normalized height t in [0, 1].
std::array<uint8_t, 4> terrain_color(double t) {
  struct Stop {
    double t;
    double rgb[3];
  };
  static constexpr Stop stops[] = {{0.00, {32, 72, 168}},  {0.30, {214, 196, 140}}, {0.42, {72, 150, 60}},
                                   {0.75, {110, 84, 60}}, {1.00, {245, 245, 250}}};
  size_t i = 1;
  while (i + 1 < std::size(stops) && t > stops[i].t) ++i;
  const double f = std::clamp((t - stops[i - 1].t) / (stops[i].t - stops[i - 1].t), 0.0, 1.0);
  std::array<uint8_t, 4> color{0, 0, 0, 255};
  for (int c = 0; c < 3; ++c)
    color[static_cast<size_t>(c)] =
        static_cast<uint8_t>(std::lround(blend(stops[i - 1].rgb[c], stops[i].rgb[c], f)));
  return color;
}

// An n × n grid over [-size/2, size/2]² in XZ with the given heights (row z, column x), normals from the height
// field by central differences (one-sided at the border), triangles counter-clockwise seen from above.
HostMesh height_grid(int n, double size, const std::vector<double>& heights) {
  const auto count = static_cast<size_t>(n);
  const double step = size / (n - 1);
  auto height = [&](size_t i, size_t j) { return heights[j * count + i]; };
  HostMesh mesh;
  mesh.positions.reserve(count * count);
  mesh.normals.reserve(count * count);
  for (size_t j = 0; j < count; ++j) {
    for (size_t i = 0; i < count; ++i) {
      const size_t i0 = i == 0 ? i : i - 1, i1 = i + 1 == count ? i : i + 1;
      const size_t j0 = j == 0 ? j : j - 1, j1 = j + 1 == count ? j : j + 1;
      const double dx = (height(i1, j) - height(i0, j)) / (static_cast<double>(i1 - i0) * step);
      const double dz = (height(i, j1) - height(i, j0)) / (static_cast<double>(j1 - j0) * step);
      const dvec3 position{-size / 2 + static_cast<double>(i) * step, height(i, j),
                           -size / 2 + static_cast<double>(j) * step};
      add_vertex(mesh, position, glm::normalize(dvec3{-dx, 1, -dz}));
    }
  }
  mesh.triangles.reserve(2 * (count - 1) * (count - 1));
  for (uint32_t j = 0; j + 1 < count; ++j) {
    for (uint32_t i = 0; i + 1 < count; ++i) {
      const uint32_t a = j * static_cast<uint32_t>(n) + i, z = a + static_cast<uint32_t>(n);
      // Stepping +Z then +X turns counter-clockwise seen from +Y.
      add_quad(mesh, a, z, z + 1, a + 1);
    }
  }
  return mesh;
}

// Point k of a ring of `segments` points around the Y axis; the same k always gives the same bits.
dvec3 ring_point(int k, int segments, double radius, double y) {
  const double angle = 2 * std::numbers::pi * k / segments;
  return {radius * std::cos(angle), y, radius * std::sin(angle)};
}

// --- The standard set -------------------------------------------------------------------------------------------

struct Generator {
  const char* name;
  const char* description;
  HostMesh (*make)();
};

constexpr Generator generators[] = {
    {"cube", "flat faces, sharp edges: per-face vertices with flat normals", [] { return make_cube(1); }},
    {"icosphere-1", "coarse sphere: large facets, flat vs smooth shading", [] { return make_icosphere(1, 1); }},
    {"icosphere-2", "low-poly sphere", [] { return make_icosphere(2, 1); }},
    {"icosphere-3", "medium sphere: Gouraud vs Phong highlights", [] { return make_icosphere(3, 1); }},
    {"icosphere-4", "the standard sphere (compiled into the benchmark)", [] { return make_icosphere(4, 1); }},
    {"icosphere-5", "dense sphere: many small and sub-pixel triangles", [] { return make_icosphere(5, 1); }},
    {"torus", "non-convex closed surface: self-occlusion and the depth test",
     [] { return make_torus(1, 0.4, 48, 24); }},
    {"torus-20k", "the 20,000-triangle benchmark mesh", [] { return make_torus(1, 0.4, 100, 100); }},
    {"terrain", "open height field with per-vertex colours", [] { return make_terrain(65, 4, 0.8, 1); }},
    {"capped-cylinder", "sharp and smooth regions: flat caps on a smooth side",
     [] { return make_capped_cylinder(1, 2, 32); }},
    {"quad", "two triangles, a 20 x 20 square: close-ups, near-plane clipping, long spans",
     [] { return make_grid_quad(20, 1); }},
    {"uv-sphere", "latitude-longitude sphere with texture coordinates: the seam, the poles",
     [] { return make_uv_sphere(1, 32, 16); }},
    {"floor", "a 20 x 20 square of 8 x 8 cells, its texture repeated 16 times each way: textures to the horizon",
     [] {
       HostMesh floor = make_grid_quad(20, 8);
       for (auto& uv : floor.uvs) uv = {uv[0] * 16, uv[1] * 16};
       return floor;
     }},
};

const Generator& find_generator(const std::string& name) {
  for (const Generator& g : generators)
    if (name == g.name) return g;
  fail(name, "no such generated mesh (fixel-sim generate --list shows them)");
}

}  // namespace

HostMesh make_cube(double half) {
  if (!(half > 0)) fail("make_cube", "half must be positive");
  HostMesh mesh;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      dvec3 normal{0}, u{0}, v{0};
      normal[axis] = sign;
      u[(axis + 1) % 3] = 1;
      v[(axis + 2) % 3] = 1;
      if (sign < 0) std::swap(u, v);  // keeps u × v = normal, so (-,-) (+,-) (+,+) (-,+) is counter-clockwise
      dvec3 up{0, 1, 0};
      if (axis == 1) up = {0, 0, -sign};
      const dvec3 right = glm::cross(up, normal);  // right × up = normal: the image as seen from outside
      const uint32_t first = static_cast<uint32_t>(mesh.positions.size());
      for (auto [su, sv] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const dvec3 corner = normal + double(su) * u + double(sv) * v;
        add_vertex(mesh, corner * half, normal);
        mesh.uvs.push_back({(glm::dot(corner, right) + 1) / 2, (1 - glm::dot(corner, up)) / 2});
      }
      add_quad(mesh, first, first + 1, first + 2, first + 3);
    }
  }
  return mesh;
}

HostMesh make_icosphere(int level, double radius) {
  if (level < 0 || level > 8) fail("make_icosphere", "level must be 0..8");
  if (!(radius > 0)) fail("make_icosphere", "radius must be positive");
  // The icosahedron's 12 vertices are the cyclic permutations of (0, ±1, ±φ); its 20 faces are the vertex triples
  // at mutual distance 2 (the edge length; the next distance is 2φ), oriented outward.
  const double phi = std::numbers::phi;
  std::vector<dvec3> unit;
  for (int perm = 0; perm < 3; ++perm) {
    for (double a : {-1.0, 1.0}) {
      for (double b : {-phi, phi}) {
        dvec3 p{0, a, b};
        unit.push_back(glm::normalize(dvec3{p[(3 - perm) % 3], p[(4 - perm) % 3], p[(5 - perm) % 3]}));
      }
    }
  }
  std::vector<std::array<uint32_t, 3>> faces;
  const double max_edge2 = 1.5 * 4 / (phi * phi + 1);  // between the unit-sphere edge² and the next distance²
  auto adjacent = [&](uint32_t i, uint32_t j) { return glm::dot(unit[i] - unit[j], unit[i] - unit[j]) < max_edge2; };
  for (uint32_t i = 0; i < 12; ++i)
    for (uint32_t j = i + 1; j < 12; ++j)
      for (uint32_t k = j + 1; k < 12; ++k)
        if (adjacent(i, j) && adjacent(j, k) && adjacent(i, k)) {
          const dvec3 n = glm::cross(unit[j] - unit[i], unit[k] - unit[i]);
          if (glm::dot(n, unit[i] + unit[j] + unit[k]) > 0)
            faces.push_back({i, j, k});
          else
            faces.push_back({i, k, j});
        }

  // Each level splits every triangle into four at its edge midpoints; the cache makes neighbours share them.
  for (int l = 0; l < level; ++l) {
    std::unordered_map<uint64_t, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const uint64_t key = uint64_t{std::min(a, b)} << 32 | std::max(a, b);
      auto [it, inserted] = midpoints.try_emplace(key, static_cast<uint32_t>(unit.size()));
      if (inserted) unit.push_back(glm::normalize(unit[a] + unit[b]));
      return it->second;
    };
    std::vector<std::array<uint32_t, 3>> finer;
    finer.reserve(faces.size() * 4);
    for (auto [a, b, c] : faces) {
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      finer.push_back({a, ab, ca});
      finer.push_back({b, bc, ab});
      finer.push_back({c, ca, bc});
      finer.push_back({ab, bc, ca});
    }
    faces = std::move(finer);
  }

  HostMesh mesh;
  mesh.positions.reserve(unit.size());
  mesh.normals.reserve(unit.size());
  for (const dvec3& n : unit) add_vertex(mesh, n * radius, n);
  mesh.triangles = std::move(faces);
  return mesh;
}

HostMesh make_torus(double R, double r, int major, int minor) {
  if (!(r > 0 && r < R)) fail("make_torus", "needs 0 < r < R");
  if (major < 3 || minor < 3) fail("make_torus", "needs at least 3 segments each way");
  require_size("make_torus", int64_t{major} * minor, 2 * int64_t{major} * minor);
  HostMesh mesh;
  const auto vertex_count = static_cast<size_t>(major) * static_cast<size_t>(minor);
  mesh.positions.reserve(vertex_count);
  mesh.normals.reserve(vertex_count);
  for (int i = 0; i < major; ++i) {
    const double around = 2 * std::numbers::pi * i / major;
    const dvec3 out{std::cos(around), 0, std::sin(around)};  // from the axis to the tube's centre
    for (int j = 0; j < minor; ++j) {
      const double tube = 2 * std::numbers::pi * j / minor;
      const dvec3 normal = std::cos(tube) * out + dvec3{0, std::sin(tube), 0};
      add_vertex(mesh, R * out + r * normal, normal);
    }
  }
  const auto index = [&](int i, int j) { return static_cast<uint32_t>((i % major) * minor + j % minor); };
  mesh.triangles.reserve(2 * vertex_count);
  for (int i = 0; i < major; ++i)
    for (int j = 0; j < minor; ++j)
      // Stepping around the tube then around the axis turns counter-clockwise seen from outside.
      add_quad(mesh, index(i, j), index(i, j + 1), index(i + 1, j + 1), index(i + 1, j));
  return mesh;
}

HostMesh make_terrain(int n, double size, double height, uint32_t seed) {
  if (n < 2) fail("make_terrain", "needs n >= 2");
  if (!(size > 0) || !(height >= 0)) fail("make_terrain", "size must be positive and height not negative");
  require_size("make_terrain", int64_t{n} * n, 2 * int64_t{n - 1} * (n - 1));
  const auto count = static_cast<size_t>(n);
  std::vector<double> noise(count * count);
  for (size_t j = 0; j < count; ++j)
    for (size_t i = 0; i < count; ++i)
      noise[j * count + i] =
          fractal_noise(static_cast<double>(i) / (n - 1), static_cast<double>(j) / (n - 1), seed);
  // Stretch the noise to exactly [0, 1] so the heights span [0, height] and the colours their whole range.
  const auto [lowest, highest] = std::minmax_element(noise.begin(), noise.end());
  const double low = *lowest, range = *highest - *lowest;
  std::vector<double> heights(noise.size());
  for (size_t k = 0; k < noise.size(); ++k) {
    noise[k] = range > 0 ? (noise[k] - low) / range : 0;
    heights[k] = noise[k] * height;
  }
  HostMesh mesh = height_grid(n, size, heights);
  mesh.colors.reserve(noise.size());
  for (double t : noise) mesh.colors.push_back(terrain_color(t));
  return mesh;
}

HostMesh make_capped_cylinder(double radius, double height, int segments) {
  if (!(radius > 0 && height > 0)) fail("make_capped_cylinder", "radius and height must be positive");
  if (segments < 3) fail("make_capped_cylinder", "needs at least 3 segments");
  require_size("make_capped_cylinder", 4 * int64_t{segments} + 2, 4 * int64_t{segments});
  const auto s = static_cast<uint32_t>(segments);
  const double top = height / 2, bottom = -height / 2;
  HostMesh mesh;
  // Side: ring k at the bottom is vertex 2k, at the top 2k + 1, with the radial normal shared around the side.
  for (int k = 0; k < segments; ++k) {
    const dvec3 radial = ring_point(k, segments, 1, 0);
    add_vertex(mesh, ring_point(k, segments, radius, bottom), radial);
    add_vertex(mesh, ring_point(k, segments, radius, top), radial);
  }
  for (uint32_t k = 0; k < s; ++k) {
    const uint32_t next = (k + 1) % s;
    // Up the side then around turns counter-clockwise seen from outside.
    add_quad(mesh, 2 * k, 2 * k + 1, 2 * next + 1, 2 * next);
  }
  // Caps: a centre and its own rim vertices (same positions as the side's) with the flat cap normal.
  for (double y : {top, bottom}) {
    const dvec3 normal{0, y > 0 ? 1 : -1, 0};
    const uint32_t centre = add_vertex(mesh, {0, y, 0}, normal);
    for (int k = 0; k < segments; ++k) add_vertex(mesh, ring_point(k, segments, radius, y), normal);
    for (uint32_t k = 0; k < s; ++k) {
      const uint32_t here = centre + 1 + k, next = centre + 1 + (k + 1) % s;
      // The ring runs clockwise seen from +Y, so the top cap takes it backwards.
      if (y > 0)
        mesh.triangles.push_back({centre, next, here});
      else
        mesh.triangles.push_back({centre, here, next});
    }
  }
  return mesh;
}

HostMesh make_grid_quad(double size, int cells) {
  if (!(size > 0)) fail("make_grid_quad", "size must be positive");
  if (cells < 1) fail("make_grid_quad", "needs at least 1 cell");
  require_size("make_grid_quad", int64_t{cells + 1} * (cells + 1), 2 * int64_t{cells} * cells);
  const auto side = static_cast<size_t>(cells) + 1;
  HostMesh mesh = height_grid(cells + 1, size, std::vector<double>(side * side, 0.0));
  for (size_t j = 0; j < side; ++j)  // height_grid's order: row j along +Z, column i along +X
    for (size_t i = 0; i < side; ++i) mesh.uvs.push_back({double(i) / cells, double(j) / cells});
  return mesh;
}

HostMesh make_uv_sphere(double radius, int segments, int rings) {
  if (!(radius > 0)) fail("make_uv_sphere", "radius must be positive");
  if (segments < 3 || rings < 2) fail("make_uv_sphere", "needs at least 3 segments and 2 rings");
  require_size("make_uv_sphere", int64_t{segments + 1} * (rings + 1), 2 * int64_t{segments} * rings);
  const auto n = static_cast<uint32_t>(segments);
  HostMesh mesh;
  auto add = [&](dvec3 direction, double s, double t) {
    mesh.uvs.push_back({s, t});
    return add_vertex(mesh, direction * radius, direction);
  };
  // Vertex numbers: the north pole's n, the rings' n + 1 each, the south pole's n.
  for (uint32_t k = 0; k < n; ++k) add({0, 1, 0}, (k + 0.5) / n, 0);
  for (int j = 1; j < rings; ++j) {
    const double theta = std::numbers::pi * j / rings;
    for (uint32_t k = 0; k <= n; ++k) {
      const double phi = 2 * std::numbers::pi * (k % n) / n;  // the seam's two columns, bit for bit one position
      add({std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)}, double(k) / n,
          double(j) / rings);
    }
  }
  const uint32_t south = n + (n + 1) * uint32_t(rings - 1);
  for (uint32_t k = 0; k < n; ++k) add({0, -1, 0}, (k + 0.5) / n, 1);
  auto ring = [&](int j, uint32_t k) { return n + (n + 1) * uint32_t(j - 1) + k; };
  // Down (t) then east (s) turns counter-clockwise seen from outside, as in the image.
  for (uint32_t k = 0; k < n; ++k) {
    mesh.triangles.push_back({k, ring(1, k), ring(1, k + 1)});
    for (int j = 1; j + 1 < rings; ++j) add_quad(mesh, ring(j, k), ring(j + 1, k), ring(j + 1, k + 1), ring(j, k + 1));
    mesh.triangles.push_back({ring(rings - 1, k), south + k, ring(rings - 1, k + 1)});
  }
  return mesh;
}

std::vector<std::string> generator_names() {
  std::vector<std::string> names;
  for (const Generator& g : generators) names.emplace_back(g.name);
  return names;
}

std::string generator_description(const std::string& name) { return find_generator(name).description; }

HostMesh generate_mesh(const std::string& name, int uv_repeat) {
  HostMesh mesh = find_generator(name).make();
  if (uv_repeat != 1 && mesh.uvs.empty()) fail(name, "has no texture coordinates to repeat");
  for (auto& uv : mesh.uvs)
    for (double& x : uv) x *= uv_repeat;
  return mesh;
}

void add_generate_command(CLI::App& app) {
  struct Options {
    std::string name, output;
    bool list = false;
    int uv_repeat = 1;
    bool spherical_uvs = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "generate", "write one of the project's procedural meshes as an OBJ file, or textures as a PNG file");
  CLI::Option* list = command->add_flag("--list", options->list, "print the mesh names with their counts");
  std::vector<std::string> names = generator_names();
  for (const std::string& t : texture_generator_names()) names.push_back(t);
  command->add_option("NAME", options->name, "which mesh or texture (see --list)")
      ->check(CLI::IsMember(names))
      ->excludes(list);
  command->add_option("-o,--output", options->output, "the OBJ (mesh) or PNG (texture) file to write")->excludes(list);
  CLI::Option* uv_repeat =
      command
          ->add_option("--uv-repeat", options->uv_repeat,
                       "texture coordinates run 0..N, the texture repeated N times each way (meshes with them)")
          ->check(CLI::Range(1, 16384))
          ->excludes(list);
  // The benchmark's textured icosphere (fixel-bench's `textured` case), baked once by tools/make-meshes.sh so that
  // no target's libm decides where its seam falls.
  command
      ->add_flag("--spherical-uvs", options->spherical_uvs,
                 "replace the mesh's texture coordinates by spherical ones about its origin (host_sim/mesh_uv.h)")
      ->excludes(list)
      ->excludes(uv_repeat);
  command->callback([options] {
    if (options->list) {
      std::printf("%-16s %9s %9s  %s\n", "name", "vertices", "triangles", "what it tests");
      for (const Generator& g : generators) {
        const HostMesh mesh = g.make();
        std::printf("%-16s %9zu %9zu  %s\n", g.name, mesh.positions.size(), mesh.triangles.size(), g.description);
      }
      std::printf("\n%-16s %19s  %s\n", "texture", "texels", "what it is for");
      for (const std::string& t : texture_generator_names()) {
        const Image image = generate_texture(t);
        const std::string size = std::to_string(image.width) + "×" + std::to_string(image.height);
        std::printf("%-16s %20s  %s\n", t.c_str(), size.c_str(), texture_generator_description(t).c_str());
      }
      return;
    }
    if (options->name.empty() || options->output.empty())
      throw CLI::RequiredError("generate needs NAME and -o OUT.obj, or --list", CLI::ExitCodes::RequiredError);
    const std::vector<std::string> textures = texture_generator_names();
    if (std::find(textures.begin(), textures.end(), options->name) != textures.end()) {
      if (options->spherical_uvs) fail(options->name, "is a texture: --spherical-uvs is for meshes");
      write_png(options->output, generate_texture(options->name));
    } else {
      const HostMesh mesh = generate_mesh(options->name, options->uv_repeat);
      write_obj(options->output, options->spherical_uvs ? with_spherical_uvs(mesh) : mesh);
    }
  });
}

}  // namespace fixel::host
