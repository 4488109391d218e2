#pragma once
// What `ffmpc study` does, for the command and for the Python package's ffmpc.study
// (framework/python).
#include <string>
#include <vector>

namespace ffmpc::app {

struct StudyOptions {
  std::string config;  // a file (resolve_config: a shipped name is resolved before)
  std::vector<std::string> overrides;
  std::string out;
  int threads = 0;
  bool keep_logs = false;
  std::string plan;                // --plan DIR
  std::vector<std::string> shard;  // --shard I/N DIR
  std::vector<std::string> run;    // --run NAME DIR
  std::string merge;               // --merge DIR
  std::string resume;              // --resume DIR
  std::string progress;            // --progress
};

// Plans, runs and merges as the options say, printing as the command does; returns its exit code
// (0, 1 a run or the merge failed, 2 bad input). SIGINT ends it early (no new run starts).
[[nodiscard]] int run_study_command(const StudyOptions& options);

}  // namespace ffmpc::app
