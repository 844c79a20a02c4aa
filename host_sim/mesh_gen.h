// SPDX-License-Identifier: MIT
// The project's own procedural meshes: test shapes with known counts and known geometry, made here so that no mesh
// in the repository is copied from elsewhere. Y is up; every mesh is centred on the origin. Texture coordinates
// (s, t) follow HostMesh: s across from the image's left edge, t down from its top, as seen from the front.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host_mesh.h"

namespace fixel::host {

// Axis-aligned cube from -half to +half: 24 vertices (4 per face, flat normals), 12 triangles. Each face holds the
// whole texture upright: image up is +Y on the four sides, -Z on the top and +Z on the bottom.
HostMesh make_cube(double half);

// Subdivided icosahedron projected onto the sphere, vertices shared (normal = position / radius):
// 10·4^level + 2 vertices, 20·4^level triangles; level is 0..8.
HostMesh make_icosphere(int level, double radius);

// Torus around the Y axis: ring radius R, tube radius r (0 < r < R), major × minor vertices, 2·major·minor triangles.
HostMesh make_torus(double R, double r, int major, int minor);

// Height field on an n × n vertex grid (n ≥ 2) spanning size × size in XZ, heights in [0, height], from value noise
// that depends only on seed (same seed, same mesh, on every platform). Per-vertex RGBA8 colours by height.
HostMesh make_terrain(int n, double size, double height, uint32_t seed);

// Cylinder along Y with flat caps: the side is smooth (shared vertices, radial normals), each cap has its own
// vertices with the cap's flat normal, so the rim is a sharp edge. segments ≥ 3.
HostMesh make_capped_cylinder(double radius, double height, int segments);

// Flat square of side size in the XZ plane facing +Y, cells × cells cells (cells = 1 gives 2 triangles). s runs 0..1
// along +X, t 0..1 along +Z (image up is -Z).
HostMesh make_grid_quad(double size, int cells);

// Latitude-longitude sphere: `rings` bands from pole to pole (≥ 2), `segments` around (≥ 3). t = θ/π runs 0 at the
// north pole (+Y) to 1 at the south; s runs 0..1 eastward (to the right seen from outside), the seam column of
// vertices doubled so that it has both s = 0 and s = 1. Each pole has one vertex per segment, at the segment's
// middle s. 2·segments + (rings − 1)(segments + 1) vertices, 2·segments·(rings − 1) triangles.
HostMesh make_uv_sphere(double radius, int segments, int rings);

// The standard set that tools/make-meshes.sh writes to meshes/, in a fixed order.
std::vector<std::string> generator_names();
// One line on what a standard mesh is for; throws ToolError for an unknown name.
std::string generator_description(const std::string& name);
// Builds a standard mesh by name, its texture coordinates scaled by uv_repeat (so they run 0..uv_repeat: the texture
// repeated that many times each way); throws ToolError for an unknown name, or a uv_repeat other than 1 for a mesh
// without texture coordinates.
HostMesh generate_mesh(const std::string& name, int uv_repeat = 1);

}  // namespace fixel::host
