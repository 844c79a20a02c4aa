// SPDX-License-Identifier: MIT
// The shared command-line conventions: exit statuses, one-line usage errors, flags without values, TOML configs.
#include "command_line.h"

#include <CLI/CLI.hpp>
#include <toml++/toml.h>

#include <charconv>
#include <cstdio>
#include <memory>

#include <fixel/version.h>

#include "band_threads.h"
#include "scene_file.h"

namespace fixel::platform {
namespace {

// Every flag of `app` and of its subcommands and option groups refuses `--flag=VALUE`: CLI11 would otherwise take
// `--no-dither=yes`, and `--dither=maybe` would end in a bare std::invalid_argument ("stoll"). Every other option
// refuses an empty value, which CLI11 would turn into 0 (`--spi-hz ""`) or into no value at all (`--width ""`).
void apply_conventions(CLI::App& app) {
  const CLI::Validator not_empty([](const std::string& v) { return v.empty() ? "needs a value, got \"\"" : ""; }, "");
  for (CLI::Option* option : app.get_options()) {
    if (option->get_expected_max() == 0)
      option->disable_flag_override();
    else
      option->check(not_empty);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) apply_conventions(*sub);
}

// CLI11's line for a usage error, with the one it words obscurely put plainly.
std::string usage_message(const CLI::ParseError& e) {
  std::string text = e.what();
  const std::string flag_value = " was given a disallowed flag override";  // CLI11 2.1's ArgumentMismatch::FlagOverride
  if (text.ends_with(flag_value)) {
    const std::string flag = "--" + text.substr(0, text.size() - flag_value.size());
    return flag + ": a flag, it takes no value (give " + flag + " alone)";
  }
  return text;
}

std::string scalar_text(const toml::node& node) {
  if (const auto* s = node.as_string()) return s->get();
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* f = node.as_floating_point()) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, f->get()).ptr;  // shortest exact form
    return {text, end};
  }
  return {};  // a date or time, a table, an array: no option takes one
}

// The options of a TOML file, each key checked against the app's long options.
class TomlConfig final : public CLI::Config {
 public:
  explicit TomlConfig(const CLI::App& app) : app_(app) {}

  std::string to_config(const CLI::App*, bool, bool, std::string) const override {
    return {};  // the tools read configs and never write them
  }
  // A flag's item is checked to be `true` and sent without inputs: the flag's own meaning, as on the command line.
  std::string to_flag(const CLI::ConfigItem&) const override { return "{}"; }

  std::vector<CLI::ConfigItem> from_config(std::istream& in) const override {
    const std::string file = app_.get_config_ptr()->results().front();
    toml::table table;
    try {
      table = toml::parse(in, file);
    } catch (const toml::parse_error& e) {
      throw CLI::ConfigError(file + ": not a TOML file of options: line " + std::to_string(e.source().begin.line) +
                             ": " + printable(e.description()));
    }
    std::vector<CLI::ConfigItem> options;
    for (const auto& [key, value] : table) options.push_back(item(file, std::string(key.str()), value));
    return options;
  }

 private:
  CLI::ConfigItem item(const std::string& file, const std::string& key, const toml::node& value) const {
    const CLI::Option* option = app_.get_option_no_throw("--" + key);
    if (!option) option = app_.get_option_no_throw(key);  // a positional, by its name
    if (!option || option == app_.get_config_ptr()) throw CLI::ConfigError(file + ": " + unknown_key(key));
    const std::string where = file + ": " + key;
    CLI::ConfigItem item;
    item.name = key;
    if (option->get_expected_max() == 0) {
      if (!value.is_boolean() || !value.as_boolean()->get())
        throw CLI::ConfigError(where + ": a flag, set with `" + key + " = true` or left out");
      return item;
    }
    const toml::array* list = value.as_array();
    for (std::size_t i = 0, n = list ? list->size() : 1; i < n; ++i) {
      const toml::node& element = list ? *list->get(i) : value;
      item.inputs.push_back(scalar_text(element));
      if (item.inputs.back().empty() && !element.is_string())
        throw CLI::ConfigError(where + ": expected a string, number or boolean, or an array of them");
    }
    return item;
  }

  std::string unknown_key(std::string key) const {
    std::string text = "unknown key " + printable(key) + " (keys are the long option names";
    for (char& c : key)
      if (c == '_') c = '-';
    if (app_.get_option_no_throw("--" + key)) text += ", here " + key;
    return text + ")";
  }

  const CLI::App& app_;
};

}  // namespace

std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv, const char* program) {
  app.set_version_flag("--version", std::string(program) + " " + fixel::version_string, "Print the version and exit");
  apply_conventions(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --help-all, --version
    std::fprintf(stderr, "%s: %s\n", program, usage_message(e).c_str());
    return usage_error_status;
  }
  return std::nullopt;
}

void add_threads_option(CLI::App& app, int& threads) {
  app.add_option("--threads", threads,
                 "Threads drawing each frame's bands, 1.." + std::to_string(max_band_threads) +
                     " (default 1); more than one needs several bands: a band height below the frame's height")
      ->check(CLI::Range(1, max_band_threads));
}

void add_toml_config(CLI::App& app, const std::string& option, const std::string& help) {
  app.set_config(option, "", help);
  app.config_formatter(std::make_shared<TomlConfig>(app));
}

}  // namespace fixel::platform
