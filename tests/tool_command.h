// SPDX-License-Identifier: MIT
// The command line that runs one of the project's built programs from a test: the program itself, or in a cross
// build the emulator the build runs its tests with (qemu-user) and then the program, since the kernel cannot exec a
// foreign binary unless binfmt_misc is set up for it, which the cross suites do not require.
#pragma once
#include <sstream>
#include <string>
#include <vector>

namespace fixel::test {

// FIXEL_TOOL_EMULATOR: CMAKE_CROSSCOMPILING_EMULATOR with spaces between its items (empty natively).
inline std::vector<std::string> tool_command(const std::string& program, const std::vector<std::string>& args) {
  std::vector<std::string> command;
  std::istringstream emulator(FIXEL_TOOL_EMULATOR);
  for (std::string item; emulator >> item;) command.push_back(item);
  command.push_back(program);
  command.insert(command.end(), args.begin(), args.end());
  return command;
}

// argv for execvp over `command`, which must outlive it.
inline std::vector<char*> exec_argv(std::vector<std::string>& command) {
  std::vector<char*> argv;
  argv.reserve(command.size() + 1);
  for (std::string& item : command) argv.push_back(item.data());
  argv.push_back(nullptr);
  return argv;
}

}  // namespace fixel::test
