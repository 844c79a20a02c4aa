// SPDX-License-Identifier: MIT
// The command-line conventions of fixel-sim, fixel-run and fixel-bench (CLI11): a usage error is one line on stderr,
// "PROGRAM: what is wrong", and exit status 2; --help and --version print and exit 0; every other failure (a bad
// file, a device) is the program's own, exit status 1. Flags take no value (`--dither`, never `--dither=maybe`;
// CLI11 still lets `--quiet=true` through, which means `--quiet`).
#pragma once
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace fixel::platform {

constexpr int usage_error_status = 2;

// Parses the command line into `app` (running its callbacks: fixel-sim's subcommands do their work there). Empty
// when the program is to go on; else the status to exit with, the message or help already printed. A
// CLI::RuntimeError a callback throws keeps its status, unprinted (compare's failed thresholds exit 1).
std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv, const char* program);

// `option` (e.g. "--config") reads options from a TOML file, parsed by toml++: a file that is not TOML is refused
// with its line, and so is a key that names no long option of `app` (`spi_mode` where the option is --spi-mode)
// or a table. Values are strings, numbers, booleans or arrays of them (an array repeats the option); a flag is
// set with `true` only, as the command line sets it by its name alone. The command line wins over the file.
void add_toml_config(CLI::App& app, const std::string& option, const std::string& help);

// --threads N into `threads`: 1..max_band_threads (band_threads.h), threads drawing a frame's bands, the program's
// own included. A usage error out of range.
void add_threads_option(CLI::App& app, int& threads);

}  // namespace fixel::platform
