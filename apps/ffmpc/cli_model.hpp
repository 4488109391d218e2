#pragma once
// What the `ffmpc` command line is made of, read from its CLI11 definitions: what the man page
// (`ffmpc manual`) and the bash completion (`ffmpc completion`) are written from, so that neither
// can miss a subcommand or an option.

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ffmpc::app {

// The subcommands `ffmpc --help` lists, in its order.
[[nodiscard]] std::vector<const CLI::App*> visible_subcommands(const CLI::App& app);
// The options of `cmd` that have a name (-h, --out, ...), in `--help` order.
[[nodiscard]] std::vector<const CLI::Option*> named_options(const CLI::App& cmd);
// Its positional arguments (CONFIG, DIR), in order.
[[nodiscard]] std::vector<const CLI::Option*> positionals(const CLI::App& cmd);
// "-h", "--help": every name of an option, short ones first.
[[nodiscard]] std::vector<std::string> option_names(const CLI::Option& opt);
// False for a flag.
[[nodiscard]] bool takes_value(const CLI::Option& opt);

// What the value of an option (or a positional argument) is, for completing it.
enum class ValueKind {
  none,       // free text or a number
  choices,    // one of `choices` (a CLI::IsMember check)
  config,     // a shipped config's name or a file (add_config_argument)
  directory,  // type or name DIR
  file,
};
struct ValueCompletion {
  ValueKind kind = ValueKind::none;
  std::vector<std::string> choices;
};
[[nodiscard]] ValueCompletion value_completion(const CLI::Option& opt);

}  // namespace ffmpc::app
