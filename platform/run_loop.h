// SPDX-License-Identifier: MIT
// The render loop of fixel-run: scene frames to a display until done or asked to stop, with a report a second.
// The soak tests drive this same loop.
#pragma once
#include <cstdio>
#include <string>

#include "display.h"
#include "scene_renderer.h"

namespace fixel::platform {

// A frame-rate cap is 0 (none) or 0.01 to 1000 frames a second: from a frame every 100 s (a slowly refreshed still)
// to a frame a millisecond, a cap no frame this renderer draws on a board comes near. Beyond either end it is
// surely a typing error, and at 1e-12 the frame period (3e4 years) no longer fits the clock.
constexpr double min_frame_rate_cap = 0.01;
constexpr double max_frame_rate_cap = 1000;
bool valid_frame_rate_cap(double fps);

struct RunOptions {
  long frames = 0;        // 0: until stopped
  double max_fps = 0;     // 0: as fast as it goes; else valid_frame_rate_cap
  std::FILE* report = nullptr;  // once a second: fps, frame time, the display's figures; nullptr for none
  bool hud = false;  // fps and frame time drawn over the frame's top left (hud_line), renewed once a second
};

// The HUD's line: "23.5 fps 41.2 ms" (frame time, drawing only); before the first second's figures, "-- fps".
std::string hud_line(long frames, double seconds, double busy_seconds);

struct RunResult {
  long frames = 0;
  double seconds = 0;
};

// SIGINT, SIGTERM, SIGHUP (a closed ssh session) and SIGQUIT set the stop flag; the loop finishes the frame it is
// in and returns, and the display's destructor restores the console and releases the lines. A pacing sleep ends at
// the signal, so the run stops within a frame whatever the cap. A second signal, for a run the first could not end
// (a display stuck in a driver call), puts the console back at once (ConsoleGraphicsMode::restore_now) and ends the
// process by that signal; the kernel then releases the lines with the process's files. Throws std::system_error when
// the wake-up pipe cannot be made.
void install_stop_handlers();
bool stop_requested();

// fixel-run draws at the display's size and in its format, so that a frame is shown as it is rendered: sets the
// scene's width, height and pixel format to the display's (a band height beyond the new height to 0, the whole
// frame). Returns the line that says so, naming the scene `name`, when they differed; "" when they did not.
std::string fit_scene_to_display(Scene& scene, const Display& display, const std::string& name);

// Throws std::invalid_argument for a max_fps out of range, DisplayError for a render that fails.
RunResult run_scene(SceneRenderer& renderer, Display& display, const RunOptions& options);

}  // namespace fixel::platform
