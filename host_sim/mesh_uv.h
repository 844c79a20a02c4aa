// SPDX-License-Identifier: MIT
// Texture coordinates for meshes that have none: the benchmark's textured icosphere.
#pragma once
#include "host_mesh.h"

namespace fixel::host {

// Spherical (longitude, latitude) coordinates about the mesh's origin: s = 0.5 + atan2(x, z) / 2π around +Y, t the
// angle from +Y over π (the image's top at the north pole). Triangles across the seam at s = 0 | 1 get copies of
// their vertices on the low side with s + 1, and a vertex on the axis a copy per triangle with the others' mean s,
// so that no triangle's coordinates run the long way round. Positions, normals and colours are kept (copies too).
HostMesh with_spherical_uvs(const HostMesh& mesh);

}  // namespace fixel::host
