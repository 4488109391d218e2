#pragma once
// The closed loop of `ffmpc run` split over two processes (`ffmpc plant`, `ffmpc controller`)
// that talk over Cyclone DDS (framework/transport). Each builds only its own half from the same
// config (docs/architecture.md, "Assembly"): the plant side an experiment::PlantSide, on which it
// runs experiment::run_closed_loop with a PlantChannel (DDS in place of the in-process
// controller); the controller side a controller (mpc::build_controller), which it drives through
// experiment::ControllerCycle from the states it receives, taking the plant's rate and the run's
// length from them (docs/protocol.md):
//   controller: start(m0) once, then per plant cycle i: observe(m_i); plan(i / rate) when
//               i % plan_divider == 0; command(m_i) -> tau_i;
//   plant:      step(tau_i), one log row and one metrics sample per cycle.
// In lockstep every state is delivered (reliable, keep-all) and answered before the plant steps,
// so the split run is the in-process run. In realtime the plant steps on its own clock and the
// controller plans from the states that arrived (their mean, or the newest, as configured) and
// sends the plan's command; with controller.command = "riccati" the command carries the Riccati
// gain K0 and x0*, and the plant applies tau* + K0 (x - x0*) at its own rate.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/plugin/registry.hpp"
#include "ffmpc/transport/deadline.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/plant_node.hpp"
#include "ffmpc/transport/qos.hpp"

namespace ffmpc::split {

struct SplitSettings {
  transport::TransportSettings transport;
  double connect_timeout_s = 30;  // waiting for the other side
};

// The [transport] table (optional: every key has a default) plus `connect_timeout_s` (the safe
// torque's damping is the plant's, plant.safety.damping); `mode`, when not empty, overrides
// transport.mode.
[[nodiscard]] Result<SplitSettings> read_split_settings(const ConfigView& root,
                                                        const std::string& mode);
// The declaration of `connect_timeout_s`.
[[nodiscard]] KeyList split_keys();

// What the plant process starts from: the split settings of `root` (read_split_settings, `mode`
// applied) and the plant's half of its experiment (no controller is built).
struct SplitPlant {
  SplitSettings settings;
  experiment::PlantSide plant;
};
[[nodiscard]] Result<SplitPlant> make_split_plant(const ConfigView& root,
                                                  const plugin::Registry& registry,
                                                  const std::string& mode);

// What the controller process starts from: the split settings, the robot and the controller (no
// plant is built, no plant plugin needed).
struct SplitController {
  SplitSettings settings;
  multibody::RobotSetup robot;
  std::unique_ptr<mpc::Controller> controller;
};
[[nodiscard]] Result<SplitController> make_split_controller(const ConfigView& root,
                                                            const plugin::Registry& registry,
                                                            const std::string& mode);

[[nodiscard]] transport::RobotDims robot_dims(const multibody::RobotSetup& robot);

// `connect_timeout_s` as a duration.
[[nodiscard]] std::chrono::nanoseconds connect_timeout(const SplitSettings& split);

// Waits up to the connect timeout for the other side: `wait` is the node's wait_for_plant or
// wait_for_controller. When it does not come, an error naming the domain and the `ffmpc`
// command to start there (`peer_command`: "plant" or "controller").
[[nodiscard]] Status await_peer(const SplitSettings& split,
                                const std::function<Result<bool>(std::chrono::nanoseconds)>& wait,
                                std::string_view peer_command);

// The controller's view of a received state (no copies).
[[nodiscard]] inline mpc::Measurement to_mpc(const transport::RobotState& s) {
  return mpc::Measurement{s.q, s.v, s.tau, Eigen::Vector3d(s.contact_force.head<3>())};
}

// The plant's measurement as a RobotState (stamp, seq and awaits_command left as they are).
void to_wire(const plant::Measurement& m, transport::RobotState& state);

// What the plant logs of the newest plan of `cycle`'s controller, into `command`: node 0's task
// references (position_ref, normal_force_ref, which the plant also scores against) and the
// solve's figures (plan_iterations, plan_kkt) and the plan's status.
void wire_plan_log(const experiment::ControllerCycle& cycle, transport::JointCommand& command);
[[nodiscard]] transport::PlanStatus to_wire(mpc::PlanStatus status);
[[nodiscard]] mpc::PlanStatus from_wire(transport::PlanStatus status);

// The newest plan of `controller` as a JointCommand: tau_ff = the held command; with
// controller.command = "riccati" also the Riccati gain K0 and x0* in the wire's convention, so
// that transport::command_torque(command, state) equals controller.command(state) at every
// plant cycle until the next plan:
//   classical:       feedback q_v, K0 and x0* as the solver has them;
//   force_feedback:  in contact at node 0, feedback q_v_force with the formulation's force axes
//                    (columns put in the wire's x, y, z order); out of contact the force state
//                    is 0 whatever the sensor says, so the force columns are folded into tau_ff
//                    (tau_ff - K_f x0*_f) and the feedback is q_v.
// A formulation with joint torques in its state (torque_feedback) has no Riccati command (the
// controller refuses that config); its command goes with FEEDBACK_NONE, as does a safe hold.
// The gain and x0* are the controller's feedback_gain() and feedback_reference() (a fallback's
// are the last good plan's).
void wire_command(const mpc::Controller& controller, transport::JointCommand& command);

// The transport's log lines go to stderr (core log) and to `transport.log`, prefixed with the
// plant time, so that the result folder says when the watchdog tripped.
class EventLog {
 public:
  explicit EventLog(const std::filesystem::path& path) : file_(path) {}
  [[nodiscard]] transport::LogSink sink();
  void set_time(double t) { time_.store(t, std::memory_order_relaxed); }
  void write(LogLevel level, std::string_view line);

 private:
  std::mutex mutex_;
  std::ofstream file_;
  std::atomic<double> time_ = 0.0;  // set by the thread that steps the plant
};

// What the plant side counted, for summary.json and the printout.
struct PlantChannelCounts {
  std::int64_t safe_mode_cycles = 0;
  // Of those, the cycles after the first accepted command (a run with any exits 1).
  std::int64_t safe_mode_cycles_after_command = 0;
  std::int64_t unanswered_states = 0;  // lockstep: no answer within the timeout
  bool controller_lost = false;
  transport::DeadlineCounts deadlines;
};

// The plant side's CommandChannel: publishes each cycle's measurement (with the plant's rate and
// the run's length), then (lockstep) waits for the command answering the state or (realtime)
// polls, and applies PlantNode::torque; the task references it reports are those the command in
// use carries (zero before the first), and so is its plan status (a safe hold makes the loop
// apply the plant's safe torque). Realtime: paces the loop at the plant rate on the steady
// clock and counts deadline misses (transport::DeadlineMonitor), logging the first few.
//
// Lockstep with transport.plant_dispatch on the receive thread, serve() runs the loop instead:
// the channel is the node's PlantStepper, so each cycle (the torque of the answer, the step, the
// log row and the next state) runs inside the command reader's listener, in the
// order of exchange + ClosedLoop::step; this thread only services the node (liveliness,
// heartbeats, the watchdog's safe-torque step of a state unanswered within the timeout) and
// notices the end, SIGINT and errors.
class PlantChannel final : public experiment::CommandChannel, public transport::PlantStepper {
 public:
  PlantChannel(const experiment::PlantSide& plant, transport::PlantNode& node,
               const SplitSettings& split, EventLog& events);
  [[nodiscard]] Status start(const plant::Measurement& m0) override;
  [[nodiscard]] Status exchange(std::int64_t i, double t, const plant::Measurement& m,
                                Eigen::Ref<Eigen::VectorXd> tau) override;
  [[nodiscard]] Result<bool> after_step(std::int64_t i) override;
  [[nodiscard]] experiment::TaskReferences references() const override { return references_; }
  [[nodiscard]] int iterations() const override { return iterations_; }
  [[nodiscard]] double kkt() const override { return kkt_; }
  [[nodiscard]] mpc::PlanStatus plan_status() const override { return plan_status_; }
  [[nodiscard]] bool safe_torque() const override { return safe_torque_; }
  [[nodiscard]] PlantChannelCounts counts() const;

  // Lockstep on the receive thread: runs `loop` (started) to its end through node.serve and
  // services the node on this thread meanwhile; ends early when `stop` is set. The caller then
  // calls loop.finish().
  [[nodiscard]] Status serve(experiment::ClosedLoop& loop, const std::atomic<bool>* stop);
  // PlantStepper (receive thread, or this thread for an unanswered state).
  [[nodiscard]] Result<bool> step(const transport::PlantStep& step,
                                  Eigen::Ref<const Eigen::VectorXd> tau,
                                  transport::RobotState& next) override;
  [[nodiscard]] Status published(std::uint64_t seq) override;

 private:
  using Clock = std::chrono::steady_clock;
  void note_new_command(std::int64_t now_ns);
  // Counts a safe-torque cycle, and apart those after the first accepted command.
  void count_safe_mode(bool safe_mode);
  void log_deadline(std::string_view line);
  // cycle i's state (stamped, not yet published).
  void fill_state(double t, const plant::Measurement& m, transport::RobotState& state);
  // The references and solver figures of the command in use.
  void take_plan_log(const transport::JointCommand* command);
  [[nodiscard]] static std::int64_t now_ns();

  experiment::ClosedLoop* loop_ = nullptr;  // while serving
  std::int64_t publish_ns_ = 0;             // serving: just before the state went out

  experiment::TaskReferences references_;
  int iterations_ = 0;
  double kkt_ = 0.0;
  mpc::PlanStatus plan_status_ = mpc::PlanStatus::good;
  bool safe_torque_ = false;  // this cycle's torque is the node's safe torque
  transport::PlantNode& node_;
  EventLog& events_;
  bool lockstep_;
  int divider_;
  double rate_hz_;
  std::uint64_t run_cycles_;
  std::chrono::nanoseconds connect_;
  std::chrono::nanoseconds timeout_;
  Clock::duration period_;
  Clock::time_point next_{};
  transport::RobotState state_;
  transport::DeadlineMonitor monitor_;
  std::optional<std::uint64_t> last_command_seq_;
  std::uint64_t seq_ = 0;
  int deadline_lines_ = 0;
  PlantChannelCounts counts_;
};

// JSON of the plant side's transport figures (summary.json's "transport").
[[nodiscard]] Json transport_json(const transport::TransportSettings& settings,
                                  const transport::PlantCounters& node,
                                  const PlantChannelCounts& counts);

}  // namespace ffmpc::split
