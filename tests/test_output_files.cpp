// SPDX-License-Identifier: MIT
// Output files never destroy what is not theirs: fixel-sim itself (the built binary, in a forked child) refuses
// targets that are not regular files, follows a symbolic link to a regular file, writes through no planted
// temporary, keeps a replaced file's mode, and leaves no new or half-written file when a command fails part-way:
// a bad second output, a full disk (RLIMIT_FSIZE), or a signal during a long render.
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <functional>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "image.h"
#include "temp_dir.h"
#include "tool_command.h"

namespace fs = std::filesystem;
using fixel::test::TempDir;

namespace {

const std::string kFixelSim = FIXEL_SIM;
const std::string kMesh = FIXEL_SOURCE_DIR "/meshes/icosphere-1.fxm";
const std::string kMeshObj = FIXEL_SOURCE_DIR "/meshes/cube.obj";

// fixel-sim running in a forked child, its standard error captured and its standard output discarded.
class FixelSim {
 public:
  // in_child runs in the child just before the exec (limits, files planted under the child's pid).
  explicit FixelSim(const std::vector<std::string>& args, const std::function<void()>& in_child = {}) {
    int pipe_fds[2];
    REQUIRE(::pipe(pipe_fds) == 0);
    std::vector<std::string> command = fixel::test::tool_command(kFixelSim, args);
    const std::vector<char*> argv = fixel::test::exec_argv(command);
    pid_ = ::fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      ::dup2(pipe_fds[1], STDERR_FILENO);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDOUT_FILENO);
      if (in_child) in_child();
      ::execvp(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(pipe_fds[1]);
    err_fd_ = pipe_fds[0];
  }
  FixelSim(const FixelSim&) = delete;
  FixelSim& operator=(const FixelSim&) = delete;
  ~FixelSim() {
    if (err_fd_ >= 0) wait();
  }

  pid_t pid() const { return pid_; }

  // Waits for the child's end; its wait status.
  int wait() {
    char buffer[4096];
    ssize_t n = 0;
    while ((n = ::read(err_fd_, buffer, sizeof buffer)) > 0) errors_.append(buffer, static_cast<size_t>(n));
    ::close(err_fd_);
    err_fd_ = -1;
    int status = 0;
    REQUIRE(::waitpid(pid_, &status, 0) == pid_);
    return status;
  }
  const std::string& errors() const { return errors_; }

 private:
  pid_t pid_ = -1;
  int err_fd_ = -1;
  std::string errors_;
};

// Exit code 1 with one line on stderr that contains `names`; the line is returned for further checks.
std::string expect_refusal(FixelSim& run, const std::string& names) {
  const int status = run.wait();
  INFO(run.errors());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  CHECK(std::count(run.errors().begin(), run.errors().end(), '\n') == 1);
  CHECK(run.errors().find(names) != std::string::npos);
  return run.errors();
}

void expect_success(FixelSim& run) {
  const int status = run.wait();
  INFO(run.errors());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}

// render of the icosphere at 64x48 (or as `more` says) to out.
std::vector<std::string> render_args(const std::string& out, std::vector<std::string> more = {}) {
  std::vector<std::string> args{"render", "--mesh", kMesh, "-o", out};
  if (std::find(more.begin(), more.end(), "--width") == more.end())
    args.insert(args.end(), {"--width", "64", "--height", "48"});
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::string load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool is_png(const std::string& path) { return load(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

mode_t file_type(const std::string& path) {
  struct stat status {};
  REQUIRE(::lstat(path.c_str(), &status) == 0);
  return status.st_mode & S_IFMT;
}

// A socket file at path (bound, then the descriptor closed: the file stays).
void make_socket(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  REQUIRE(path.size() < sizeof address.sun_path);
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  CHECK(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
  ::close(fd);
}

}  // namespace

TEST_CASE("a target that is not a regular file is refused with one line naming it, and left as it was") {
  TempDir dir;
  const std::string target = dir.file("target");
  mode_t type = 0;
  std::string kind;
  SECTION("FIFO") {
    REQUIRE(::mkfifo(target.c_str(), 0644) == 0);
    type = S_IFIFO, kind = "is a FIFO";
  }
  SECTION("directory") {
    fs::create_directory(target);
    type = S_IFDIR, kind = "is a directory";
  }
  SECTION("socket") {
    make_socket(target);
    type = S_IFSOCK, kind = "is a socket";
  }
  SECTION("character device (as /dev/null), root only") {
    if (::geteuid() != 0) {
      WARN("skipped: mknod needs root (CI runs as root)");
      return;
    }
    REQUIRE(::mknod(target.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0);
    type = S_IFCHR, kind = "is a character device";
  }
  const std::set<std::string> before = dir.names();
  FixelSim run(render_args(target));
  expect_refusal(run, target + ": " + kind + ", not a regular file; not replaced");
  CHECK(file_type(target) == type);
  CHECK(dir.names() == before);  // no temporary left beside it
}

TEST_CASE("a symbolic link is followed to a regular file, and refused when it leads nowhere") {
  TempDir dir;
  const std::string link = dir.file("link.png"), real = dir.file("real.png");
  SECTION("to a regular file: the link stays, the file it points to is replaced") {
    dir.write("real.png", "old contents");
    fs::create_symlink("real.png", link);
    FixelSim run(render_args(link));
    expect_success(run);
    CHECK(fs::is_symlink(link));
    CHECK(fs::read_symlink(link) == "real.png");
    CHECK(is_png(real));
    CHECK(dir.names() == std::set<std::string>{"link.png", "real.png"});
  }
  SECTION("to a FIFO: refused, naming both") {
    REQUIRE(::mkfifo(real.c_str(), 0644) == 0);
    fs::create_symlink("real.png", link);
    FixelSim run(render_args(link));
    expect_refusal(run, link + ": links to " + real + ", a FIFO, not a regular file; not replaced");
    CHECK(fs::is_symlink(link));
    CHECK(file_type(real) == S_IFIFO);
  }
  SECTION("dangling") {
    fs::create_symlink("missing.png", link);
    FixelSim run(render_args(link));
    expect_refusal(run, link + ": is a symbolic link to a missing file; not followed");
    CHECK(fs::is_symlink(link));
    CHECK(dir.names() == std::set<std::string>{"link.png"});
  }
  SECTION("a loop") {
    fs::create_symlink("link.png", link);
    FixelSim run(render_args(link));
    expect_refusal(run, link + ": is a loop of symbolic links");
    CHECK(fs::is_symlink(link));
    CHECK(dir.names() == std::set<std::string>{"link.png"});
  }
}

TEST_CASE("a link planted at the old predictable temporary name is never written through") {
  TempDir dir;
  const std::string out = dir.file("out.png"), victim = dir.file("victim");
  dir.write("victim", "must stay");
  // Planted by the child under its own pid just before the exec, so the name is the one the old code used.
  FixelSim run(render_args(out), [&] {
    const std::string planted = out + ".tmp-" + std::to_string(::getpid());
    if (::symlink(victim.c_str(), planted.c_str()) != 0) ::_exit(126);
  });
  expect_success(run);
  CHECK(load(victim) == "must stay");
  CHECK(is_png(out));
  CHECK(dir.names().size() == 3);  // out.png, victim and the planted link, unused
}

TEST_CASE("a replaced file keeps its mode") {
  TempDir dir;
  const std::string out = dir.file("out.png");
  dir.write("out.png", "old");
  REQUIRE(::chmod(out.c_str(), 0640) == 0);
  FixelSim run(render_args(out));
  expect_success(run);
  CHECK(is_png(out));
  struct stat status {};
  REQUIRE(::stat(out.c_str(), &status) == 0);
  CHECK((status.st_mode & 07777) == 0640);
}

TEST_CASE("render -o with --depth-out: when one output fails, neither is written") {
  TempDir dir;
  const std::string out = dir.file("a.png");
  std::string depth;
  SECTION("depth target a FIFO") {
    depth = dir.file("d.png");
    REQUIRE(::mkfifo(depth.c_str(), 0644) == 0);
  }
  SECTION("depth target in a missing folder") { depth = dir.file("missing/d.png"); }
  const std::set<std::string> before = dir.names();
  FixelSim run(render_args(out, {"--depth-out", depth}));
  expect_refusal(run, depth + ": ");
  CHECK(dir.names() == before);
}

TEST_CASE("mesh -o --header --obj: when one output fails, none is written") {
  TempDir dir;
  const std::string fxm = dir.file("m.fxm"), header = dir.file("m.h"), obj = dir.file("m.obj");
  std::string bad;
  SECTION("the OBJ target a directory") {
    fs::create_directory(obj);
    bad = obj;
  }
  SECTION("the header target a FIFO") {
    REQUIRE(::mkfifo(header.c_str(), 0644) == 0);
    bad = header;
  }
  const std::set<std::string> before = dir.names();
  FixelSim run({"mesh", kMeshObj, "-o", fxm, "--header", header, "--symbol", "m", "--obj", obj});
  expect_refusal(run, bad + ": ");
  CHECK(dir.names() == before);
}

TEST_CASE("render --frames on a full disk (RLIMIT_FSIZE) leaves no new file and no temporary") {
  // The frames' sizes, from a render without a limit; then the limit is set one byte below the largest file, so
  // the files staged before it fit and that one does not.
  TempDir free_dir, full_dir;
  const std::vector<std::string> more{"--frames", "6", "--spin-y", "40"};
  {
    FixelSim run(render_args(free_dir.file("f.png"), more));
    expect_success(run);
  }
  std::map<std::string, uintmax_t> sizes;
  for (const std::string& name : free_dir.names()) sizes[name] = fs::file_size(free_dir.file(name));
  REQUIRE(sizes.size() == 6);
  const auto largest = std::max_element(sizes.begin(), sizes.end(),
                                        [](const auto& a, const auto& b) { return a.second < b.second; });
  REQUIRE(sizes.begin()->second < largest->second);  // frame 0 is staged and must then be removed
  const auto limit = static_cast<rlim_t>(largest->second - 1);
  FixelSim run(render_args(full_dir.file("f.png"), more), [limit] {
    const rlimit fsize{limit, limit};
    if (::setrlimit(RLIMIT_FSIZE, &fsize) != 0) ::_exit(126);
  });
  const std::string line = expect_refusal(run, full_dir.file(largest->first) + ": cannot write: ");
  CHECK(line.find(std::strerror(EFBIG)) != std::string::npos);
  CHECK(full_dir.names().empty());
}

TEST_CASE("a signal during a long render leaves no temporary and no output") {
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    INFO("signal " << signal);
    TempDir dir;
    FixelSim run(render_args(dir.file("f.png"), {"--frames", "400", "--width", "640", "--height", "480"}));
    // Once the first temporary exists the render is under way; its name is random, not the pid.
    std::set<std::string> seen;
    for (int i = 0; i < 3000 && seen.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      seen = dir.names();
    }
    REQUIRE(!seen.empty());
    CHECK(std::regex_match(*seen.begin(), std::regex(R"(f-0000\.png\.[0-9a-f]{16}\.tmp)")));
    REQUIRE(::kill(run.pid(), signal) == 0);
    const int status = run.wait();
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == signal);
    CHECK(dir.names().empty());
  }
}

TEST_CASE("texture -o and mesh --texture: a .fxt target that is not a regular file is refused, nothing written") {
  TempDir dir;
  const std::string png = dir.file("wood.png");
  fixel::host::write_png(png, fixel::host::Image{2, 2, std::vector<uint8_t>(2 * 2 * 3, 200)});
  const std::string fxt = dir.file("model.fxt");
  std::string kind;
  SECTION("FIFO") {
    REQUIRE(::mkfifo(fxt.c_str(), 0644) == 0);
    kind = "is a FIFO";
  }
  SECTION("directory") {
    fs::create_directory(fxt);
    kind = "is a directory";
  }
  SECTION("symbolic link to a device") {
    fs::create_symlink("/dev/null", fxt);
    kind = "links to /dev/null, a character device";
  }
  const std::set<std::string> before = dir.names();
  {
    FixelSim run({"texture", png, "-o", fxt, "--header", dir.file("wood.h")});
    expect_refusal(run, fxt + ": " + kind + ", not a regular file; not replaced");
  }
  CHECK(dir.names() == before);
  {
    FixelSim run({"mesh", kMeshObj, "--texture", png, "-o", dir.file("model.fxm"), "--header", dir.file("m.h")});
    expect_refusal(run, fxt + ": " + kind + ", not a regular file; not replaced");
  }
  CHECK(dir.names() == before);  // neither the .fxm nor the header, nor a temporary
}
