// SPDX-License-Identifier: MIT
// The Cortex-M4 firmware's frames rendered on the host (frame.h): prints the same checksum lines as the firmware,
// for the CTest that compares the two (tests/CMakeLists.txt, bare_metal_qemu_matches_host).
#include <cstdio>
#include <initializer_list>

#include "frame.h"

using namespace fixel;

int main() {
  bool ok = true;
  for (const Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    const board::FrameResult result = board::render_frame(shading);
    char line[160];
    board::format_result(line, shading, result);
    std::fputs(line, stdout);
    ok = ok && result.error == nullptr;
  }
  return ok ? 0 : 1;
}
