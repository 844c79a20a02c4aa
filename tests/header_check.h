// SPDX-License-Identifier: MIT
// Whether a generated header is C++ a compiler accepts: the compiler this suite was built with, so the check runs
// wherever the tests do.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fixel::test {

// Compiles (syntax only) a file that includes `header` and then holds `checks` (static_asserts on its arrays).
inline bool header_compiles(const std::string& header, const std::string& checks) {
  const std::string source = header + ".check.cpp";
  std::ofstream(source) << "#include \"" << std::filesystem::path(header).filename().string() << "\"\n" << checks;
  const std::string command = std::string(FIXEL_TEST_CXX) + " -std=c++17 -fsyntax-only -Wall -Werror " + source;
  const bool ok = std::system(command.c_str()) == 0;
  std::filesystem::remove(source);
  return ok;
}

}  // namespace fixel::test
