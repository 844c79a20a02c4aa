// SPDX-License-Identifier: MIT
// The fuzz targets' bodies (tests/fuzz/fuzz_*.h) over every input of their seed corpora (tests/fuzz/corpus/NAME)
// and of their regression inputs (tests/fuzz/regressions/NAME: each crash a fuzzer once found), in every build and
// without libFuzzer: a bug found once stays fixed. A violated check aborts, which fails the test.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_baked_mesh.h"
#include "fuzz/fuzz_baked_texture.h"
#include "fuzz/fuzz_mesh_import.h"
#include "fuzz/fuzz_panel.h"
#include "fuzz/fuzz_raster.h"
#include "fuzz/fuzz_scene_file.h"

namespace {

namespace fs = std::filesystem;
using Body = int (*)(const uint8_t*, size_t);

// Runs `body` over every file of the target's corpus and regression folders; returns how many corpus inputs ran.
size_t replay(const std::string& target, Body body) {
  size_t corpus = 0;
  for (const char* folder : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(FIXEL_SOURCE_DIR) / "tests" / "fuzz" / folder / target;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> inputs;
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file()) inputs.push_back(entry.path());
    std::sort(inputs.begin(), inputs.end());
    for (const fs::path& input : inputs) {
      INFO(input.string());
      std::ifstream in(input, std::ios::binary);
      const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      REQUIRE(body(bytes.data(), bytes.size()) == 0);
      if (std::string(folder) == "corpus") ++corpus;
    }
  }
  return corpus;
}

}  // namespace

TEST_CASE("fuzz target mesh_import over its corpus and regressions") {
  REQUIRE(replay("mesh_import", fixel::fuzz::mesh_import) >= 6);
}

TEST_CASE("fuzz target baked_mesh over its corpus and regressions") {
  REQUIRE(replay("baked_mesh", fixel::fuzz::baked_mesh) >= 3);
}

TEST_CASE("fuzz target baked_texture over its corpus and regressions") {
  REQUIRE(replay("baked_texture", fixel::fuzz::baked_texture) >= 3);
}

TEST_CASE("fuzz target scene_file over its corpus and regressions") {
  REQUIRE(replay("scene_file", fixel::fuzz::scene_file) >= 3);
}

TEST_CASE("fuzz target raster over its corpus and regressions") {
  REQUIRE(replay("raster", fixel::fuzz::raster) >= 4);
}

TEST_CASE("fuzz target panel over its corpus and regressions") {
  REQUIRE(replay("panel", fixel::fuzz::panel) >= 3);
}

TEST_CASE("the fuzz targets' fences notice a write next to the memory they guard") {
  for (const ptrdiff_t offset : {ptrdiff_t{-1}, ptrdiff_t{16}, ptrdiff_t{16 + 63}}) {
    fixel::fuzz::Guarded memory(16);
    REQUIRE(memory.intact());
    memory.data()[offset] ^= 1;
    REQUIRE_FALSE(memory.intact());
  }
  fixel::fuzz::Guarded memory(16);
  std::fill(memory.data(), memory.data() + memory.size(), uint8_t(0));
  REQUIRE(memory.intact());
}
