// Fuzz target: a received DDS sample through what the two nodes do with it. The first byte picks
// the topic (bit 0: RobotState or JointCommand) and whether the model has a contact force (bit 1);
// the rest is the serialized sample as a Reader receives it (transport::from_cdr). A decoded state
// goes through the controller's StateValidator, a decoded command through the plant's
// CommandValidator and the controller's outgoing check; what a validator accepts is then used as
// the nodes use it (the feedback state of a state, the torque of a command), so that an accepted
// sample of the wrong shape trips the sizes' asserts. Invariants: the decoder's bytes round-trip,
// an accepted sample is refused when replayed, and a command is refused before any state.
#include <span>

#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/validation.hpp"
#include "fuzz_target.hpp"

namespace {

namespace tr = ffmpc::transport;
using ffmpc::fuzz::violated;

// The robot of the polishing configs: the iiwa with A7 locked.
constexpr int kJoints = 6;

template <class Msg>
void check_round_trip(const Msg& decoded) {
  const std::vector<unsigned char> bytes = tr::to_cdr(decoded);
  Msg again;
  if (!tr::from_cdr(bytes, again)) violated("a sample the encoder wrote does not decode");
  if (tr::to_cdr(again) != bytes) violated("a decoded sample encodes to other bytes");
}

void admit_state(std::span<const unsigned char> bytes, const tr::RobotDims& dims) {
  tr::RobotState state;
  if (auto ok = tr::from_cdr(bytes, state); !ok) {
    ffmpc::fuzz::refused(ok.error().to_string());
    return;
  }
  check_round_trip(state);
  tr::StateValidator validator(dims);
  if (auto ok = validator.admit(state); !ok) {
    ffmpc::fuzz::refused(ok.error().to_string());
    return;
  }
  Eigen::VectorXd x(tr::feedback_state_size(dims, tr::FeedbackState::q_v_tau, 0));
  tr::feedback_state(state, tr::FeedbackState::q_v_tau, 0, x);
  if (dims.n_force >= 3) {
    x.resize(tr::feedback_state_size(dims, tr::FeedbackState::q_v_force, 7));
    tr::feedback_state(state, tr::FeedbackState::q_v_force, 7, x);
  }
  if (validator.admit(state)) violated("a replayed state was accepted");
}

void admit_command(std::span<const unsigned char> bytes, const tr::RobotDims& dims) {
  tr::JointCommand command;
  if (auto ok = tr::from_cdr(bytes, command); !ok) {
    ffmpc::fuzz::refused(ok.error().to_string());
    return;
  }
  check_round_trip(command);
  (void)tr::check_outgoing(command, dims);
  if (tr::CommandValidator(dims).admit(command, std::nullopt)) {
    violated("a command was accepted before the plant published a state");
  }
  // As if the plant had published the state the command answers.
  tr::CommandValidator validator(dims);
  if (auto ok = validator.admit(command, command.state_seq); !ok) {
    ffmpc::fuzz::refused(ok.error().to_string());
    return;
  }
  tr::RobotState measured;
  measured.q = Eigen::VectorXd::Constant(dims.nq, 0.1);
  measured.v = Eigen::VectorXd::Constant(dims.nv, 0.1);
  measured.tau = Eigen::VectorXd::Constant(dims.nv, 0.1);
  measured.contact_force = Eigen::VectorXd::Constant(dims.n_force, 0.1);
  Eigen::VectorXd scratch;
  Eigen::VectorXd tau(dims.nu);
  tr::command_torque(command, measured, scratch, tau);
  if (validator.admit(command, command.state_seq)) violated("a replayed command was accepted");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const tr::RobotDims dims{kJoints, kJoints, kJoints, (data[0] & 2u) != 0 ? 3 : 0};
  const std::span<const unsigned char> sample(data + 1, size - 1);
  if ((data[0] & 1u) == 0) {
    admit_state(sample, dims);
  } else {
    admit_command(sample, dims);
  }
  return 0;
}
