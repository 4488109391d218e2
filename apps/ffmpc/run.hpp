#pragma once
// What `ffmpc run` does once its session is open, for the command and for the Python package's
// ffmpc.run (framework/python): one experiment run into its result folder.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/experiment/run_log.hpp"

namespace ffmpc::app {

struct RunOutcome {
  std::unique_ptr<experiment::Experiment> experiment;
  std::filesystem::path folder;  // log.csv, timing.csv, summary.json, config.toml
  std::optional<experiment::RunLog> log;
  experiment::RunSummary summary;
  std::filesystem::path summary_path;
};

// Builds the experiment of `session`, creates the result folder (output_directory(out, config))
// with the config as run, runs it under `control` (an interrupted run keeps what ran) and writes
// summary.json.
[[nodiscard]] Result<RunOutcome> run_experiment(const Session& session,
                                                const std::filesystem::path& config,
                                                const std::string& out,
                                                const experiment::RunControl& control);

}  // namespace ffmpc::app
