#include "cli_model.hpp"

#include <ranges>

namespace ffmpc::app {

std::vector<const CLI::App*> visible_subcommands(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App* cmd) { return !cmd->get_group().empty(); });
}

std::vector<const CLI::Option*> named_options(const CLI::App& cmd) {
  return cmd.get_options([](const CLI::Option* opt) { return opt->nonpositional(); });
}

std::vector<const CLI::Option*> positionals(const CLI::App& cmd) {
  return cmd.get_options([](const CLI::Option* opt) { return !opt->nonpositional(); });
}

std::vector<std::string> option_names(const CLI::Option& opt) {
  std::vector<std::string> names;
  for (const std::string& name : opt.get_snames()) names.push_back("-" + name);
  for (const std::string& name : opt.get_lnames()) names.push_back("--" + name);
  return names;
}

bool takes_value(const CLI::Option& opt) {
  return opt.get_items_expected_max() > 0;
}

ValueCompletion value_completion(const CLI::Option& opt) {
  // The type name holds the checks' descriptions: "TEXT:{auto,bar,lines,none}", "TEXT:CONFIG",
  // "INT:NONNEGATIVE", "KEY=VALUE", "DIR".
  const std::string type = opt.get_type_name();
  const std::size_t open = type.find('{');
  const std::size_t close = type.find('}', open);
  if (open != std::string::npos && close != std::string::npos) {
    ValueCompletion out{ValueKind::choices, {}};
    for (const auto word : std::views::split(type.substr(open + 1, close - open - 1), ',')) {
      out.choices.emplace_back(word.begin(), word.end());
    }
    return out;
  }
  if (type.find("CONFIG") != std::string::npos) return {ValueKind::config, {}};
  if (type.find("DIR") != std::string::npos || opt.get_name() == "DIR") {
    return {ValueKind::directory, {}};
  }
  if (type.starts_with("TEXT") || type.find("FILE") != std::string::npos) {
    return {ValueKind::file, {}};
  }
  return {};
}

}  // namespace ffmpc::app
