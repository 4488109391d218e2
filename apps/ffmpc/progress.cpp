#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ffmpc::app {

void add_progress_option(CLI::App& cmd, std::string& mode) {
  mode = "auto";
  cmd.add_option("--progress", mode,
                 "Progress on stderr: auto (a bar on a terminal, else lines), bar, lines (every "
                 "10 % or 10 s), none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}))
      ->default_str("auto");
}

namespace {

ProgressMode parse_mode(std::string_view mode) {
  if (mode == "bar") return ProgressMode::bar;
  if (mode == "lines") return ProgressMode::lines;
  if (mode == "none") return ProgressMode::none;
  return isatty(STDERR_FILENO) == 1 ? ProgressMode::bar : ProgressMode::lines;
}

void write_stderr(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

}  // namespace

Progress::Progress(std::string_view mode, std::string what)
    : mode_(parse_mode(mode)), what_(std::move(what)) {}

Progress::~Progress() {
  finish();
}

void Progress::update(double fraction, std::string_view detail) {
  const double f = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  if (mode_ == ProgressMode::bar) {
    constexpr int width = 40;
    const int filled = static_cast<int>(f * width);
    if (filled == last_filled_ && Clock::now() - last_line_ < std::chrono::seconds(1)) return;
    last_filled_ = filled;
    last_line_ = Clock::now();
    drawn_ = true;
    write_stderr(fmt::format("\r[{}{}] {} ", std::string(filled, '#'),
                             std::string(width - filled, ' '), detail));
  } else if (mode_ == ProgressMode::lines) {
    const int decile = static_cast<int>(std::floor(f * 10.0 + 1e-9));
    const Clock::time_point now = Clock::now();
    if (decile <= last_decile_ && now - last_line_ < std::chrono::seconds(10)) return;
    last_decile_ = std::max(last_decile_, decile);
    last_line_ = now;
    write_stderr(fmt::format("{}: {:3.0f} % ({})\n", what_, 100.0 * f, detail));
  }
}

void Progress::finish() {
  if (drawn_) write_stderr("\n");
  drawn_ = false;
}

}  // namespace ffmpc::app
