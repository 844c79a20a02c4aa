// SPDX-License-Identifier: MIT
// The render loop: begin_frame, the frame (straight into the display's memory when it offers it, else band by band),
// end_frame, pacing, and the once-a-second report.
#include "run_loop.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <stdexcept>
#include <string>
#include <system_error>

#include "console.h"
#include "drm.h"
#include "scene_file.h"

namespace fixel::platform {

namespace {

using clock = std::chrono::steady_clock;

constexpr int stop_signals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

// The process-wide state of fixel-run: what a signal handler may touch.
volatile std::sig_atomic_t stop_flag = 0;
volatile std::sig_atomic_t signalled = 0;
// The pacing sleep's wake-up: the handler writes a byte (write(2) is async-signal-safe) that the sleep polls for,
// with the time left as the timeout. The byte is never read, so a signal that comes between the flag check and the
// poll still ends the sleep at once. Chosen over blocking the signals and sleeping in ppoll with them unblocked: the
// signals must stay deliverable during the frame, for the second-signal way out of a stuck driver call.
int wake_pipe[2] = {-1, -1};

// Async-signal-safe calls only: write, the restore_now()s (an ioctl each), sigaction, raise.
void on_signal(int sig) {
  stop_flag = 1;
  if (!signalled) {
    signalled = 1;
    const int saved = errno;  // the interrupted code may be about to read errno
    [[maybe_unused]] const ssize_t written = ::write(wake_pipe[1], "s", 1);  // one byte, into an empty pipe
    errno = saved;
    return;
  }
  DrmDisplay::restore_now();  // what the screen showed, then the console's mode
  ConsoleGraphicsMode::restore_now();
  struct sigaction fallback {};
  fallback.sa_handler = SIG_DFL;
  sigemptyset(&fallback.sa_mask);
  sigaction(sig, &fallback, nullptr);
  std::raise(sig);  // blocked while this handler runs: delivered, with the default action, as it returns
}

void to_display(void* user, const Band& band) { static_cast<Display*>(user)->band(band); }

// Until `deadline` or, sooner, until a stop signal. A signal interrupts ppoll (EINTR) or makes the pipe readable.
void sleep_unless_stopped(clock::time_point deadline) {
  for (;;) {
    const auto left = deadline - clock::now();
    if (stop_requested() || left <= clock::duration::zero()) return;
    const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(left);
    timespec timeout{};  // time_t is 32 bits on armhf: at most 100 s are left (min_frame_rate_cap)
    timeout.tv_sec = static_cast<time_t>(seconds.count());
    timeout.tv_nsec = static_cast<long>(std::chrono::nanoseconds(left - seconds).count());
    pollfd wake{wake_pipe[0], POLLIN, 0};  // without stop handlers the fd is -1, which poll ignores
    ::ppoll(&wake, 1, &timeout, nullptr);
  }
}

}  // namespace

void install_stop_handlers() {
  if (wake_pipe[0] < 0 && ::pipe2(wake_pipe, O_CLOEXEC | O_NONBLOCK) != 0)
    throw std::system_error(errno, std::generic_category(), "stop handlers: pipe");
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  for (const int sig : stop_signals) sigaddset(&action.sa_mask, sig);  // one handler at a time: no nesting
  for (const int sig : stop_signals) sigaction(sig, &action, nullptr);
}

bool valid_frame_rate_cap(double fps) { return fps == 0 || (fps >= min_frame_rate_cap && fps <= max_frame_rate_cap); }

bool stop_requested() { return stop_flag != 0; }

std::string fit_scene_to_display(Scene& scene, const Display& display, const std::string& name) {
  const std::string format(pixel_format_names[size_t(display.format())]);
  const bool size_differs = scene.width != display.width() || scene.height != display.height();
  const bool format_differs = scene.pixel_format != format;
  const auto size = [](int width, int height) { return std::to_string(width) + "x" + std::to_string(height); };
  std::string line;
  if (size_differs || format_differs)
    line = "drawing " + size(display.width(), display.height()) + " " + format + ", the display's " +
           (size_differs && format_differs ? "size and format" : size_differs ? "size" : "format") +
           ", in place of the scene's " + size(scene.width, scene.height) + " " + scene.pixel_format + " (" + name +
           ")";
  scene.width = display.width();
  scene.height = display.height();
  scene.pixel_format = format;
  if (scene.band_height > scene.height) scene.band_height = 0;
  return line;
}

std::string hud_line(long frames, double seconds, double busy_seconds) {
  if (frames <= 0 || seconds <= 0) return "-- fps";
  char line[64];
  std::snprintf(line, sizeof line, "%.1f fps %.1f ms", double(frames) / seconds,
                1000.0 * busy_seconds / double(frames));
  return line;
}

RunResult run_scene(SceneRenderer& renderer, Display& display, const RunOptions& options) {
  const auto start = clock::now();
  auto report_start = start;
  long report_frames = 0;
  double report_busy = 0;
  RunResult result;
  if (!valid_frame_rate_cap(options.max_fps)) throw std::invalid_argument("run_scene: max_fps out of range");
  const auto frame_budget = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(options.max_fps > 0 ? 1.0 / options.max_fps : 0.0));
  if (options.hud) renderer.set_hud(hud_line(0, 0, 0));
  while (!stop_requested() && (options.frames == 0 || result.frames < options.frames)) {
    const auto t0 = clock::now();
    display.begin_frame();
    const std::optional<Target> direct = display.direct_target();
    const Status s = direct ? renderer.render(int(result.frames), *direct)
                            : renderer.render(int(result.frames), to_display, &display);
    if (s != Status::ok) throw DisplayError(std::string("render: ") + status_text(s));
    display.end_frame();
    const auto t1 = clock::now();
    ++result.frames;
    ++report_frames;
    report_busy += std::chrono::duration<double>(t1 - t0).count();
    if (frame_budget.count() > 0) sleep_unless_stopped(t0 + frame_budget);
    const double since = std::chrono::duration<double>(clock::now() - report_start).count();
    if ((options.report || options.hud) && since >= 1.0) {
      if (options.hud) renderer.set_hud(hud_line(report_frames, since, report_busy));
      if (options.report) {
        const std::string extra = display.report();
        std::fprintf(options.report, "%.1f fps, %.2f ms/frame%s%s\n", double(report_frames) / since,
                     1000.0 * report_busy / double(report_frames), extra.empty() ? "" : ", ", extra.c_str());
        std::fflush(options.report);
      }
      report_start = clock::now();
      report_frames = 0;
      report_busy = 0;
    }
  }
  result.seconds = std::chrono::duration<double>(clock::now() - start).count();
  return result;
}

}  // namespace fixel::platform
