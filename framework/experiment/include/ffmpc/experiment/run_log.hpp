#pragma once
// The files of one closed-loop run:
//   log.csv     one row per plant cycle, world axes; numbers in the shortest form that reads
//               back to the same double (std::to_chars), so that two runs with one seed are
//               byte-identical;
//   timing.csv  one row per plan with the wall-clock solve time (kept apart from log.csv, which
//               must not depend on the machine's speed);
//   plans.bin   with [log] plans = true, every solve's prediction (plans_file.hpp);
//   summary.json the metrics and solver statistics (closed_loop.hpp, summary_json).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/experiment/plans_file.hpp"
#include "ffmpc/experiment/stream_file.hpp"
#include "ffmpc/mpc/controller.hpp"

namespace ffmpc::experiment {

// One plant cycle as logged (the runner keeps one and refills it).
struct LogRow {
  double t = 0.0;
  Eigen::VectorXd q, v, tau_des, tau_meas, tau_requested;
  double lambda_true_z = 0.0;
  double lambda_meas_z = 0.0;
  double lambda_ref_z = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();
  // The external pushes of the cycle ([[plant.disturbance]]), summed, world axes.
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_torque = Eigen::Vector3d::Zero();
  int sqp_iterations = 0;  // of the plan in use
  double kkt = 0.0;        // of the plan in use
};

// `t,q_0..q_{n-1},v_*,tau_des_*,tau_meas_*,tau_requested_*,lambda_true_z,lambda_meas_z,
// lambda_ref_z,p_x,p_y,p_z,pref_x,pref_y,pref_z,push_force_x..z,push_torque_x..z,sqp_iterations,
// kkt` (docs/run_files.md)
[[nodiscard]] std::string log_header(int nq, int nv, int nu);

// Appends `value` in its shortest round-trip form, %g style ("0.0005", "1e-12", "-3").
void append_number(std::string& out, double value);

// [log]: what a run writes besides log.csv, timing.csv and summary.json.
struct LogSettings {
  bool plans = false;  // plans.bin
  static void declare(Declaration<LogSettings>& d);
};
// [log] of a config, every key optional.
[[nodiscard]] Result<LogSettings> read_log_settings(const ConfigView& root);

// log.csv, timing.csv and, when asked for, plans.bin.
class RunLog {
 public:
  [[nodiscard]] static Result<RunLog> create(const std::filesystem::path& directory, int nq, int nv,
                                             int nu);
  // A log that keeps nothing: no file, no row formatted (a study run whose log would be deleted;
  // formatting its rows cost about 6 % of the run, docs/performance.md).
  [[nodiscard]] static RunLog discarding() { return RunLog(std::nullopt, std::nullopt); }
  void write(const LogRow& row);
  // Wall-clock time of one plan (timing.csv): plan time t, solve time, iterations, KKT.
  void write_timing(double t, double solve_seconds, int iterations, double kkt);
  // Adds plans.bin beside log.csv, for the plans of `controller` (which must outlive the log).
  [[nodiscard]] Status log_plans(const mpc::Controller& controller);
  // When plans are logged, the record of the controller's plan in force after a solve
  // (Controller::commanded_plan(), with the contact modes of its problem).
  void write_plan(const mpc::Controller& controller) {
    if (plans_) plans_->write(controller.commanded_plan(), controller.problem());
  }
  [[nodiscard]] Status flush();
  // The first write error of any file (the run stops on it).
  [[nodiscard]] Status status() const;
  // flush and fsync every file (the end of a run).
  [[nodiscard]] Status sync();
  // The files' paths (empty for a discarding log).
  [[nodiscard]] std::filesystem::path log_path() const { return log_ ? log_->path() : ""; }
  [[nodiscard]] std::filesystem::path timing_path() const { return timing_ ? timing_->path() : ""; }
  // Empty unless plans are logged.
  [[nodiscard]] std::filesystem::path plans_path() const {
    return plans_ ? plans_->file().path() : "";
  }

 private:
  RunLog(std::optional<StreamFile> log, std::optional<StreamFile> timing)
      : log_(std::move(log)), timing_(std::move(timing)) {}
  std::optional<StreamFile> log_;
  std::optional<StreamFile> timing_;
  std::optional<PlansFile> plans_;
};

}  // namespace ffmpc::experiment
