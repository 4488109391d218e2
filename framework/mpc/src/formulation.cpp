#include "ffmpc/mpc/formulation.hpp"

#include <algorithm>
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

void Formulation::rest_guess(FormulationData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const ocp::ContactMode& contact, std::span<Eigen::VectorXd> xs,
                             std::span<Eigen::VectorXd> us) const {
  std::fill(xs.begin(), xs.end(), x);
  if (us.empty()) return;
  initial_control(data, x, contact, Eigen::Vector3d::Zero(), us[0]);
  std::fill(us.begin() + 1, us.end(), us[0]);
}

void ContactAxesKeys::declare(Declaration<ContactAxesKeys>& d) {
  d.key("axes", &ContactAxesKeys::axes)
      .choices({"z", "xyz"})
      .doc("the force components, LOCAL_WORLD_ALIGNED axes: the normal only, or all three");
}

void RigidContactKeys::declare(Declaration<RigidContactKeys>& d) {
  d.embed(&RigidContactKeys::axes);
  d.key("baumgarte", &RigidContactKeys::baumgarte)
      .bounds(non_negative())
      .doc("[K_p, K_d] of the rigid contact's a_ref = -K_p (p - p_anchor) - K_d ṗ");
}

namespace {

struct RigidContactTable {
  RigidContactKeys contact;
  static void declare(Declaration<RigidContactTable>& d) {
    d.key("contact", &RigidContactTable::contact).required().doc("the contact");
  }
};

ocp::ContactFrame contact_frame(const ContactAxesKeys& keys, multibody::FrameId frame) {
  ocp::ContactFrame result;
  result.frame = frame;
  if (keys.axes == "z") {
    result.naxes = 1;
    result.axes = {2, 0, 0};
  } else {
    result.naxes = 3;
    result.axes = {0, 1, 2};
  }
  return result;
}

}  // namespace

KeyList rigid_contact_formulation_keys() {
  return keys<RigidContactTable>();
}

Result<ocp::ContactFrame> read_contact_axes(const ConfigView& contact, multibody::FrameId frame) {
  return contact_frame(FFMPC_TRY(parse<ContactAxesKeys>(contact)), frame);
}

Result<multibody::RigidContact> read_rigid_contact(const ConfigView& contact,
                                                   multibody::FrameId frame) {
  const RigidContactKeys keys = FFMPC_TRY(parse<RigidContactKeys>(contact));
  const ocp::ContactFrame axes = contact_frame(keys.axes, frame);
  multibody::RigidContact rigid;
  rigid.frame = frame;
  rigid.naxes = axes.naxes;
  rigid.axes = axes.axes;
  rigid.kp = keys.baumgarte[0];
  rigid.kd = keys.baumgarte[1];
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
