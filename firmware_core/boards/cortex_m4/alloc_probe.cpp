// SPDX-License-Identifier: MIT
// A deliberate heap user, linked like the firmware but with newlib's system call stubs so that the link succeeds:
// the CTest bare_metal_link_check_catches_new expects check_link.cmake to reject alloc_probe.elf.
#include "startup.h"

namespace {
int* volatile kept;  // the allocation escapes, so the compiler cannot elide it
}

bool fixel::board::run() {
  kept = new int(1);
  return *kept == 1;
}
