// fixel-bench: frame time and throughput of firmware_core on the benchmark's scenes (firmware_core/boards/
// bench_scene.h, shared with the Cortex-M4 bench firmware). The icosphere is the const array of
// meshes/icosphere4_mesh.h, compiled in and drawn in place as firmware would; the 20,000-triangle torus is generated
// and baked before timing starts. Only render_frame() is timed, and it is the function to count under callgrind
// (tools/bench.sh).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bake.h"
#include "command_line.h"
#include "firmware_core/boards/bench_scene.h"
#include "fixel/renderer.h"
#include "mesh_gen.h"
#include "meshes/icosphere4_mesh.h"

namespace {

using namespace fixel;

struct Bench {
  Renderer renderer;
  MeshView mesh;
  Shading shading;
};

// One frame, start to finish: what the instruction count per frame measures.
__attribute__((noinline)) void render_frame(Bench& b, int frame) {
  b.renderer.begin_frame(bench::setup);
  b.renderer.draw(b.mesh, bench::model(frame), bench::material, b.shading, Culling::back);
  b.renderer.end_frame(nullptr, nullptr);
}

void run(const bench::Case& c, int frames) {
  const std::vector<uint8_t> torus = c.big_mesh ? host::bake_mesh(host::generate_mesh("torus-20k"), c.name)
                                                 : std::vector<uint8_t>{};
  Bench b;
  const MeshError e = c.big_mesh ? validate_mesh(torus.data(), torus.size(), &b.mesh)
                                 : validate_mesh(icosphere4_mesh, icosphere4_mesh_size, &b.mesh);
  if (e != MeshError::ok) throw std::runtime_error(std::string("mesh: ") + mesh_error_text(e));
  const int w = bench::frame_width, h = bench::frame_height;
  std::vector<uint8_t> color(size_t(w) * size_t(c.band_height) * size_t(bytes_per_pixel(c.format)));
  std::vector<uint16_t> depth(size_t(w) * size_t(c.band_height));
  std::vector<uint64_t> scratch(
      scratch_bytes(b.mesh.vertex_count(), b.mesh.triangle_count(), 64, band_count(h, c.band_height)) / 8);
  RendererConfig cfg;
  cfg.width = w;
  cfg.height = h;
  cfg.format = c.format;
  cfg.band_height = c.band_height;
  cfg.color = color.data();
  cfg.color_stride = w * bytes_per_pixel(c.format);
  cfg.depth = depth.data();
  cfg.scratch = scratch.data();
  cfg.scratch_bytes = scratch.size() * 8;
  if (b.renderer.init(cfg) != Status::ok) throw std::runtime_error("renderer init failed");
  b.shading = c.shading;

  FrameStats total{};
  std::vector<double> ms;
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    render_frame(b, f);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    const FrameStats& s = b.renderer.stats();
    total.triangles_submitted += s.triangles_submitted;
    total.rejected_frustum += s.rejected_frustum;
    total.rejected_backface += s.rejected_backface;
    total.rejected_degenerate += s.rejected_degenerate;
    total.clipped += s.clipped;
    total.rasterized += s.rasterized;
    total.pixels_tested += s.pixels_tested;
    total.pixels_written += s.pixels_written;
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  double sum = 0;
  for (double m : ms) sum += m;
  const double mean = sum / double(frames);
  const double seconds = sum / 1000.0;
  const size_t ram = cfg.scratch_bytes + band_bytes(w, c.band_height, c.format) + sizeof(Renderer);
  std::printf("%-9s %8.3f %8.3f %12.0f %12.0f %9zu  tri %u/frame: backface %u frustum %u degenerate %u clipped %u "
              "rasterized %u; px/frame tested %llu written %llu\n",
              c.name, median, mean, double(total.triangles_submitted) / seconds,
              double(total.pixels_written) / seconds, ram, total.triangles_submitted / unsigned(frames),
              total.rejected_backface / unsigned(frames), total.rejected_frustum / unsigned(frames),
              total.rejected_degenerate / unsigned(frames), total.clipped / unsigned(frames),
              total.rasterized / unsigned(frames), static_cast<unsigned long long>(total.pixels_tested / unsigned(frames)),
              static_cast<unsigned long long>(total.pixels_written / unsigned(frames)));
}

}  // namespace

int main(int argc, char** argv) {
  try {
    CLI::App app{"fixel-bench: firmware_core frame time on the standard scenes (320x240)"};
    bool list = false;
    std::string only;
    int frames = 30;
    app.add_flag("--list", list, "List the cases and exit");
    app.add_option("--only", only, "Run only the case of this name");
    app.add_option("--frames", frames, "Frames per case (default 30; the mesh turns 2 degrees a frame)")
        ->check(CLI::Range(1, 100000));
    if (const auto status = fixel::platform::parse_command_line(app, argc, argv, "fixel-bench")) return *status;
    if (list) {
      for (const bench::Case& c : bench::cases) std::printf("%-9s %s\n", c.name, c.description);
      return 0;
    }
    const bool found = only.empty() || std::any_of(std::begin(bench::cases), std::end(bench::cases),
                                                    [&](const bench::Case& c) { return c.name == only; });
    if (!found) {
      std::fprintf(stderr, "fixel-bench: --only: no case named '%s' (see --list)\n", only.c_str());
      return fixel::platform::usage_error_status;
    }
    std::printf("%-9s %8s %8s %12s %12s %9s  frame statistics (per frame)\n", "case", "median", "mean", "triangles/s",
                "pixels/s", "RAM");
    std::printf("%-9s %8s %8s %12s %12s %9s\n", "", "ms", "ms", "", "", "bytes");
    for (const bench::Case& c : bench::cases)
      if (only.empty() || only == c.name) run(c, frames);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fixel-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
