// SPDX-License-Identifier: MIT
// Allocation-free rendering: global operator new and malloc fail the test if called while a frame renders.
#include <catch2/catch.hpp>

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "scene_fixture.h"
#include "scene_renderer.h"

namespace {
std::atomic<bool> trap{false};
std::atomic<int> caught{0};

void note_allocation() {
  if (trap.load()) caught.fetch_add(1);
}
}  // namespace

// GCC sees the replacement new call malloc and delete call free, and warns of a mismatch that is not there.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Every C++ allocation goes through these; malloc is wrapped below (not under AddressSanitizer, which owns malloc). Counting (not aborting) keeps Catch2's own
// reporting working; the test checks the count.
void* operator new(std::size_t n) {
  note_allocation();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note_allocation();
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

#if !defined(__SANITIZE_ADDRESS__)
extern "C" void* malloc(std::size_t n) {
  using Malloc = void* (*)(std::size_t);
  static Malloc real = reinterpret_cast<Malloc>(dlsym(RTLD_NEXT, "malloc"));
  note_allocation();
  return real(n);
}
#endif

using namespace fixel;

// With band threads, whose buffers grow to the largest frame so far, the frames are first drawn once untrapped.
TEST_CASE("rendering frames allocates nothing, in every mode, on one thread or three") {
  const platform::BakedMeshFile mesh = test::baked(host::make_torus(1.0, 0.35, 40, 20));
  for (auto shading : {platform::Shading::flat, platform::Shading::gouraud, platform::Shading::phong})
    for (int band : {0, 16})
      for (int threads : {1, 3}) {
        platform::Scene scene = test::standard_scene();
        scene.objects[0].shading = shading;
        scene.band_height = band;
        scene.objects[0].model.translate = {0, 0, -1.2};  // crosses the near plane: clipping runs too
        platform::SceneRenderer renderer(scene, mesh.view(), "alloc", false, threads);
        platform::FrameImage frame;
        for (int f = 0; f < (threads == 1 ? 1 : 4); ++f)  // sizes the output image (allocates, before the trap)
          REQUIRE(renderer.render(f, frame) == Status::ok);
        caught = 0;
        Status status[3];
        trap = true;
        for (int f = 1; f < 4; ++f) status[f - 1] = renderer.render(f, frame);
        trap = false;
        for (const Status s : status) REQUIRE(s == Status::ok);
        REQUIRE(renderer.stats().pixels_written > 0);
        REQUIRE(renderer.stats().clipped > 0);
        REQUIRE(caught.load() == 0);
      }
  // The trap itself works: an allocation while it is set is seen.
  trap = true;
  std::vector<int>* v = new std::vector<int>(4);
  trap = false;
  delete v;
  REQUIRE(caught.load() >= 1);
#if !defined(__SANITIZE_ADDRESS__)
  caught = 0;
  trap = true;
  void* volatile p = std::malloc(32);
  trap = false;
  std::free(p);
  REQUIRE(caught.load() == 1);
#endif
}
