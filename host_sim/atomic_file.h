// Output files of the host tools: written under a temporary name in the same folder and renamed into place, so a
// failure never leaves a half-written file. Every writer of the tools (meshes, baked meshes, headers, PNGs, the
// precision tables) goes through this one function.
#pragma once
#include <string>

namespace fixel::host {

// Writes data to a temporary file beside path and renames it into place; on failure the temporary file is removed
// and a ToolError "path: problem" thrown.
void write_file_atomic(const std::string& path, const std::string& data);

}  // namespace fixel::host
