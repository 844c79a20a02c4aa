// SPDX-License-Identifier: MIT
// The Cortex-M4 firmware: renders the frame (frame.h) once in each shading mode and prints, through semihosting,
// each frame's checksum line (the CTest compares them with the host's) and the RAM the frames took.
#include <initializer_list>

#include "frame.h"
#include "semihosting.h"
#include "startup.h"

namespace fixel::board {

bool run() {
  char line[160];
  bool ok = true;
  for (const Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    const FrameResult result = render_frame(shading);
    format_result(line, shading, result);
    semihosting::write0(line);
    ok = ok && result.error == nullptr;
  }

  // RAM in all counts the stack's whole reservation, not only its peak.
  const FrameMemory m = frame_memory();
  char* out = append_decimal(append(line, "memory: bands "), m.band_bytes);
  out = append_decimal(append(out, ", scratch "), m.scratch_bytes);
  out = append_decimal(append(out, ", Renderer "), m.renderer_bytes);
  out = append_decimal(append(out, ", stack peak "), stack_peak_bytes());
  out = append_decimal(append(out, " of "), stack_bytes());
  out = append_decimal(append(out, "; RAM "), m.band_bytes + m.scratch_bytes + m.renderer_bytes + stack_bytes());
  out = append_decimal(append(out, " in all; mesh "), m.mesh_bytes);
  out = append_decimal(append(out, " bytes in flash ("), m.mesh_vertices);
  out = append_decimal(append(out, " vertices, "), m.mesh_triangles);
  append(out, " triangles)\n");
  semihosting::write0(line);
  return ok;
}

}  // namespace fixel::board
