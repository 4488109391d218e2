// `ffmpc manual`: the ffmpc(1) man page in roff, written from the subcommands' own CLI11
// definitions (every subcommand with its arguments and options) and the paragraphs below on what
// the command line does not say (environment, files). The build installs it to share/man/man1.
#include <fmt/format.h>

#include <cctype>
#include <cstdio>
#include <memory>
#include <ranges>
#include <string>
#include <string_view>

#include "cli_model.hpp"
#include "commands.hpp"

namespace ffmpc::app {
namespace {

// Text as roff prints it: backslashes escaped, and no line starting with a control character.
std::string roff(std::string_view text) {
  std::string out;
  bool line_start = true;
  for (const char c : text) {
    if (line_start && (c == '.' || c == '\'')) out += "\\&";
    if (c == '\\') {
      out += "\\e";
    } else if (c == '-') {
      out += "\\-";
    } else {
      out += c;
    }
    line_start = c == '\n';
  }
  return out;
}

std::string bold(std::string_view text) {
  return fmt::format("\\fB{}\\fR", roff(text));
}
std::string italic(std::string_view text) {
  return fmt::format("\\fI{}\\fR", roff(text));
}

// "ffmpc run [OPTIONS] CONFIG": a subcommand's synopsis line.
std::string synopsis(const CLI::App& cmd) {
  std::string out = bold("ffmpc " + cmd.get_name()) + " [" + italic("OPTIONS") + "]";
  for (const CLI::Option* arg : positionals(cmd)) {
    const std::string name = italic(arg->get_name());
    out += " " + (arg->get_required() ? name : "[" + name + "]");
  }
  return out;
}

// One `.TP` entry per argument and option: its names and value type, then its description.
std::string option_entries(const CLI::App& cmd) {
  std::string out;
  for (const CLI::Option* arg : positionals(cmd)) {
    out += fmt::format(".TP\n{}\n{}\n", italic(arg->get_name()), roff(arg->get_description()));
  }
  for (const CLI::Option* opt : named_options(cmd)) {
    std::vector<std::string> names;
    for (const std::string& name : option_names(*opt)) names.push_back(bold(name));
    std::string head = fmt::format("{}", fmt::join(names, ", "));
    if (takes_value(*opt)) head += " " + italic(opt->get_type_name());
    out += fmt::format(".TP\n{}\n{}\n", head, roff(opt->get_description()));
  }
  return out;
}

// clang-format off
constexpr std::string_view environment_and_files = R"(.SH ENVIRONMENT
.TP
.B FFMPC_PLUGIN_PATH
Colon-separated folders searched for plugins after the install's.
.TP
.B FFMPC_LOG
.BR debug ", " info ", " warning " or " error :
the messages printed (as \fB\-v\fR and \fB\-q\fR).
.TP
.B FFMPC_PYTHON
The Python interpreter of \fBffmpc plot\fR (default /usr/bin/python3).
.TP
.B FFMPC_PLOT_SCRIPT
The plot script \fBffmpc plot\fR runs instead of the shipped one.
.TP
.B CYCLONEDDS_URI
The Cyclone DDS configuration of \fBffmpc plant\fR and \fBffmpc controller\fR
(e.g. file://PREFIX/share/ffmpc/configs/cyclonedds/loopback.xml).
.SH FILES
.TP
.I PREFIX/share/ffmpc/configs/
The shipped configs: a CONFIG argument may name one (\fBffmpc run polishing_force_feedback\fR).
.TP
.I PREFIX/share/ffmpc/robots/, PREFIX/share/ffmpc/scripts/
The robot descriptions the configs use and the plot scripts.
.TP
.I PREFIX/lib/ffmpc/plugins/
The installed plugins (ffmpc_plugin_NAME.so).
.TP
.I PREFIX/share/doc/ffmpc/examples/
Out-of-tree plugins to start from, built against the installed CMake package (find_package(ffmpc)).
)";
// clang-format on

std::string manual(const CLI::App& app) {
  std::string description = app.get_description();
  if (description.starts_with("ffmpc: ")) description.erase(0, 7);
  std::string out = fmt::format(
      ".TH FFMPC 1 \"\" \"ffmpc {}\" \"User Commands\"\n.SH NAME\nffmpc \\- {}\n.SH SYNOPSIS\n",
      FFMPC_VERSION, roff(description));
  out += fmt::format("{} [{}] {} ...\n", bold("ffmpc"), italic("OPTIONS"), italic("COMMAND"));
  for (const CLI::App* cmd : visible_subcommands(app)) out += ".br\n" + synopsis(*cmd) + "\n";
  std::string sentence = description;
  if (!sentence.empty()) sentence[0] = static_cast<char>(std::toupper(sentence[0]));
  out += ".SH DESCRIPTION\n" + roff(sentence) + ".\n";
  const std::string footer = app.get_footer();
  for (const auto line : std::views::split(std::string_view(footer), '\n')) {
    out += ".PP\n" + roff(std::string_view(line.begin(), line.end())) + "\n";
  }
  out += ".SH OPTIONS\n" + option_entries(app) + ".SH COMMANDS\n";
  for (const CLI::App* cmd : visible_subcommands(app)) {
    out += fmt::format(".SS \"ffmpc {}\"\n{}\n.PP\n{}\n{}", cmd->get_name(), synopsis(*cmd),
                       roff(cmd->get_description()), option_entries(*cmd));
  }
  return out + std::string(environment_and_files);
}

void add_manual_command(CLI::App& app, Context& ctx) {
  CLI::App* cmd = app.add_subcommand(
      "manual", "Print the ffmpc(1) man page as roff (installed as share/man/man1/ffmpc.1.gz)");
  cmd->callback([&app, &ctx] {
    std::fputs(manual(app).c_str(), stdout);
    ctx.exit_code = 0;
  });
}

const CommandRegistration registration{91, add_manual_command};

}  // namespace
}  // namespace ffmpc::app
