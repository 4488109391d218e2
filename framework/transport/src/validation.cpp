#include "ffmpc/transport/validation.hpp"

#include <fmt/format.h>

namespace ffmpc::transport {

namespace {

bool finite(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return v.allFinite();
}

std::unexpected<Rejection> rejected(std::string_view what, std::uint64_t seq, RejectReason reason,
                                    std::string_view field, std::string why) {
  return std::unexpected(
      Rejection{reason, std::string(field), fmt::format("{} seq {} rejected: {}", what, seq, why)});
}

Verdict check_size(std::string_view what, std::uint64_t seq, std::string_view field,
                   Eigen::Index size, std::string_view dim_name, int expected) {
  if (size == expected) return {};
  return rejected(
      what, seq, RejectReason::size, field,
      fmt::format("{} has {} entries, the model has {} = {}", field, size, dim_name, expected));
}

Verdict check_version(std::string_view what, std::uint64_t seq, std::uint32_t version) {
  if (version == kProtocolVersion) return {};
  return rejected(what, seq, RejectReason::version, "version",
                  fmt::format("protocol version {}, expected {} (interfaces/ffmpc.idl)", version,
                              kProtocolVersion));
}

Verdict check_seq(std::string_view what, std::uint64_t seq, std::optional<std::uint64_t> last) {
  if (!last || seq > *last) return {};
  return rejected(what, seq, RejectReason::seq, "seq",
                  fmt::format("seq does not increase (last accepted {}); a stale or replayed "
                              "message",
                              *last));
}

// First non-finite field, for the log line.
template <class... Fields>
std::string_view first_non_finite(const Fields&... fields) {
  std::string_view name;
  auto one = [&](const std::pair<std::string_view, Eigen::Ref<const Eigen::VectorXd>>& f) {
    if (name.empty() && !finite(f.second)) name = f.first;
  };
  (one(fields), ...);
  return name;
}

std::string_view non_finite_field(const RobotState& s) {
  using F = std::pair<std::string_view, Eigen::Ref<const Eigen::VectorXd>>;
  const Eigen::Map<const Eigen::VectorXd> rate(&s.rate_hz, 1);
  return first_non_finite(F{"q", s.q}, F{"v", s.v}, F{"tau", s.tau},
                          F{"contact_force", s.contact_force}, F{"rate_hz", rate});
}

std::string_view non_finite_field(const JointCommand& c) {
  using F = std::pair<std::string_view, Eigen::Ref<const Eigen::VectorXd>>;
  const Eigen::Map<const Eigen::VectorXd> gain(c.gain.data(), c.gain.size());
  const Eigen::Map<const Eigen::VectorXd> force_ref(&c.normal_force_ref, 1);
  const Eigen::Map<const Eigen::VectorXd> kkt(&c.plan_kkt, 1);
  return first_non_finite(F{"tau_ff", c.tau_ff}, F{"gain", gain}, F{"x_ref", c.x_ref},
                          F{"position_ref", c.position_ref}, F{"normal_force_ref", force_ref},
                          F{"plan_kkt", kkt});
}

// Sizes of a command against the model: tau_ff nu; gain nu x nx and x_ref nx with the feedback.
Verdict check_command_sizes(std::string_view what, const JointCommand& c, const RobotDims& dims) {
  if (auto ok = check_size(what, c.seq, "tau_ff", c.tau_ff.size(), "nu", dims.nu); !ok) return ok;
  if (c.feedback != FeedbackState::none && c.feedback != FeedbackState::q_v &&
      c.feedback != FeedbackState::q_v_tau && c.feedback != FeedbackState::q_v_force) {
    return rejected(what, c.seq, RejectReason::value, "feedback",
                    fmt::format("unknown feedback state {}", static_cast<int>(c.feedback)));
  }
  if (c.plan_status != PlanStatus::good && c.plan_status != PlanStatus::fallback &&
      c.plan_status != PlanStatus::safe_hold) {
    return rejected(what, c.seq, RejectReason::value, "plan_status",
                    fmt::format("unknown plan status {}", static_cast<int>(c.plan_status)));
  }
  if (c.feedback == FeedbackState::q_v_force) {
    if (c.force_axes == 0 || c.force_axes > 7) {
      return rejected(
          what, c.seq, RejectReason::value, "force_axes",
          fmt::format("force_axes {:#x} must select some of x, y, z (bits 0..2)", c.force_axes));
    }
    if (dims.n_force < 3) {
      return rejected(what, c.seq, RejectReason::value, "feedback",
                      "force feedback on a model without contact force");
    }
  }
  const int nx = feedback_state_size(dims, c.feedback, c.force_axes);
  if (auto ok = check_size(what, c.seq, "x_ref", c.x_ref.size(), "nx", nx); !ok) return ok;
  if (c.gain.rows() != (nx > 0 ? dims.nu : 0) || c.gain.cols() != nx) {
    return rejected(what, c.seq, RejectReason::size, "gain",
                    fmt::format("gain has {} entries, expected nu x nx = {} x {} for feedback "
                                "on {}",
                                c.gain.size(), dims.nu, nx, to_string(c.feedback)));
  }
  return {};
}

}  // namespace

bool all_finite(const RobotState& s) {
  return non_finite_field(s).empty();
}
bool all_finite(const JointCommand& c) {
  return non_finite_field(c).empty();
}

Status check_outgoing(const JointCommand& c, const RobotDims& dims) {
  if (auto ok = check_command_sizes("outgoing command", c, dims); !ok) {
    return fail(ErrorKind::invalid_argument, ok.error().text);
  }
  if (const auto field = non_finite_field(c); !field.empty()) {
    return fail(ErrorKind::invalid_argument,
                fmt::format("outgoing command seq {} rejected: {} has a non-finite value; not "
                            "published",
                            c.seq, field));
  }
  return {};
}

Verdict StateValidator::admit(const RobotState& s) {
  constexpr std::string_view what = "state";
  if (auto ok = check_version(what, s.seq, s.version); !ok) return ok;
  if (auto ok = check_size(what, s.seq, "q", s.q.size(), "nq", dims_.nq); !ok) return ok;
  if (auto ok = check_size(what, s.seq, "v", s.v.size(), "nv", dims_.nv); !ok) return ok;
  if (auto ok = check_size(what, s.seq, "tau", s.tau.size(), "nv", dims_.nv); !ok) return ok;
  if (auto ok = check_size(what, s.seq, "contact_force", s.contact_force.size(), "n_force",
                           dims_.n_force);
      !ok) {
    return ok;
  }
  if (const auto field = non_finite_field(s); !field.empty()) {
    return rejected(what, s.seq, RejectReason::non_finite, field,
                    fmt::format("{} has a non-finite value", field));
  }
  if (auto ok = check_seq(what, s.seq, last_seq_); !ok) return ok;
  last_seq_ = s.seq;
  return {};
}

Verdict CommandValidator::admit(const JointCommand& c,
                                std::optional<std::uint64_t> last_published_state_seq) {
  constexpr std::string_view what = "command";
  if (auto ok = check_version(what, c.seq, c.version); !ok) return ok;
  if (auto ok = check_command_sizes(what, c, dims_); !ok) return ok;
  if (const auto field = non_finite_field(c); !field.empty()) {
    return rejected(what, c.seq, RejectReason::non_finite, field,
                    fmt::format("{} has a non-finite value", field));
  }
  if (auto ok = check_seq(what, c.seq, last_seq_); !ok) return ok;
  if (!last_published_state_seq || c.state_seq > *last_published_state_seq) {
    return rejected(
        what, c.seq, RejectReason::unpublished_state, "state_seq",
        fmt::format("answers state seq {}, which this plant has not published yet", c.state_seq));
  }
  last_seq_ = c.seq;
  return {};
}

}  // namespace ffmpc::transport
