#include "ffmpc/mpc/formulation.hpp"

#include <array>
#include <string>
#include <utility>

#include "ffmpc/multibody/kinematics.hpp"

namespace ffmpc::mpc {

Formulation::Formulation(const FormulationContext& context, std::shared_ptr<const ocp::State> state,
                         std::shared_ptr<const ocp::Dynamics> dynamics)
    : model_(context.model),
      dt_(context.dt),
      mpc_rate_hz_(context.mpc_rate_hz),
      state_(std::move(state)),
      dynamics_(std::move(dynamics)) {}

std::unique_ptr<FormulationData> Formulation::make_data() const {
  return std::make_unique<FormulationData>(*model_);
}

Eigen::Vector3d Formulation::contact_position(FormulationData& data,
                                              const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const int nq = state_->nq();
  multibody::forward_kinematics(*model_, data.robot, x.head(nq));
  return multibody::update_frame_placement(*model_, data.robot, contact().frame).translation;
}

Result<ocp::ContactFrame> read_contact_axes(const ConfigView& contact, multibody::FrameId frame) {
  static constexpr std::array<std::string_view, 2> choices = {"z", "xyz"};
  auto axes = contact.get_choice("axes", choices, "z");
  if (!axes) return std::unexpected(std::move(axes.error()));
  ocp::ContactFrame result;
  result.frame = frame;
  if (*axes == "z") {
    result.naxes = 1;
    result.axes = {2, 0, 0};
  } else {
    result.naxes = 3;
    result.axes = {0, 1, 2};
  }
  return result;
}

Result<multibody::RigidContact> read_rigid_contact(const ConfigView& contact,
                                                   multibody::FrameId frame) {
  auto axes = read_contact_axes(contact, frame);
  if (!axes) return std::unexpected(std::move(axes.error()));
  auto gains = contact.get_doubles("baumgarte", {0.0, 10.0}, non_negative());
  if (!gains) return std::unexpected(std::move(gains.error()));
  if (gains->size() != 2) {
    return std::unexpected(contact.error("baumgarte", "needs 2 values [K_p, K_d]"));
  }
  multibody::RigidContact rigid;
  rigid.frame = frame;
  rigid.naxes = axes->naxes;
  rigid.axes = axes->axes;
  rigid.kp = (*gains)[0];
  rigid.kd = (*gains)[1];
  return rigid;
}

Result<multibody::RigidContact> read_controller_rigid_contact(const ConfigView& controller,
                                                              multibody::FrameId frame) {
  auto contact = controller.table("contact");
  if (!contact) return std::unexpected(std::move(contact.error()));
  auto rigid = read_rigid_contact(*contact, frame);
  if (!rigid) return std::unexpected(std::move(rigid.error()));
  if (auto done = contact->finish(); !done) return std::unexpected(std::move(done.error()));
  return rigid;
}

}  // namespace ffmpc::mpc
