// SPDX-License-Identifier: MIT
// The command lines of the built tools, run as a user runs them (build/bin): every usage error is one line on stderr
// that names the option or file and what is wrong, and exit status 2; a bad file or device stays 1; --help exits 0
// and states the defaults that apply.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <fixel/version.h>

#include "baked_mesh_file.h"
#include "frame_image.h"
#include "header_check.h"
#include "image.h"
#include "scene_command.h"
#include "scene_file.h"
#include "scene_renderer.h"
#include "temp_dir.h"
#include "texture_bake.h"
#include "tool_command.h"

using fixel::test::TempDir;

namespace {

struct ToolRun {
  int status = -1;  // the exit status; -1 when the tool did not exit (a signal)
  std::string out, err;

  bool one_line_naming(const std::string& what) const {
    return std::count(err.begin(), err.end(), '\n') == 1 && err.back() == '\n' &&
           err.find(what) != std::string::npos;
  }
};

// All of `fd` until its end.
std::string read_all(int fd) {
  std::string text;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n == 0) return text;
    if (n < 0 && errno == EINTR) continue;
    REQUIRE(n > 0);
    text.append(buffer, size_t(n));
  }
}

// Runs build/bin/TOOL ARGS in `dir`; standard output to a file there, standard error through a pipe.
ToolRun run(const std::string& dir, const std::string& tool, const std::vector<std::string>& args) {
  const std::string path = std::string(FIXEL_BINARY_DIR) + "/bin/" + tool;
  const std::string out_file = dir + "/stdout.txt";
  std::vector<std::string> command = fixel::test::tool_command(path, args);
  const std::vector<char*> argv = fixel::test::exec_argv(command);
  int err[2];
  REQUIRE(::pipe(err) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::dup2(err[1], 2);
    if (!std::freopen(out_file.c_str(), "w", stdout) || ::chdir(dir.c_str()) != 0) ::_exit(126);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(err[1]);
  ToolRun r;
  r.err = read_all(err[0]);
  ::close(err[0]);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  if (WIFEXITED(status)) r.status = WEXITSTATUS(status);
  std::ifstream out(out_file);
  r.out.assign(std::istreambuf_iterator<char>(out), {});
  return r;
}

std::string mesh() { return std::string(FIXEL_SOURCE_DIR) + "/meshes/icosphere-2.fxm"; }

// A command line that must be refused as a usage error: exit 2, one line "TOOL: ..." naming `named`, short.
struct UsageCase {
  std::vector<std::string> args;
  std::string named;
};

void check_usage_errors(const std::string& dir, const std::string& tool, const std::vector<UsageCase>& cases) {
  for (const UsageCase& c : cases) {
    INFO(c.named);
    const ToolRun r = run(dir, tool, c.args);
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(r.one_line_naming(tool + ": "));
    CHECK(r.one_line_naming(c.named));
    CHECK(r.err.size() < 200);
  }
}

}  // namespace

TEST_CASE("fixel-sim: flags take no value, options no empty value, usage errors exit 2 with one line") {
  TempDir dir;
  check_usage_errors(dir.path, "fixel-sim", {
      {{"render", "--mesh", mesh(), "--dither=maybe", "-o", "a.png"}, "--dither: a flag, it takes no value"},
      {{"render", "--mesh", mesh(), "--no-dither=yes", "-o", "a.png"}, "--no-dither: a flag, it takes no value"},
      {{"render", "--mesh", mesh(), "--width", "", "-o", "a.png"}, "--width: needs a value"},
      {{"render", "--mesh", mesh(), "--fovy", "", "-o", "a.png"}, "--fovy: needs a value"},
      {{"render", "--mesh", mesh()}, "--output is required"},
      {{"render", "--mesh", mesh(), "-o", "a.png", "--no-such-option"}, "--no-such-option"},
      {{"no-such-command"}, "A subcommand is required"},  // CLI11 checks that before the unexpected argument
  });
  CHECK_FALSE(std::filesystem::exists(dir.file("a.png")));
}

TEST_CASE("fixel-sim: a bad file and a failed comparison exit 1, help 0") {
  TempDir dir;
  const std::string bad = dir.write("bad.toml", "mesh = \n");
  ToolRun r = run(dir.path, "fixel-sim", {"render", bad, "-o", "a.png"});
  CHECK(r.status == 1);
  CHECK(r.one_line_naming(bad));
  REQUIRE(run(dir.path, "fixel-sim", {"render", "--mesh", mesh(), "-o", "a.png"}).status == 0);
  REQUIRE(run(dir.path, "fixel-sim", {"render", "--mesh", mesh(), "--translate", "0,0,-4", "-o", "b.png"}).status == 0);
  r = run(dir.path, "fixel-sim", {"compare", "a.png", "b.png", "--max-error", "0"});
  CHECK(r.status == 1);  // compare's own failure, not a usage error
  CHECK(run(dir.path, "fixel-sim", {"--help"}).status == 0);
  CHECK(run(dir.path, "fixel-sim", {"render", "--help"}).status == 0);
}

TEST_CASE("fixel-sim, fixel-run and fixel-bench: --version prints the name and firmware_core's version, exits 0") {
  TempDir dir;
  for (const std::string tool : {"fixel-sim", "fixel-run", "fixel-bench"}) {
    const ToolRun r = run(dir.path, tool, {"--version"});
    INFO(tool << ": " << r.err);
    CHECK(r.status == 0);
    CHECK(r.out == tool + " " + fixel::version_string + "\n");
    CHECK(r.err.empty());
  }
}

TEST_CASE("fixel-sim render --help states the defaults the built-in scene uses") {
  TempDir dir;
  const ToolRun r = run(dir.path, "fixel-sim", {"render", "--help"});
  REQUIRE(r.status == 0);
  INFO(r.out);
  // The built-in scene (without a scene file) is at z = -3 and turns 2 degrees a frame; a scene file's default
  // (a key left out) is scene.h's.
  CHECK(r.out.find("default 0,0,0; without a scene file 0,0,-3]") != std::string::npos);
  CHECK(r.out.find("default 0; without a scene file 2]") != std::string::npos);
}

TEST_CASE("fixel-run: range, config and mesh messages name the option or file, in one line") {
  TempDir dir;
  dir.write("some.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  dir.write("underscore.toml", "spi_mode = 7\n");
  dir.write("unknown.toml", "fb = \"/dev/fb0\"\nbogus = 1\n");
  dir.write("flag-false.toml", "quiet = false\n");
  dir.write("empty-width.toml", "width = \"\"\n");
  dir.write("teapot.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  check_usage_errors(dir.path, "fixel-run", {
      {{"--frames", "-1"}, "--frames: a frame count, 0 (until stopped) or more, got -1"},
      {{"--max-fps", "1e-12"}, "--max-fps: 0 (no cap) or 0.01 to 1000 frames a second, got 1e-12"},
      {{"--max-fps", "nan"}, "--max-fps:"},
      {{"--max-fps", "1001"}, "--max-fps:"},
      {{"--config", "some.png"}, "some.png: not a TOML file of options"},
      {{"--config", "underscore.toml"}, "underscore.toml: unknown key spi_mode (keys are the long option names, here "
                                        "spi-mode)"},
      {{"--config", "unknown.toml"}, "unknown.toml: unknown key bogus"},
      {{"--config", "flag-false.toml"}, "flag-false.toml: quiet: a flag, set with `quiet = true` or left out"},
      {{"--config", "empty-width.toml"}, "--width: needs a value"},
      {{"--width", ""}, "--width: needs a value"},
      {{"--spi-hz", ""}, "--spi-hz: needs a value"},
      {{"--no-dither=yes"}, "--no-dither: a flag, it takes no value"},
  });
  // A mesh to bake first says so whether it is the scene argument or --mesh, in the same words.
  const ToolRun positional = run(dir.path, "fixel-run", {"teapot.obj"});
  const ToolRun option = run(dir.path, "fixel-run", {"--mesh", "teapot.obj"});
  CHECK(positional.status == 1);
  CHECK(positional.one_line_naming("teapot.obj: fixel-run draws baked meshes; bake it first"));
  CHECK(positional.err == option.err);
  // A baked mesh as the scene argument is drawn in the default scene: what stops this run is the missing display.
  const ToolRun baked = run(dir.path, "fixel-run", {mesh()});
  CHECK(baked.status == 1);
  CHECK(baked.one_line_naming("fixel-run: no display"));
}

TEST_CASE("fixel-bench: usage errors exit 2 with one line") {
  TempDir dir;
  ToolRun r = run(dir.path, "fixel-bench", {"--frames", "0"});
  CHECK(r.status == 2);
  CHECK(r.one_line_naming("fixel-bench: --frames"));
  r = run(dir.path, "fixel-bench", {"--only", "no-such-case"});
  CHECK(r.status == 2);
  CHECK(r.one_line_naming("fixel-bench: --only: no case named 'no-such-case'"));
  CHECK(r.out.empty());
  CHECK(run(dir.path, "fixel-bench", {"--list"}).status == 0);
}

// (A test name may not start with "-", which Catch2 reads as an option, nor hold ";", which splits it in CTest.)
TEST_CASE("the threads option is 1..64 in fixel-run, fixel-sim render and fixel-bench, and the frame is one thread's") {
  TempDir dir;
  for (const char* n : {"0", "65", "two"}) {
    check_usage_errors(dir.path, "fixel-run", {{{"--threads", n}, "--threads"}});
    check_usage_errors(dir.path, "fixel-sim", {{{"render", "--mesh", mesh(), "-o", "a.png", "--threads", n}, "--threads"}});
    check_usage_errors(dir.path, "fixel-bench", {{{"--threads", n}, "--threads"}});
  }
  check_usage_errors(dir.path, "fixel-bench", {
      {{"--size", "640"}, "--size: expected WxH"},
      {{"--size", "0x480"}, "--size: expected WxH"},
      {{"--band-height", "241"}, "--band-height: 241 rows, more than the frame's height 240"},
  });
  const std::vector<std::string> scene = {"render", "--mesh", mesh(), "--translate", "0,0,-2", "--band-height", "10"};
  std::vector<std::string> one = scene, three = scene;
  one.insert(one.end(), {"-o", "one.png"});
  three.insert(three.end(), {"-o", "three.png", "--threads", "3"});
  REQUIRE(run(dir.path, "fixel-sim", one).status == 0);
  REQUIRE(run(dir.path, "fixel-sim", three).status == 0);
  std::ifstream a(dir.file("one.png"), std::ios::binary), b(dir.file("three.png"), std::ios::binary);
  const std::string a_bytes(std::istreambuf_iterator<char>(a), {}), b_bytes(std::istreambuf_iterator<char>(b), {});
  CHECK(a_bytes.size() > 100);
  CHECK(a_bytes == b_bytes);
}

TEST_CASE("a scene of several objects: fixel-sim renders and references it, fixel-run loads every object's mesh") {
  TempDir dir;
  const std::string scene = std::string(FIXEL_SOURCE_DIR) + "/tests/precision/objects-occluding.toml";
  REQUIRE(run(dir.path, "fixel-sim", {"render", scene, "-o", "firmware.png"}).status == 0);
  REQUIRE(run(dir.path, "fixel-sim", {"reference", scene, "-o", "reference.png"}).status == 0);
  // What SceneRenderer draws from the same scene and meshes, pixel for pixel.
  const fixel::platform::Scene s = fixel::platform::load_scene(scene);
  const std::vector<fixel::host::SceneMesh> meshes = fixel::host::load_scene_meshes(s);
  fixel::platform::SceneRenderer renderer(s, fixel::host::baked_views(meshes), scene);
  fixel::platform::FrameImage frame;
  REQUIRE(renderer.render(0, frame) == fixel::Status::ok);
  CHECK(fixel::host::read_png(dir.file("firmware.png")).rgb == fixel::host::to_image(frame).rgb);
  CHECK(fixel::host::read_png(dir.file("reference.png")).width == s.width);

  // fixel-run opens each object's mesh before the display: a missing or unbaked one is named.
  const std::string cube = std::string(FIXEL_SOURCE_DIR) + "/meshes/torus.fxm";  // one without coordinates
  dir.write("missing.toml", "[[object]]\nmesh = \"" + cube + "\"\n[[object]]\nmesh = \"gone.fxm\"\n");
  dir.write("unbaked.toml", "[[object]]\nmesh = \"" + cube + "\"\n[[object]]\nmesh = \"teapot.obj\"\n");
  dir.write("both.toml", "[[object]]\nmesh = \"" + cube + "\"\n[[object]]\nmesh = \"" + mesh() + "\"\n");
  const ToolRun missing = run(dir.path, "fixel-run", {"missing.toml"});
  CHECK(missing.status == 1);
  CHECK(missing.one_line_naming("gone.fxm"));
  CHECK(run(dir.path, "fixel-run", {"unbaked.toml"}).one_line_naming("teapot.obj: fixel-run draws baked meshes"));
  const ToolRun both = run(dir.path, "fixel-run", {"both.toml"});
  CHECK(both.one_line_naming("fixel-run: no display"));  // both meshes loaded: only the display is missing
  CHECK(run(dir.path, "fixel-run", {"both.toml", "--hud"}).one_line_naming("fixel-run: no display"));
}

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string blob_text(const std::vector<uint8_t>& blob) { return {blob.begin(), blob.end()}; }

// An 8 × 4 PNG of distinct colours in dir; its path.
std::string texture_png(const TempDir& dir, const std::string& name) {
  fixel::host::Image image{8, 4, std::vector<uint8_t>(8 * 4 * 3)};
  for (size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = uint8_t(i * 37 % 251);
  fixel::host::write_png(dir.file(name), image);
  return dir.file(name);
}

}  // namespace

TEST_CASE("fixel-sim texture bakes a PNG to .fxt and a header, reporting its levels") {
  TempDir dir;
  const std::string png = texture_png(dir, "wood.png");
  ToolRun r = run(dir.path, "fixel-sim", {"texture", "wood.png", "-o", "wood.fxt", "--header", "wood.h"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::vector<uint8_t> expected =
      fixel::host::bake_texture(fixel::host::read_png(png), fixel::TexelFormat::rgb565, true, png);
  CHECK(file_bytes(dir.file("wood.fxt")) == blob_text(expected));
  // 8×4 rgb565: levels of 64, 16, 4 and 2 bytes after the 64-byte header, each 4-byte aligned.
  CHECK(r.out.find("wood.png: 8×4 rgb565, 4 levels, 152 bytes\n") != std::string::npos);
  CHECK(r.out.find("  level 3: 1×1 at byte 148, 2 bytes\n") != std::string::npos);
  CHECK(fixel::test::header_compiles(dir.file("wood.h"),
                                     "static_assert(sizeof(wood) == wood_size && wood_size == 152);\n"));

  r = run(dir.path, "fixel-sim",
          {"texture", "wood.png", "-o", "flat.fxt", "--format", "rgb888", "--no-mipmaps", "--header", "flat.h",
           "--symbol", "flat_wood"});
  REQUIRE(r.status == 0);
  CHECK(file_bytes(dir.file("flat.fxt")) ==
        blob_text(fixel::host::bake_texture(fixel::host::read_png(png), fixel::TexelFormat::rgb888, false, png)));
  CHECK(file_bytes(dir.file("flat.h")).find("unsigned char flat_wood[] = {") != std::string::npos);

  // Not a power of two: refused, nothing written.
  fixel::host::write_png(dir.file("odd.png"), fixel::host::Image{6, 4, std::vector<uint8_t>(6 * 4 * 3)});
  r = run(dir.path, "fixel-sim", {"texture", "odd.png", "-o", "odd.fxt"});
  CHECK(r.status == 1);
  CHECK(r.one_line_naming("odd.png: 6×4 is not a power of two on each side; resize it (e.g. to 8×4)"));
  CHECK_FALSE(std::filesystem::exists(dir.file("odd.fxt")));
}

TEST_CASE("fixel-sim texture and mesh --texture: usage errors exit 2 with one line") {
  TempDir dir;
  texture_png(dir, "wood.png");
  check_usage_errors(dir.path, "fixel-sim", {
      {{"texture", "wood.png"}, "--output is required"},
      {{"texture", "wood.png", "-o", "a.fxt", "--format", "bgr565"}, "--format: bgr565 not in {rgb565,rgb888}"},
      {{"texture", "wood.png", "-o", "a.fxt", "--symbol", "a"}, "--symbol requires --header"},
      {{"texture", "wood.png", "-o", "a.fxt", "--no-mipmaps=no"}, "--no-mipmaps: a flag, it takes no value"},
      {{"mesh", mesh(), "--texture-output", "a.fxt"}, "--texture-output requires --texture"},
      {{"mesh", mesh(), "--texture", ""}, "--texture: needs a value"},
  });
  CHECK_FALSE(std::filesystem::exists(dir.file("a.fxt")));
}

TEST_CASE("fixel-sim mesh --texture writes the texture beside the .fxm and both arrays in one header") {
  TempDir dir;
  const std::string png = texture_png(dir, "wood.png");
  ToolRun r = run(dir.path, "fixel-sim", {"mesh", mesh(), "--texture", "wood.png", "-o", "model.fxm", "--header",
                                          "model.h"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string texture = blob_text(fixel::host::load_texture(png));
  CHECK(file_bytes(dir.file("model.fxt")) == texture);
  CHECK_NOTHROW(fixel::platform::BakedMeshFile(dir.file("model.fxm")));
  const std::string header = file_bytes(dir.file("model.h"));
  CHECK(header.find("unsigned char model[] = {") != std::string::npos);
  CHECK(header.find("unsigned char model_texture[] = {") != std::string::npos);
  CHECK(fixel::test::header_compiles(
      dir.file("model.h"), "static_assert(sizeof(model) == model_size && sizeof(model_texture) == model_texture_size);\n"
                           "static_assert(model_texture_size == " + std::to_string(texture.size()) + ");\n"));

  // A baked .fxt as the texture, to a path of its own, the symbol given.
  r = run(dir.path, "fixel-sim", {"mesh", mesh(), "--texture", "model.fxt", "--texture-output", "t/copy.fxt",
                                  "--header", "m.h", "--symbol", "ico"});
  CHECK(r.status == 1);  // the folder t does not exist: nothing is written
  CHECK(r.one_line_naming("t/copy.fxt: "));
  CHECK_FALSE(std::filesystem::exists(dir.file("m.h")));
  std::filesystem::create_directory(dir.file("t"));
  r = run(dir.path, "fixel-sim", {"mesh", mesh(), "--texture", "model.fxt", "--texture-output", "t/copy.fxt",
                                  "--header", "m.h", "--symbol", "ico"});
  REQUIRE(r.status == 0);
  CHECK(file_bytes(dir.file("t/copy.fxt")) == texture);
  CHECK(file_bytes(dir.file("m.h")).find("unsigned char ico_texture[] = {") != std::string::npos);

  // A bad texture stops the whole command.
  dir.write("bad.fxt", "FXT1 and nothing more, which is shorter than a header");
  r = run(dir.path, "fixel-sim", {"mesh", mesh(), "--texture", "bad.fxt", "-o", "other.fxm"});
  CHECK(r.status == 1);
  CHECK(r.one_line_naming("bad.fxt: " + std::string(fixel::texture_error_text(fixel::TextureError::too_small))));
  CHECK_FALSE(std::filesystem::exists(dir.file("other.fxm")));
}

TEST_CASE("a textured object whose mesh has no texture coordinates is refused by name, fixel-run before the display") {
  TempDir dir;
  const std::string cube = std::string(FIXEL_SOURCE_DIR) + "/meshes/torus.fxm";  // one without coordinates
  dir.write("textured.toml", "[[object]]\nmesh = \"" + mesh() + "\"\n[[object]]\nmesh = \"" + cube +
                                 "\"\n[object.texture]\nfile = \"brick.fxt\"\n");
  const std::string named = "textured.toml: object[1].texture.file brick.fxt"
                            " needs texture coordinates, and the mesh " + cube + " has none";
  for (const char* command : {"render", "reference"}) {
    const ToolRun r = run(dir.path, "fixel-sim", {command, "textured.toml", "-o", "out.png"});
    CHECK(r.status == 1);
    CHECK(r.one_line_naming(named));
  }
  const ToolRun r = run(dir.path, "fixel-run", {"textured.toml"});
  CHECK(r.status == 1);
  CHECK(r.one_line_naming(named));
}
