// SPDX-License-Identifier: MIT
// Memory in proportion to the work: SceneRenderer's clipping room grows only when a frame needs it, running out of
// memory names the bytes, and the baker refuses what the loaders refuse.
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "asan.h"
#include "scene_fixture.h"
#include "scene_renderer.h"
#include "temp_dir.h"
#include "tool_error.h"

using namespace fixel;
using Catch::Matchers::Contains;

namespace {

struct Bands {
  platform::FrameImage* image;
  int calls = 0;
};

// Copies each band into the frame image and counts the bands.
void collect(void* user, const Band& band) {
  Bands& b = *static_cast<Bands*>(user);
  ++b.calls;
  const size_t row = size_t(band.color->width) * size_t(bytes_per_pixel(band.color->format));
  for (int32_t y = band.y_begin; y < band.y_end; ++y)
    std::memcpy(b.image->pixels.data() + size_t(y) * row, band.color->pixels + (y - band.y_begin) * band.color->stride,
                row);
}

// Frame `frame` drawn by firmware_core with room to clip every triangle: what the frame must be.
std::vector<uint8_t> full_room_frame(const platform::Scene& scene, const MeshView& mesh, int frame) {
  const platform::SceneSetup setup = platform::make_scene_setup(scene, "full");
  std::vector<uint8_t> color(size_t(scene.width) * size_t(scene.height) * 2);
  std::vector<uint16_t> depth(size_t(scene.width) * size_t(scene.height));
  std::vector<uint64_t> scratch(scratch_bytes(mesh.vertex_count(), mesh.triangle_count(), mesh.triangle_count(), 1) / 8);
  RendererConfig cfg;
  cfg.width = scene.width;
  cfg.height = scene.height;
  cfg.band_height = scene.height;
  cfg.color = color.data();
  cfg.color_stride = scene.width * 2;
  cfg.depth = depth.data();
  cfg.scratch = scratch.data();
  cfg.scratch_bytes = scratch.size() * 8;
  Renderer r;
  REQUIRE(r.init(cfg) == Status::ok);
  FrameSetup fs = setup.frame;
  fs.lights = setup.lights;
  REQUIRE(r.begin_frame(fs) == Status::ok);
  REQUIRE(r.draw(mesh, platform::model_matrix(scene.objects[0], frame), setup.objects[0].material,
                 setup.objects[0].shading, setup.objects[0].culling) ==
          Status::ok);
  REQUIRE(r.end_frame(nullptr, nullptr) == Status::ok);
  return color;
}

// A floor at y = -0.3 from z = -0.5 to z = -4 in `columns` strips: before a camera at the origin with near 1, every
// triangle crosses the near plane.
host::HostMesh floor_strips(int columns) {
  host::HostMesh m;
  for (int i = 0; i <= columns; ++i) {
    const double x = -2 + 4.0 * i / columns;
    m.positions.push_back({x, -0.3, -0.5});
    m.positions.push_back({x, -0.3, -4});
  }
  m.normals.assign(m.positions.size(), {0, 1, 0});
  for (uint32_t i = 0; i < uint32_t(columns); ++i) {  // counter-clockwise seen from above
    const uint32_t a = 2 * i, d = a + 1, b = a + 2, c = a + 3;
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  }
  return m;
}

}  // namespace

TEST_CASE("clipping room grows when a frame needs it: the frame is the same and each band is sent once") {
  const platform::BakedMeshFile mesh = test::baked(floor_strips(1000));
  platform::Scene scene = test::standard_scene();
  scene.objects[0].model.translate = {0, 0, 0};
  scene.band_height = 16;
  platform::SceneRenderer renderer(scene, mesh.view(), "grow");
  const size_t before = renderer.memory_bytes();
  platform::FrameImage image;
  image.pixels.resize(size_t(scene.width) * size_t(scene.height) * 2);
  Bands bands{&image};
  REQUIRE(renderer.render(0, collect, &bands) == Status::ok);
  INFO("clipped " << renderer.stats().clipped);
  CHECK(renderer.stats().clipped > mesh.view().triangle_count() / 32 + 64);  // more than the room it started with
  CHECK(renderer.memory_bytes() > before);                                    // so it grew
  CHECK(bands.calls == band_count(scene.height, 16));                         // no band of the overflowing try
  CHECK(renderer.stats().pixels_written > 0);
  CHECK(image.pixels == full_room_frame(scene, mesh.view(), 0));
}

TEST_CASE("a renderer holds memory for its frame, not clipping room for every triangle") {
  // 2 million triangles, as in the issue; at 320x240 room for every triangle was 1.94 GB.
  const platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 1000, 1000));
  const MeshView& v = mesh.view();
  REQUIRE(v.triangle_count() == 2'000'000);
  platform::SceneRenderer renderer(test::standard_scene(), v, "big");
  const size_t all = scratch_bytes(v.vertex_count(), v.triangle_count(), v.triangle_count(), 1);
  const size_t none = scratch_bytes(v.vertex_count(), v.triangle_count(), 0, 1);
  std::printf("2M triangles at 320x240: %zu bytes held (room for every triangle: %zu; geometry alone: %zu)\n",
              renderer.memory_bytes(), all, none);
  CHECK(renderer.memory_bytes() < none + (all - none) / 16);
}

// The case needs an address-space limit that refuses the renderer its memory. AddressSanitizer's allocator aborts
// the process then (it reports out of memory instead of letting operator new throw), and under qemu-user the guest
// allocates from the address space the emulator reserved at start, which the limit does not reach (seen in the
// arm64 suite: no error at all). So it runs in the native build, where the message's code is the same as on a board.
#if !FIXEL_TEST_ASAN && !defined(FIXEL_UNDER_EMULATOR)
TEST_CASE("running out of memory names the bytes a mesh needs") {
  const platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 400, 400));  // 320,000 triangles
  int pipe_fds[2];
  REQUIRE(pipe(pipe_fds) == 0);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {  // an address space limit of 16 MB beyond what the process already has
    long pages = 0;
    if (std::FILE* statm = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(statm, "%ld", &pages) != 1) pages = 0;
      std::fclose(statm);
    }
    const rlim_t limit = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + (rlim_t{16} << 20);
    const rlimit rl{limit, limit};
    setrlimit(RLIMIT_AS, &rl);
    std::string message = "(no SceneError thrown)";
    try {
      platform::SceneRenderer renderer(test::standard_scene(), mesh.view(), "big.fxm");
    } catch (const platform::SceneError& e) {
      message = e.what();
    } catch (const std::exception& e) {
      message = std::string("other exception: ") + e.what();
    }
    const ssize_t written = write(pipe_fds[1], message.data(), message.size());
    _exit(written == ssize_t(message.size()) ? 0 : 1);
  }
  close(pipe_fds[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(pipe_fds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, size_t(n));
  close(pipe_fds[0]);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  const MeshView& v = mesh.view();
  const uint32_t room = v.triangle_count() / 32 + 64;
  const size_t bytes = size_t(320) * 240 * 2 * 2 + scratch_bytes(v.vertex_count(), v.triangle_count(), room, 1);
  CHECK(message == "big.fxm: needs " + std::to_string(bytes) + " bytes to render (320x240, " +
                       std::to_string(v.vertex_count()) + " vertices, " + std::to_string(v.triangle_count()) +
                       " triangles, clipping room for " + std::to_string(room) + "); not enough memory");
}
#endif

TEST_CASE("mesh bakes nothing that fixel-run and render would refuse to load") {
  const std::string limit = "more than the 268435456 (256 MiB) a baked mesh may be";
  // The loader: a file one byte over the limit (sparse: no disk is used).
  test::TempDir dir;
  const std::string big = dir.file("big.fxm");
  std::filesystem::resize_file(dir.write("big.fxm", ""), platform::max_baked_mesh_bytes + 1);
  try {
    platform::BakedMeshFile file(big);
    FAIL("loaded");
  } catch (const platform::MeshFileError& e) {
    CHECK_THAT(e.what(), Contains(big) && Contains(limit));
  }
  // The baker: 16,777,216 triangles and 4.2 million coloured vertices bake to 268,526,664 bytes. Normals are
  // left out: the size is checked first, so the test needs no more memory than that.
  host::HostMesh mesh;
  mesh.positions.resize(4'200'000);
  mesh.colors.resize(mesh.positions.size());
  mesh.triangles.assign(mesh_max_triangles, {0, 1, 2});
  REQUIRE(baked_mesh_size(4'200'000, mesh_max_triangles, true, true) == 268'526'664);
  try {
    host::bake_mesh(mesh, "huge.obj");
    FAIL("baked");
  } catch (const host::ToolError& e) {
    CHECK_THAT(e.what(), Contains("huge.obj") && Contains("268526664 bytes, " + limit));
  }
}
