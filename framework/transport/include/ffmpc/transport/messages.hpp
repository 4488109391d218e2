#pragma once
// C++ mirrors of the wire types of interfaces/ffmpc.idl (the generated C types stay inside the
// library). Vectors are Eigen so that nodes hand them to the model without copies.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "ffmpc/core/error.hpp"

namespace ffmpc::transport {

// Must equal ffmpc::PROTOCOL_VERSION in interfaces/ffmpc.idl (a static_assert checks it).
inline constexpr std::uint32_t kProtocolVersion = 4;

using RowMajorMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct RobotState {
  std::uint32_t version = kProtocolVersion;
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  bool awaits_command = false;
  double rate_hz = 0.0;          // the plant's stepping rate
  std::uint64_t run_cycles = 0;  // states of the run; 0: until the plant stops
  Eigen::VectorXd q;
  Eigen::VectorXd v;
  Eigen::VectorXd tau;
  Eigen::VectorXd contact_force;  // 3 per contact point, world-aligned
};

enum class FeedbackState : std::uint8_t { none, q_v, q_v_tau, q_v_force };
// safe_hold: the plant applies its safe torque instead of the command's (docs/protocol.md).
enum class PlanStatus : std::uint8_t { good, fallback, safe_hold };

struct JointCommand {
  std::uint32_t version = kProtocolVersion;
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint64_t state_seq = 0;
  Eigen::VectorXd tau_ff;
  FeedbackState feedback = FeedbackState::none;
  std::uint8_t force_axes = 0;  // bit 0 = x, 1 = y, 2 = z of contact_force[0..2]
  RowMajorMatrixXd gain;        // K0, nu x nx
  Eigen::VectorXd x_ref;        // x0*, nx
  // The plan's node-0 task references, for the plant's log and metrics (docs/protocol.md).
  Eigen::Vector3d position_ref = Eigen::Vector3d::Zero();  // m, world axes
  double normal_force_ref = 0.0;                           // N
  // The solve that made the plan, for the plant's log.
  std::uint32_t plan_iterations = 0;
  double plan_kkt = 0.0;
  PlanStatus plan_status = PlanStatus::good;
};

enum class NodeRole : std::uint8_t { plant, controller };
enum class NodeStatus : std::uint8_t { starting, running, safe_mode, stopping };

struct Heartbeat {
  std::uint32_t version = kProtocolVersion;
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  NodeRole role = NodeRole::plant;
  NodeStatus status = NodeStatus::starting;
  bool peer_matched = false;  // matched both ways with the other side
};

// Why a message was rejected; the values of the IDL's NoticeReason.
enum class RejectReason : std::uint8_t {
  version,            // version is not PROTOCOL_VERSION
  size,               // a sequence has the wrong number of entries
  non_finite,         // NaN or +-inf in a field
  seq,                // seq not greater than the last accepted one
  stale,              // realtime: older than transport.max_state_age_ms
  value,              // an enum or bit mask out of range (feedback, force_axes, plan_status)
  unpublished_state,  // a command answering a state the plant has not published
};

// A rejection told to the peer (docs/protocol.md, "Notice").
struct Notice {
  std::uint32_t version = kProtocolVersion;
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  NodeRole role = NodeRole::plant;  // the side that rejected
  std::uint64_t rejected_seq = 0;
  RejectReason reason = RejectReason::value;
  std::string field;  // at most kNoticeFieldLength bytes on the wire (longer is cut)
  std::string text;   // at most kNoticeTextLength bytes on the wire
  std::uint32_t suppressed = 0;
};
inline constexpr std::size_t kNoticeFieldLength = 32;
inline constexpr std::size_t kNoticeTextLength = 255;

[[nodiscard]] std::string_view to_string(NodeRole role);
[[nodiscard]] std::string_view to_string(NodeStatus status);
[[nodiscard]] std::string_view to_string(FeedbackState feedback);
[[nodiscard]] std::string_view to_string(PlanStatus status);
[[nodiscard]] std::string_view to_string(RejectReason reason);

// Sizes of the model that the sequences of a message must match.
struct RobotDims {
  int nq = 0;
  int nv = 0;
  int nu = 0;       // commanded torques (= nv for a fully actuated arm)
  int n_force = 0;  // entries of contact_force (3 per contact point)
};

// Number of contact-force components selected by a force_axes bit mask.
[[nodiscard]] int force_axis_count(std::uint8_t force_axes);
// nx of the state a feedback gain multiplies, for these dims.
[[nodiscard]] int feedback_state_size(const RobotDims& dims, FeedbackState feedback,
                                      std::uint8_t force_axes);

// Fills x (size feedback_state_size) from a measured state: x = (q, v[, tau | f]).
// Sizes must already be checked (validate_state / validate_command).
void feedback_state(const RobotState& state, FeedbackState feedback, std::uint8_t force_axes,
                    Eigen::Ref<Eigen::VectorXd> x);

// tau = tau_ff + K0 (x - x0*): the torque a plant applies between plans. Sizes must already be
// checked; allocates nothing when `x_scratch` has the feedback state's size.
void command_torque(const JointCommand& command, const RobotState& measured,
                    Eigen::VectorXd& x_scratch, Eigen::Ref<Eigen::VectorXd> tau);

}  // namespace ffmpc::transport
