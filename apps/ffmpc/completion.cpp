// `ffmpc completion`: the bash completion script, written from the subcommands' own CLI11
// definitions (so it offers exactly what ffmpc parses), and the names of the shipped configs the
// script completes a CONFIG argument with.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_model.hpp"
#include "commands.hpp"

namespace ffmpc::app {
namespace {

struct CompletionOptions {
  bool shipped_configs = false;
};

std::string join(const std::vector<std::string>& words) {
  return fmt::format("{}", fmt::join(words, " "));
}

std::string option_words(const CLI::App& cmd) {
  std::vector<std::string> words;
  for (const CLI::Option* opt : named_options(cmd)) {
    for (const std::string& name : option_names(*opt)) words.push_back(name);
  }
  return join(words);
}

// A `kind=...` assignment of the script for what a value completes to.
std::string kind_assignment(const ValueCompletion& value) {
  switch (value.kind) {
    case ValueKind::choices: return fmt::format("kind=choices values=\"{}\"", join(value.choices));
    case ValueKind::config: return "kind=config";
    case ValueKind::directory: return "kind=directory";
    case ValueKind::file: return "kind=file";
    case ValueKind::none: break;
  }
  return "kind=none";
}

// One `case` branch: the subcommand's options, then what the word after each value-taking option
// completes to, else what its positional argument does.
std::string command_branch(const CLI::App& cmd) {
  const auto arguments = positionals(cmd);
  const ValueCompletion positional =
      arguments.empty() ? ValueCompletion{} : value_completion(*arguments.front());
  std::string out = fmt::format("    {})\n      options=\"{}\"\n      {}\n", cmd.get_name(),
                                option_words(cmd), kind_assignment(positional));
  std::string values;
  for (const CLI::Option* opt : named_options(cmd)) {
    if (!takes_value(*opt)) continue;
    values += fmt::format("        {}) value=1 {} ;;\n", fmt::join(option_names(*opt), " | "),
                          kind_assignment(value_completion(*opt)));
  }
  if (!values.empty()) out += fmt::format("      case $prev in\n{}      esac\n", values);
  return out + "      ;;\n";
}

std::string bash_script(const CLI::App& app) {
  std::vector<std::string> names;
  std::string branches;
  for (const CLI::App* cmd : visible_subcommands(app)) {
    names.push_back(cmd->get_name());
    branches += command_branch(*cmd);
  }
  // clang-format off
  return fmt::format(R"bash(# bash completion for ffmpc: subcommands, their options, and CONFIG as a shipped config name
# or a *.toml file. Written by `ffmpc completion` from ffmpc's own command-line definitions.
_ffmpc() {{
  local cur=${{COMP_WORDS[COMP_CWORD]}} prev="" command="" i
  [ "$COMP_CWORD" -gt 0 ] && prev=${{COMP_WORDS[COMP_CWORD-1]}}
  for ((i = 1; i < COMP_CWORD; i++)); do
    if [[ ${{COMP_WORDS[i]}} != -* ]]; then command=${{COMP_WORDS[i]}}; break; fi
  done
  local options="" kind=none values="" value=0
  case $command in
    "")
      options="{}"
      kind=choices values="{}"
      ;;
{}  esac
  COMPREPLY=()
  if [ "$value" = 0 ] && [[ $cur == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$options" -- "$cur")
    return 0
  fi
  case $kind in
    choices) mapfile -t COMPREPLY < <(compgen -W "$values" -- "$cur") ;;
    config)
      compopt -o filenames 2>/dev/null
      mapfile -t COMPREPLY < <(compgen -d -W "$("${{COMP_WORDS[0]}}" completion --shipped-configs 2>/dev/null)" -- "$cur")
      mapfile -t -O "${{#COMPREPLY[@]}}" COMPREPLY < <(compgen -f -X '!*.toml' -- "$cur")
      ;;
    directory) compopt -o filenames 2>/dev/null; mapfile -t COMPREPLY < <(compgen -d -- "$cur") ;;
    file) compopt -o filenames 2>/dev/null; mapfile -t COMPREPLY < <(compgen -f -- "$cur") ;;
  esac
  return 0
}}
complete -F _ffmpc ffmpc
)bash",
                     option_words(app), join(names), branches);
  // clang-format on
}

int run_completion(const CLI::App& app, const CompletionOptions& options) {
  if (!options.shipped_configs) {
    std::fputs(bash_script(app).c_str(), stdout);
    return 0;
  }
  for (const std::string& name : shipped_config_names()) std::puts(name.c_str());
  return 0;
}

void add_completion_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<CompletionOptions>();
  CLI::App* cmd = app.add_subcommand(
      "completion",
      "Print the bash completion script (installed as share/bash-completion/completions/ffmpc)");
  cmd->add_flag("--shipped-configs", options->shipped_configs,
                "Print the names of the shipped configs instead, one a line");
  cmd->callback([&app, &ctx, options] { ctx.exit_code = run_completion(app, *options); });
}

const CommandRegistration registration{90, add_completion_command};

}  // namespace
}  // namespace ffmpc::app
