// The render loop of fixel-run: scene frames to a display until done or asked to stop, with a report a second.
// The soak tests drive this same loop.
#pragma once
#include <cstdio>

#include "display.h"
#include "scene_renderer.h"

namespace fixel::platform {

struct RunOptions {
  long frames = 0;        // 0: until stopped
  double max_fps = 0;     // 0: as fast as it goes
  std::FILE* report = nullptr;  // once a second: fps, frame time, the display's figures; nullptr for none
};

struct RunResult {
  long frames = 0;
  double seconds = 0;
};

// SIGINT and SIGTERM set the stop flag; the loop finishes the frame it is in and returns, and the display's
// destructor restores the console and releases the lines. A second signal, for a run the first could not end (a
// display stuck in a driver call), puts the console back at once (ConsoleGraphicsMode::restore_now) and ends the
// process by that signal; the kernel then releases the lines with the process's files.
void install_stop_handlers();
void request_stop();
bool stop_requested();

RunResult run_scene(SceneRenderer& renderer, Display& display, const RunOptions& options);

}  // namespace fixel::platform
