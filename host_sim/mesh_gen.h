// SPDX-License-Identifier: MIT
// The project's own procedural meshes: test shapes with known counts and known geometry, made here so that no mesh
// in the repository is copied from elsewhere. Y is up; every mesh is centred on the origin.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host_mesh.h"

namespace fixel::host {

// Axis-aligned cube from -half to +half: 24 vertices (4 per face, flat normals), 12 triangles.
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

// Flat square of side size in the XZ plane facing +Y, cells × cells cells (cells = 1 gives 2 triangles).
HostMesh make_grid_quad(double size, int cells);

// The standard set that tools/make-meshes.sh writes to meshes/, in a fixed order.
std::vector<std::string> generator_names();
// One line on what a standard mesh is for; throws ToolError for an unknown name.
std::string generator_description(const std::string& name);
// Builds a standard mesh by name; throws ToolError for an unknown name.
HostMesh generate_mesh(const std::string& name);

}  // namespace fixel::host
