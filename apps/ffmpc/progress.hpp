#pragma once
// `--progress auto|bar|lines|none` of the commands that run something (run, study, plant,
// controller): a bar redrawn in place on a terminal, else a line on stderr every 10 % of the work
// or every 10 s, whichever comes first, so that a log file or a scheduler's output shows how far a
// run got without growing with its length.
#include <CLI/CLI.hpp>

#include <chrono>
#include <string>
#include <string_view>

namespace ffmpc::app {

enum class ProgressMode { bar, lines, none };

// Adds `--progress` to `cmd`, storing the value in `mode` (default "auto"); any other value is
// refused by the parser, naming the option.
void add_progress_option(CLI::App& cmd, std::string& mode);

class Progress {
 public:
  // `mode` as given to --progress; "auto" is a bar when stderr is a terminal, lines otherwise.
  // `what` starts each line: "run", "study".
  Progress(std::string_view mode, std::string what);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();

  // `fraction` of the work done (0..1), `detail` describes it ("0.30 / 1.00 s").
  void update(double fraction, std::string_view detail);
  // Ends the bar's line; called by the destructor.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  ProgressMode mode_;
  std::string what_;
  int last_decile_ = 0;   // lines: the last 10 % step printed
  int last_filled_ = -1;  // bar: the width drawn last
  Clock::time_point last_line_ = Clock::now();
  bool drawn_ = false;
};

}  // namespace ffmpc::app
