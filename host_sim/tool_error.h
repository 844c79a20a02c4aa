// SPDX-License-Identifier: MIT
// The one error type of the host tools: its message is "FILE: problem" (or "DEVICE: problem"), printed as one line.
#pragma once
#include <stdexcept>
#include <string>

namespace fixel::host {

struct ToolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ToolError("path: what") — the shape every message takes.
[[noreturn]] inline void fail(const std::string& path, const std::string& what) { throw ToolError(path + ": " + what); }

}  // namespace fixel::host
