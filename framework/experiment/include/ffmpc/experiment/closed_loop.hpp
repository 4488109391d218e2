#pragma once
// The closed-loop experiment of one config (section VI): the robot of [robot], the formulation,
// cost terms and task of [controller], [[cost]], [task], and the plant of [plant] with its
// imperfections. Experiment::from_config builds and checks every piece (plugins, frames, sizes,
// keys) before anything runs; run() then steps the plant at its rate (2 kHz), re-plans at the
// controller's rate (500 Hz), logs one row per plant cycle and accumulates the metrics.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/experiment/metrics.hpp"
#include "ffmpc/experiment/run_log.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::experiment {

// [robot]: urdf, contact_frame, lock = { joint = value }, q0, v0.
struct RobotSetup {
  std::shared_ptr<const multibody::Model> model;
  multibody::FrameId contact_frame{};
  Eigen::VectorXd q0, v0;
};
[[nodiscard]] Result<RobotSetup> read_robot(const ConfigView& robot);

struct RunControl {
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT) to end the run early
  std::function<void(double t, double duration)> progress;  // called about 100 times
};

struct SolverStatistics {
  int plans = 0;
  int converged = 0;
  double mean_iterations = 0.0;
  int max_iterations = 0;
  double mean_kkt = 0.0;
  double max_kkt = 0.0;
  double mean_solve_ms = 0.0;  // wall clock
  double max_solve_ms = 0.0;
  int offline_iterations = 0;
  double offline_kkt = 0.0;
};

struct RunSummary {
  Metrics metrics;
  SolverStatistics solver;
  bool completed = false;  // false: stopped before the configured duration
  double duration = 0.0;   // configured
  double t_end = 0.0;      // simulated time reached
  std::int64_t plant_cycles = 0;
  double wall_seconds = 0.0;
  double real_time_factor = 0.0;  // simulated time / wall time
};

class Experiment {
 public:
  [[nodiscard]] static Result<std::unique_ptr<Experiment>> from_config(
      const ConfigView& root, const plugin::Registry& registry);

  // Runs to the configured duration or until control.stop; writes the log rows and timing.
  [[nodiscard]] Result<RunSummary> run(RunLog& log, const RunControl& control = {});

  [[nodiscard]] const RobotSetup& robot() const { return robot_; }
  [[nodiscard]] const mpc::Controller& controller() const { return *controller_; }
  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }
  [[nodiscard]] const std::string& formulation_name() const { return formulation_name_; }
  [[nodiscard]] int nq() const { return plant_->nq(); }
  [[nodiscard]] int nv() const { return plant_->nv(); }

  struct Parts;
  explicit Experiment(Parts parts);

 private:
  RobotSetup robot_;
  std::unique_ptr<mpc::Controller> controller_;
  std::unique_ptr<plant::ImperfectPlant> plant_;
  double duration_ = 10.0;
  std::uint64_t seed_ = 0;
  int plan_divider_ = 4;  // plant cycles per plan
  std::string formulation_name_;
};

struct Experiment::Parts {
  RobotSetup robot;
  std::unique_ptr<mpc::Controller> controller;
  std::unique_ptr<plant::ImperfectPlant> plant;
  double duration = 10.0;
  std::uint64_t seed = 0;
  int plan_divider = 4;
  std::string formulation_name;
};

// summary.json: the metrics under the names, the solver statistics and the run's extent.
[[nodiscard]] JsonObject summary_json(const RunSummary& summary, const Experiment& experiment);

}  // namespace ffmpc::experiment
