// SPDX-License-Identifier: MIT
// fixel-bench: frame time and throughput of firmware_core on the benchmark's scenes (firmware_core/boards/
// bench_scene.h, shared with the Cortex-M4 bench firmware). The icosphere is the const array of
// meshes/icosphere4_mesh.h, the textured icosphere and its texture those of meshes/icosphere4_textured.h and the
// scene's floor, cube and torus those of meshes/quad_mesh.h, cube_mesh.h and torus_mesh.h, compiled in and drawn in
// place as firmware would; the 20,000-triangle torus is generated and baked before timing starts. Only
// render_frame() is timed, and it is the function to count under callgrind (tools/bench.sh). With --threads N, a BandThreads pool also draws the bands after this thread has drawn the
// geometry, and in a pipeline while it draws the next frame's; --size and --band-height measure other frames than
// the board's 320x240 (issue 12 item 4: 640x480).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "bake.h"
#include "band_threads.h"
#include "command_line.h"
#include "firmware_core/boards/bench_scene.h"
#include "fixel/renderer.h"
#include "mesh_gen.h"
#include "meshes/cube_mesh.h"
#include "meshes/icosphere4_mesh.h"
#include "meshes/icosphere4_textured.h"
#include "meshes/quad_mesh.h"
#include "meshes/torus_mesh.h"

namespace {

using namespace fixel;

struct Options {
  int frames = 30;
  int threads = 1;
  int32_t width = bench::frame_width, height = bench::frame_height;
  int32_t band_height = 0;  // 0: the case's
};

struct Bench {
  Renderer renderer;
  RendererConfig config;
  bench::CaseMeshes drawn = bench::CaseMeshes::icosphere;
  std::vector<MeshView> meshes;  // the case's mesh, or one per bench::scene_objects entry
  std::vector<DrawRecord> draws;  // one per mesh when there are several
  Material material = bench::material;  // the one mesh's: the textured case's holds its texture
  Shading shading;
  OverlayItem text_item{};
  Overlay overlay{&text_item, 1};  // the scene case's text line; empty otherwise
  bool upscaled = false;  // a case rendered below its size: the bands go through the upscaler
  Upscaler upscaler;
};

// The frame's geometry, on one thread whatever the pool: vertices, lighting, triangle set-up and culling.
void draw_geometry(Bench& b, int frame) {
  FrameSetup setup = bench::setup;
  setup.overlay = &b.overlay;
  b.renderer.begin_frame(setup);
  bench::draw_case(b.renderer, b.drawn, b.shading, b.meshes.data(), b.material, frame);
}

// One frame, start to finish: what the instruction count per frame measures. With a pool, its threads draw the
// bands after this thread has drawn the geometry.
__attribute__((noinline)) void render_frame(Bench& b, int frame, platform::BandThreads* pool) {
  draw_geometry(b, frame);
  if (b.upscaled) {
    b.upscaler.begin_frame(nullptr);
    b.renderer.end_frame(Upscaler::take_band, &b.upscaler);
    return;
  }
  if (!pool) {
    b.renderer.end_frame(nullptr, nullptr);
    return;
  }
  b.renderer.finish_geometry();
  pool->render(b.renderer, b.config, nullptr, nullptr);
}

// Milliseconds that `work` takes.
template <class Work>
double time_ms(Work&& work) {
  const auto t0 = std::chrono::steady_clock::now();
  work();
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

// The part of a frame no pool shares: the geometry, binned. Its share of one thread's frame bounds the speed-up.
double time_geometry(Bench& b, int frame) {
  return time_ms([&] {
    draw_geometry(b, frame);
    b.renderer.finish_geometry();
  });
}

// The frame times of one way of rendering, and its frames' statistics summed.
struct Series {
  std::vector<double> ms;
  FrameStats total{};
};

void time_frame(Bench& b, int frame, platform::BandThreads* pool, Series& series) {
  series.ms.push_back(time_ms([&] { render_frame(b, frame, pool); }));
  series.total += b.renderer.stats();
}

double median(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

// "NAME median mean triangles/s pixels/s RAM", without the line's end.
void print_times(const char* name, const Series& series, size_t ram) {
  double sum = 0;
  for (double m : series.ms) sum += m;
  const double seconds = sum / 1000.0;
  std::printf("%-9s %8.3f %8.3f %12.0f %12.0f %9zu", name, median(series.ms), sum / double(series.ms.size()),
              double(series.total.triangles_submitted) / seconds, double(series.total.pixels_written) / seconds, ram);
}

void print_stats(const FrameStats& total, unsigned frames) {
  char line[256];
  bench::append_frame_stats(line, total, frames);
  std::printf("  %s\n", line);
}

MeshView view_of(const uint8_t* blob, size_t size) {
  MeshView mesh;
  const MeshError e = validate_mesh(blob, size, &mesh);
  if (e != MeshError::ok) throw std::runtime_error(std::string("mesh: ") + mesh_error_text(e));
  return mesh;
}

// A generated mesh, baked into `blobs` (which keep it) and viewed.
MeshView baked(const std::string& name, std::vector<std::vector<uint8_t>>& blobs) {
  blobs.push_back(host::bake_mesh(host::generate_mesh(name), name));
  return view_of(blobs.back().data(), blobs.back().size());
}

// The meshes case `c` draws: an icosphere compiled in (as a firmware holds it), or meshes baked here.
std::vector<MeshView> case_meshes(const bench::Case& c, std::vector<std::vector<uint8_t>>& blobs) {
  const MeshView icosphere = view_of(icosphere4_mesh, icosphere4_mesh_size);
  switch (c.meshes) {
    case bench::CaseMeshes::icosphere: return {icosphere};
    case bench::CaseMeshes::torus20k: return {baked("torus-20k", blobs)};
    case bench::CaseMeshes::textured: return {view_of(icosphere4_textured, icosphere4_textured_size)};
    case bench::CaseMeshes::objects: break;
  }
  std::vector<MeshView> meshes;
  for (const bench::SceneObject& o : bench::scene_objects) {
    switch (o.mesh) {
      case bench::SceneMesh::quad: meshes.push_back(view_of(quad_mesh, quad_mesh_size)); break;
      case bench::SceneMesh::icosphere: meshes.push_back(icosphere); break;
      case bench::SceneMesh::cube: meshes.push_back(view_of(cube_mesh, cube_mesh_size)); break;
      case bench::SceneMesh::torus: meshes.push_back(view_of(torus_mesh, torus_mesh_size)); break;
    }
  }
  return meshes;
}

// A case of the standard size at the benchmark's size and band height (--size, --band-height; a full-frame case
// stays full frame); a case of a size of its own as bench_scene.h has it.
bool own_size(const bench::Case& c) { return c.width != bench::frame_width || c.height != bench::frame_height; }
int32_t case_band_height(const bench::Case& c, const Options& o) {
  if (own_size(c)) return bench::render_band_height(c);
  if (o.band_height > 0) return o.band_height;
  return c.band_height == bench::frame_height ? o.height : std::min(c.band_height, o.height);
}

void no_sink(void*, const Band&) {}  // the upscaled bands are counted, not kept

// The renderer over buffers of its own for case `c` at the benchmark's size.
struct Buffers {
  std::vector<uint8_t> color;
  std::vector<uint16_t> depth;
  std::vector<uint64_t> scratch;
  std::vector<uint32_t> upscale_rows;  // an upscaled case's
  std::vector<uint16_t> upscale_luma;
  std::vector<uint8_t> upscale_band;
  size_t upscale_bytes() const {
    return upscale_rows.size() * sizeof(uint32_t) + upscale_luma.size() * sizeof(uint16_t) + upscale_band.size();
  }
};

void init_bench(Bench& b, Buffers& buf, const bench::Case& c, const Options& o) {
  const int32_t w = own_size(c) ? bench::render_width(c) : o.width;
  const int32_t h = own_size(c) ? bench::render_height(c) : o.height, band = case_band_height(c, o);
  buf.color.resize(size_t(w) * size_t(band) * size_t(bytes_per_pixel(c.format)));
  buf.depth.resize(size_t(w) * size_t(band));
  uint32_t vertices = 0, triangles = 0;
  for (const MeshView& m : b.meshes) {
    vertices += m.vertex_count();
    triangles += m.triangle_count();
  }
  buf.scratch.resize(
      (c.streamed_scratch ? c.streamed_scratch : scratch_bytes(vertices, triangles, 64, band_count(h, band))) / 8);
  RendererConfig& cfg = b.config;
  cfg.width = w;
  cfg.height = h;
  cfg.format = c.format;
  cfg.band_height = band;
  cfg.color = buf.color.data();
  cfg.color_stride = w * bytes_per_pixel(c.format);
  cfg.depth = buf.depth.data();
  cfg.scratch = buf.scratch.data();
  cfg.scratch_bytes = buf.scratch.size() * 8;
  cfg.geometry = c.streamed_scratch ? Geometry::streamed : Geometry::stored;
  if (b.meshes.size() > 1) {  // one mesh: the Renderer's own record, as a firmware drawing one would use
    b.draws.resize(b.meshes.size());
    cfg.draws = b.draws.data();
    cfg.max_draws = int32_t(b.draws.size());
  }
  if (b.renderer.init(cfg) != Status::ok) throw std::runtime_error("renderer init failed");
  b.upscaled = c.render_divisor > 1;
  if (b.upscaled) {
    buf.upscale_rows.resize(upscale_row_words(w));
    buf.upscale_luma.resize(upscale_luma_entries(w));
    buf.upscale_band.resize(size_t(c.width) * size_t(c.band_height) * size_t(bytes_per_pixel(c.format)));
    if (bench::init_upscaler(b.upscaler, c, buf.upscale_rows.data(), buf.upscale_luma.data(),
                             buf.upscale_band.data(), no_sink, nullptr) != Status::ok)
      throw std::runtime_error("upscaler init failed");
  }
  b.shading = c.shading;
  b.drawn = c.meshes;
  b.overlay.clear();
  if (c.meshes == bench::CaseMeshes::objects) b.overlay.text(4, 4, bench::scene_text, bench::grey(100));
}

// A pipelined frame: the pool draws frame f's bands from one renderer while this thread draws frame f + 1's
// geometry into the other, then joins the bands that are left. Each call is one frame's geometry and one frame's
// bands, so its time is a frame's; frame 0's geometry is drawn before the first call.
void time_pipelined(Bench (&pair)[2], int frame, platform::BandThreads& pool, Series& series) {
  Bench& current = pair[frame % 2];
  Bench& next = pair[(frame + 1) % 2];
  series.ms.push_back(time_ms([&] {
    pool.start(current.renderer, current.config, nullptr, nullptr);
    draw_geometry(next, frame + 1);
    next.renderer.finish_geometry();
    pool.finish(current.renderer);
  }));
  series.total += current.renderer.stats();
}

// A pool's line: its times, the speed-up, and what the one-thread geometry leaves to gain without a pipeline.
void print_threads(const char* how, const Bench& b, const Series& one, const Series& many,
                   const std::vector<double>& geometry, const platform::BandThreads& pool, size_t ram) {
  if (many.total.pixels_tested != one.total.pixels_tested || many.total.pixels_written != one.total.pixels_written)
    throw std::runtime_error("the band threads counted other pixels than one thread");
  const std::string name = std::to_string(pool.threads()) + " threads" + how;
  print_times(name.c_str(), many, ram + pool.memory_bytes());
  const double share = median(geometry) / median(one.ms);
  const int32_t band = b.config.band_height;
  std::printf("  %.2fx one thread's speed (medians; band height %d, %d bands); the geometry, on one thread, %.3f ms: "
              "%.0f%% of one thread's frame (without a pipeline at most %.2fx)\n",
              median(one.ms) / median(many.ms), band, band_count(b.config.height, band), median(geometry), 100 * share,
              1 / (share + (1 - share) / pool.threads()));
}

// With more than one thread, every frame is timed drawn by one thread, by the pool (the same band height) and as
// geometry alone, so that other load on the machine falls on all alike; the pool must count the same pixels.
void run(const bench::Case& c, const Options& o) {
  std::vector<std::vector<uint8_t>> blobs;
  Bench b;
  b.meshes = case_meshes(c, blobs);
  TextureView texture;
  if (c.meshes == bench::CaseMeshes::textured) {
    if (validate_texture(icosphere4_textured_texture, icosphere4_textured_texture_size, &texture) != TextureError::ok)
      throw std::runtime_error("texture: invalid");
    b.material = bench::textured_material(&texture);
  }
  Buffers buffers;
  init_bench(b, buffers, c, o);
  std::unique_ptr<platform::BandThreads> pool;
  if (o.threads > 1 && !b.upscaled) pool = std::make_unique<platform::BandThreads>(o.threads);  // bands in order
  Bench pair[2];  // the pipeline's two renderers
  Buffers pair_buffers[2];
  for (int k = 0; k < 2 && pool; ++k) {
    pair[k].meshes = b.meshes;
    pair[k].material = b.material;
    init_bench(pair[k], pair_buffers[k], c, o);
  }
  if (pool) {
    draw_geometry(pair[0], 0);
    pair[0].renderer.finish_geometry();
  }

  Series one, many, pipelined;
  std::vector<double> geometry;
  for (int f = 0; f < o.frames; ++f) {
    time_frame(b, f, nullptr, one);
    if (!pool) continue;
    time_frame(b, f, pool.get(), many);
    time_pipelined(pair, f, *pool, pipelined);
    geometry.push_back(time_geometry(b, f));
  }
  const size_t ram = b.config.scratch_bytes + band_bytes(b.config.width, b.config.band_height, c.format) +
                     sizeof(Renderer) + b.draws.size() * sizeof(DrawRecord) +
                     (b.upscaled ? buffers.upscale_bytes() + sizeof(Upscaler) : 0);
  print_times(c.name, one, ram);
  print_stats(one.total, unsigned(o.frames));
  if (!pool) return;
  print_threads("", b, one, many, geometry, *pool, ram);
  print_threads(", pipelined", b, one, pipelined, geometry, *pool, 2 * ram);
}

// --size: WxH, each 1..max_target_size.
bool parse_size(const std::string& text, Options& o) {
  int32_t w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x') return false;
  if (w < 1 || h < 1 || w > max_target_size || h > max_target_size) return false;
  o.width = w;
  o.height = h;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    CLI::App app{"fixel-bench: firmware_core frame time on the standard scenes (320x240)"};
    bool list = false;
    std::string only;
    Options o;
    app.add_flag("--list", list, "List the cases and exit");
    app.add_option("--only", only, "Run only the case of this name");
    app.add_option("--frames", o.frames, "Frames per case (default 30; the mesh turns 2 degrees a frame)")
        ->check(CLI::Range(1, 100000));
    fixel::platform::add_threads_option(app, o.threads);
    app.get_option("--threads")
        ->description("Threads, 1.." + std::to_string(fixel::platform::max_band_threads) +
                      "; with N > 1 each frame is timed twice, drawn by one thread and by N (the same band height), "
                      "and the speed-up printed");
    app.add_option_function<std::string>(
           "--size",
           [&o](const std::string& text) {
             if (!parse_size(text, o)) throw CLI::ValidationError("--size", "expected WxH, each 1.." + std::to_string(max_target_size) + ", got " + text);
           },
           "Frame size WxH of the 320x240 cases (the others keep theirs; the camera's vertical field of view "
           "stays 60 degrees)")
        ->type_name("WxH");
    app.add_option("--band-height", o.band_height,
                   "Rows per band for every 320x240 case, 1..height (default: the case's, full frame for all but "
                   "bands16)")
        ->check(CLI::Range(1, max_target_size));
    if (const auto status = fixel::platform::parse_command_line(app, argc, argv, "fixel-bench")) return *status;
    if (o.band_height > o.height) {
      std::fprintf(stderr, "fixel-bench: --band-height: %d rows, more than the frame's height %d\n", o.band_height,
                   o.height);
      return fixel::platform::usage_error_status;
    }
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
      if (only.empty() || only == c.name) run(c, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fixel-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
