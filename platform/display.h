// SPDX-License-Identifier: MIT
// Display: where fixel-run's frames go. A frame is a sequence of finished bands (Renderer::end_frame's sink) between
// begin_frame() and end_frame(); a display that can take the renderer's output in place says so with
// direct_target(), and the frame is then rendered straight into that memory in one band.
#pragma once
#include <fixel/renderer.h>

#include <optional>
#include <stdexcept>
#include <string>

namespace fixel::platform {

class Display {
 public:
  virtual ~Display() = default;
  virtual int32_t width() const = 0;
  virtual int32_t height() const = 0;
  virtual PixelFormat format() const = 0;  // the format to render in

  // Memory the next frame may be rendered into directly (the whole frame, in format()), if the display has it.
  virtual std::optional<Target> direct_target() { return std::nullopt; }

  virtual void begin_frame() {}
  // Rows band.y_begin..band.y_end, finished (not called for direct frames). Calls never overlap, but with band
  // threads (SceneRenderer) the bands of a frame come in any order: each call places its own rows (the framebuffer
  // copies them to their rows, the panel opens a window for a band that does not continue the last one).
  virtual void band(const Band& band) = 0;
  virtual void end_frame() = 0;             // present: flip, copy or flush what changed

  // One line of per-frame figures for fixel-run's once-a-second report (e.g. bytes sent per frame), or "".
  virtual std::string report() const { return {}; }
};

// DisplayError: "DEVICE: problem — what to do", for a device that is missing, refused or not what it should be.
struct DisplayError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A finished band copied into its rows of `to`, the whole frame a display draws (Display::band for displays that
// keep the frame in memory). Throws DisplayError ("DEVICE: ...") for a band of another format or width than `to`, or
// rows outside it.
void copy_band(const Band& band, const Target& to, const std::string& device);

// What to say when open(2) of a display's device node failed with `error`: no such device, then `missing` (what to
// check); permission denied, with the 'video' group that owns such nodes; a directory, "not a KIND device", then
// `example`; else the error's text.
std::string video_device_open_problem(int error, const std::string& missing, const std::string& kind,
                                      const std::string& example);

}  // namespace fixel::platform
