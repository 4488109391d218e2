#pragma once
// The closed-loop experiment of one config (section VI): the robot of [robot], the controller of
// mpc::build_controller ([controller], [[cost]], [task]) and the plant of plant::build_plant
// ([plant] with its imperfections). Experiment::from_config builds and checks every piece
// (plugins, frames, sizes, keys, the rates) before anything runs; run() then steps the plant at its
// rate (2 kHz), re-plans at the controller's rate (500 Hz), logs one row per plant cycle and
// accumulates the metrics.
//
// The loop itself is run_closed_loop(): the plant's half (reset, measure, step, log, metrics) on a
// PlantSide, around a CommandChannel that turns each cycle's measurement into the torque to apply
// and says which task references that torque's plan tracks. The in-process channel
// (Experiment::run) calls the controller through ControllerCycle; `ffmpc plant` builds only the
// PlantSide and passes a channel that publishes the measurement over DDS and applies the command
// that `ffmpc controller` (ControllerCycle again, on a controller built alone) sends back with its
// references. One sequence of calls for both, so that a lockstep split run is the in-process run.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/experiment/metrics.hpp"
#include "ffmpc/experiment/run_log.hpp"
#include "ffmpc/mpc/build_controller.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "ffmpc/plant/build_plant.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::experiment {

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

// Where the commands came from (mpc::Controller's plan status), counted by each side on its own:
// the controller per command it makes (ControllerCycle), the plant per cycle from the status each
// command carries (ClosedLoop). In process and in lockstep a command is one plant cycle; the
// realtime controller makes one per plan.
struct PlanCounts {
  std::int64_t fallback = 0;                     // commands (cycles) from a fallback plan
  std::int64_t safe_hold = 0;                    // commands (cycles) in a safe hold
  mpc::PlanStatus last = mpc::PlanStatus::good;  // the status the run ended in
  std::optional<std::int64_t> first_bad_cycle;   // the first command that was not good
  // While `last` is not good: the cycle where the commands stopped being good, and where the
  // safe hold began.
  std::optional<std::int64_t> bad_since_cycle;
  std::optional<std::int64_t> safe_hold_since_cycle;
  void add(std::int64_t cycle, mpc::PlanStatus status);
};

struct RunSummary {
  Metrics metrics;
  SolverStatistics solver;
  bool completed = false;    // false: stopped before the configured duration
  bool interrupted = false;  // stopped by RunControl::stop (SIGINT in the CLI)
  double duration = 0.0;     // configured
  double t_end = 0.0;        // simulated time reached
  std::int64_t plant_cycles = 0;
  double wall_seconds = 0.0;
  double real_time_factor = 0.0;              // simulated time / wall time
  std::optional<plant::SafetyCounts> safety;  // the plant's safety layer, when it has one
  PlanCounts plans;  // the plant's count of the commands it applied, per cycle
  // The controller's own count, and its bad plans, when it runs in this process.
  std::optional<PlanCounts> controller_plans;
  int bad_plans = 0;
};

// Why the run failed for its plans, if it did: it ended commanding from a fallback plan or in a
// safe hold (`counts` of either side; the command exits 1 then), naming the cycle where it began.
[[nodiscard]] std::optional<std::string> plan_failure(const PlanCounts& counts);
// The printed lines: the counts when a command was not good, and the failure; "" otherwise.
[[nodiscard]] std::string plans_text(const RunSummary& summary);
// summary.json's "plans" (docs/run_files.md).
[[nodiscard]] Json plans_json(const RunSummary& summary);

// Why the run failed the plant's safety rules, if it did: safe-mode cycles after the first
// accepted command, or no command accepted at all (the command exits 1 then).
[[nodiscard]] std::optional<std::string> safety_failure(const RunSummary& summary);
// The printed lines: the counts when any event happened, and the failure; "" for a clean run.
[[nodiscard]] std::string safety_text(const RunSummary& summary);
// summary.json's "safety": enabled, ok and the SafetyCounts.
[[nodiscard]] Json safety_json(const RunSummary& summary);

// The controller's half of one plant cycle, in Experiment::run's order:
//   start(m0) once (the offline solve), then per cycle i: observe(m_i); plan(i / rate) when
//   i % plan_divider == 0; command(m_i) -> tau_i.
// Times each plan (wall clock), keeps the solver statistics and, with a RunLog, writes timing.csv
// (and plans.bin when the log has it).
// Used by the in-process loop and by `ffmpc controller` (lockstep: cycle() per received state;
// realtime: observe() every state, plan() once per control period, command()).
class ControllerCycle {
 public:
  ControllerCycle(mpc::Controller& controller, int plan_divider, double plant_rate_hz,
                  RunLog* log = nullptr);
  const solver::SolveReport& start(const mpc::Measurement& m);
  void cycle(std::int64_t i, const mpc::Measurement& m, Eigen::Ref<Eigen::VectorXd> tau);
  void observe(const mpc::Measurement& m) { controller_.observe(m); }
  const solver::SolveReport& plan(double t);
  void command(const mpc::Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
    controller_.command(m, tau);
  }
  [[nodiscard]] bool plans_at(std::int64_t i) const { return i % plan_divider_ == 0; }
  [[nodiscard]] int iterations() const { return iterations_; }  // of the newest plan
  [[nodiscard]] double kkt() const { return kkt_; }
  [[nodiscard]] SolverStatistics statistics() const;
  [[nodiscard]] const mpc::Controller& controller() const { return controller_; }
  // Counts the command of plant cycle i by the controller's plan status (cycle() does it; the
  // realtime controller calls it per published command).
  void count_command(std::int64_t i) { plans_.add(i, controller_.status()); }
  [[nodiscard]] const PlanCounts& plan_counts() const { return plans_; }

 private:
  mpc::Controller& controller_;
  int plan_divider_;
  double rate_;
  RunLog* log_;
  SolverStatistics st_;
  PlanCounts plans_;
  double sum_iterations_ = 0.0, sum_kkt_ = 0.0, sum_ms_ = 0.0;
  int iterations_ = 0;
  double kkt_ = 0.0;
};

// Node 0's task references of a plan (world axes), for the log and the metrics.
struct TaskReferences {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, the contact frame's origin
  double normal_force = 0.0;                           // N
};
[[nodiscard]] inline TaskReferences references_of(const mpc::Controller& c) {
  return TaskReferences{c.translation_reference(), c.force_reference()};
}

// What the plant's half of the loop talks to: the controller, here or in another process.
class CommandChannel {
 public:
  virtual ~CommandChannel() = default;
  // Before the first cycle, with the plant's first measurement.
  [[nodiscard]] virtual Status start(const plant::Measurement& m0) = 0;
  // Cycle i (time t): hands over the measurement and writes the torque to apply (size nv).
  [[nodiscard]] virtual Status exchange(std::int64_t i, double t, const plant::Measurement& m,
                                        Eigen::Ref<Eigen::VectorXd> tau) = 0;
  // After cycle i was stepped and logged; false ends the run (e.g. the peer was lost). A
  // realtime channel paces the loop here.
  [[nodiscard]] virtual Result<bool> after_step(std::int64_t /*i*/) { return true; }
  // The task references of the plan in use (node 0), for the log and the metrics.
  [[nodiscard]] virtual TaskReferences references() const = 0;
  // The solver figures of the plan in use, for the log (0 when they are not known here).
  [[nodiscard]] virtual int iterations() const { return 0; }
  [[nodiscard]] virtual double kkt() const { return 0.0; }
  // The status of the plan in use: in a safe hold the plant applies its safe torque, whatever
  // the torque exchange wrote.
  [[nodiscard]] virtual mpc::PlanStatus plan_status() const { return mpc::PlanStatus::good; }
  // The torque exchange wrote is the plant's safe torque for want of a command in force (a
  // remote plant's watchdog in safe mode, or no command yet): the plant applies it as its safe
  // torque, not as a command through its safety layer and low level.
  [[nodiscard]] virtual bool safe_torque() const { return false; }
};

// The controller in this process.
class InProcessChannel final : public CommandChannel {
 public:
  InProcessChannel(mpc::Controller& controller, int plan_divider, double plant_rate_hz, RunLog* log)
      : cycle_(controller, plan_divider, plant_rate_hz, log) {}
  [[nodiscard]] Status start(const plant::Measurement& m0) override;
  [[nodiscard]] Status exchange(std::int64_t i, double t, const plant::Measurement& m,
                                Eigen::Ref<Eigen::VectorXd> tau) override;
  [[nodiscard]] TaskReferences references() const override {
    return references_of(cycle_.controller());
  }
  [[nodiscard]] int iterations() const override { return cycle_.iterations(); }
  [[nodiscard]] double kkt() const override { return cycle_.kkt(); }
  [[nodiscard]] mpc::PlanStatus plan_status() const override {
    return cycle_.controller().status();
  }
  [[nodiscard]] const ControllerCycle& cycle() const { return cycle_; }

 private:
  ControllerCycle cycle_;
};

// The measurement as the controller sees it (no copies).
[[nodiscard]] inline mpc::Measurement to_mpc(const plant::Measurement& m) {
  return mpc::Measurement{m.q, m.v, m.tau, m.contact_force};
}

// The plant's half of an experiment: all that the plant process builds (docs/architecture.md,
// "Assembly"). The controller's rate and formulation are read from [controller] as data (its
// control period for the realtime deadlines, the name for summary.json).
struct PlantSide {
  multibody::RobotSetup robot;
  plant::PlantRun plant;
  mpc::ControllerOutline controller;
  int plan_divider = 4;     // plant cycles per plan
  MetricsSettings metrics;  // [metrics]
};

// Finiteness of what crosses the loop in process, as the DDS validators check it on the wire:
// a runtime error naming the cycle and the field.
[[nodiscard]] Status check_finite(const plant::Measurement& measurement, std::int64_t cycle);
[[nodiscard]] Status check_finite_command(Eigen::Ref<const Eigen::VectorXd> tau, std::int64_t cycle,
                                          double t);

// The robot, plant::build_plant, mpc::read_controller_outline and the rates' check (plan_divider).
// [log] plans is refused: the plant process has no plans to log. `texts`: see
// multibody::read_robot.
[[nodiscard]] Result<PlantSide> build_plant_side(const ConfigView& root,
                                                 const plugin::Registry& registry,
                                                 const multibody::FileTexts* texts = nullptr);

// [log] of a config whose runs write no plans.bin: `plans = true` is an error at the key, `why`
// (what follows the key's name in the message) saying why and what to do instead.
[[nodiscard]] Status refuse_plans_log(const ConfigView& root, std::string_view why);
// Why both processes of a split run refuse it.
inline constexpr std::string_view kSplitRunPlans =
    "is not for a split run: the controller process has no result folder; run the config with "
    "`ffmpc run` to get plans.bin";

// Plant cycles per plan: the controller's rate must divide the plant's (an error at
// `controller`'s rate_hz otherwise).
[[nodiscard]] Result<int> plan_divider(double plant_rate_hz, double controller_rate_hz,
                                       const ConfigView& controller);

// The plant's half: resets the plant to the robot's q0, v0 with the run's seed, calls
// channel.start, then per cycle exchange -> step -> log row -> metrics -> after_step, until the
// configured duration, control.stop, or after_step says stop. Flushes the log. The summary's
// solver statistics are left empty (the caller knows them, if anyone here does).
[[nodiscard]] Result<RunSummary> run_closed_loop(PlantSide& plant, CommandChannel& channel,
                                                 RunLog& log, const RunControl& control = {});

// run_closed_loop one cycle at a time, for a loop driven from elsewhere (`ffmpc plant` in
// lockstep steps inside the DDS command reader's listener, transport::PlantNode::serve):
//   start(); while (running()) { tau = the torque for (cycle(), time(), measurement());
//                                step(tau); }  finish();
// is run_closed_loop with the channel's exchange in place of "tau = ...". step() calls the
// channel's after_step; references(), iterations() and kkt() come from the channel as there.
class ClosedLoop {
 public:
  ClosedLoop(PlantSide& plant, CommandChannel& channel, RunLog& log,
             const RunControl& control = {});
  // Resets the plant and calls channel.start.
  [[nodiscard]] Status start();
  // Whether another cycle is due: not at the configured duration, not stopped by control.stop
  // (which marks the summary interrupted) or by after_step.
  [[nodiscard]] bool running();
  [[nodiscard]] std::int64_t cycle() const { return i_; }
  [[nodiscard]] double time() const;
  [[nodiscard]] const plant::Measurement& measurement() const;
  // Steps cycle() with `tau` (or, when the channel's plan is in a safe hold or its torque is the
  // safe torque, the plant's safe torque), logs its row and metrics sample, calls after_step. An
  // error flushes the log first (what ran stays readable); a failed log write is an error naming
  // the file.
  [[nodiscard]] Status step(Eigen::Ref<const Eigen::VectorXd> tau);
  // Flushes the log after an error of the caller's (a failed exchange).
  void abandon() { (void)log_.flush(); }
  // Flushes and fsyncs the log and sums up the run.
  [[nodiscard]] Result<RunSummary> finish();

 private:
  PlantSide& p_;
  CommandChannel& channel_;
  RunLog& log_;
  RunControl control_;
  std::chrono::steady_clock::time_point wall_start_;
  std::int64_t cycles_ = 0;
  std::int64_t i_ = 0;
  std::int64_t progress_every_ = 1;
  bool stopped_ = false;
  bool interrupted_ = false;
  MetricsAccumulator metrics_;
  PlanCounts plans_;
  MetricsSample sample_;
  LogRow row_;
};

// The in-process experiment: a PlantSide and the controller of mpc::build_controller.
class Experiment {
 public:
  // The robot, mpc::build_controller, plant::build_plant, the check that the controller's rate
  // divides the plant's, and [log] (what the caller's RunLog should hold: log_settings()).
  // `texts`: see multibody::read_robot.
  [[nodiscard]] static Result<std::unique_ptr<Experiment>> from_config(
      const ConfigView& root, const plugin::Registry& registry,
      const multibody::FileTexts* texts = nullptr);

  // Runs to the configured duration or until control.stop; writes the log rows and timing.
  [[nodiscard]] Result<RunSummary> run(RunLog& log, const RunControl& control = {});

  [[nodiscard]] const multibody::RobotSetup& robot() const { return plant_.robot; }
  [[nodiscard]] const mpc::Controller& controller() const { return *controller_; }
  [[nodiscard]] mpc::Controller& mutable_controller() { return *controller_; }
  [[nodiscard]] const PlantSide& plant_side() const { return plant_; }
  [[nodiscard]] PlantSide& plant_side() { return plant_; }
  [[nodiscard]] double duration() const { return plant_.plant.duration; }
  [[nodiscard]] std::uint64_t seed() const { return plant_.plant.seed; }
  [[nodiscard]] const std::string& formulation_name() const {
    return plant_.controller.formulation;
  }
  [[nodiscard]] int nq() const { return plant_.plant.plant->nq(); }
  [[nodiscard]] int nv() const { return plant_.plant.plant->nv(); }
  [[nodiscard]] plant::ImperfectPlant& plant() { return *plant_.plant.plant; }
  [[nodiscard]] int plan_divider() const { return plant_.plan_divider; }
  [[nodiscard]] const LogSettings& log_settings() const { return log_; }

  Experiment(PlantSide plant, std::unique_ptr<mpc::Controller> controller, LogSettings log = {});

 private:
  PlantSide plant_;
  std::unique_ptr<mpc::Controller> controller_;
  LogSettings log_;
};

// summary.json: the metrics under the names, the solver statistics and the run's extent.
[[nodiscard]] Json summary_json(const RunSummary& summary, const PlantSide& plant);

}  // namespace ffmpc::experiment
