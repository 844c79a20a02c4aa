// The render loop: begin_frame, the frame (straight into the display's memory when it offers it, else band by band),
// end_frame, pacing, and the once-a-second report.
#include "run_loop.h"

#include <csignal>
#include <chrono>
#include <string>
#include <thread>

#include "console.h"

namespace fixel::platform {

namespace {

// The process-wide state of fixel-run: what a signal handler may touch.
volatile std::sig_atomic_t stop_flag = 0;
volatile std::sig_atomic_t signalled = 0;

// Async-signal-safe calls only: restore_now, sigaction, raise.
void on_signal(int sig) {
  stop_flag = 1;
  if (!signalled) {
    signalled = 1;
    return;
  }
  ConsoleGraphicsMode::restore_now();
  struct sigaction fallback {};
  fallback.sa_handler = SIG_DFL;
  sigemptyset(&fallback.sa_mask);
  sigaction(sig, &fallback, nullptr);
  std::raise(sig);  // blocked while this handler runs: delivered, with the default action, as it returns
}

void to_display(void* user, const Band& band) { static_cast<Display*>(user)->band(band); }

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void request_stop() { stop_flag = 1; }
bool stop_requested() { return stop_flag != 0; }

RunResult run_scene(SceneRenderer& renderer, Display& display, const RunOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto report_start = start;
  long report_frames = 0;
  double report_busy = 0;
  RunResult result;
  const auto frame_budget = options.max_fps > 0 ? std::chrono::duration<double>(1.0 / options.max_fps)
                                                 : std::chrono::duration<double>(0);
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
    if (frame_budget.count() > 0) std::this_thread::sleep_until(t0 + frame_budget);
    const double since = std::chrono::duration<double>(clock::now() - report_start).count();
    if (options.report && since >= 1.0) {
      const std::string extra = display.report();
      std::fprintf(options.report, "%.1f fps, %.2f ms/frame%s%s\n", double(report_frames) / since,
                   1000.0 * report_busy / double(report_frames), extra.empty() ? "" : ", ", extra.c_str());
      std::fflush(options.report);
      report_start = clock::now();
      report_frames = 0;
      report_busy = 0;
    }
  }
  result.seconds = std::chrono::duration<double>(clock::now() - start).count();
  return result;
}

}  // namespace fixel::platform
