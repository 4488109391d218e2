// A cost term plugin built out of tree: a smooth barrier that keeps a frame of the robot (the
// end effector by default) on one side of a plane, `[[cost]] type = "plane_barrier"`.
//   h(q) = n^T (p(q) - p0)                 signed distance of the frame to the plane (m)
//   r(q) = s log(1 + exp((d - h) / s))     softplus: ~ d - h below the margin d, ~ 0 far above
//   dr/dq = -sigmoid((d - h) / s) n^T J(q) with J the frame's linear LOCAL_WORLD_ALIGNED Jacobian
// Its keys are declared in Keys below. docs/tutorials/cost_term.md walks through it.
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "ffmpc/core/parameters.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/ocp/cost.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace plane_barrier {

using namespace ffmpc;

// calc_diff's 1 x nv row, made once per node.
struct BarrierData final : ocp::CostData {
  BarrierData(const ocp::Cost& cost, const ocp::SignalLayout& layout)
      : CostData(cost, layout), dr_dq(1, layout[ocp::Signal::q].dim) {}
  Eigen::MatrixXd dr_dq;
  double slope = 0.0;  // sigmoid((d - h) / s), from calc
};

class PlaneBarrier final : public ocp::Cost {
 public:
  PlaneBarrier(multibody::FrameId frame, const Eigen::Vector3d& normal,
               const Eigen::Vector3d& point, double margin, double softness)
      : Cost(1, 0), frame_(frame), n_(normal.normalized()), p0_(point), d_(margin), s_(softness) {}

  Status check(const ocp::SignalLayout& layout) const override {
    return ocp::require_signal(layout, ocp::Signal::q, "the plane barrier");
  }
  std::unique_ptr<ocp::CostData> make_data(const ocp::SignalLayout& layout) const override {
    return std::make_unique<BarrierData>(*this, layout);
  }
  void calc(ocp::CostData& data, const ocp::Signals& signals) const override {
    auto& d = static_cast<BarrierData&>(data);
    const Eigen::Vector3d& p =
        multibody::update_frame_placement(*signals.model, *signals.kinematics, frame_).translation;
    const double x = (d_ - n_.dot(p - p0_)) / s_;
    // softplus(x) = max(x, 0) + log1p(exp(-|x|)), exact and without overflow for any x.
    d.r[0] = s_ * (std::max(x, 0.0) + std::log1p(std::exp(-std::abs(x))));
    d.slope = 1.0 / (1.0 + std::exp(-x));
  }
  void calc_diff(ocp::CostData& data, const ocp::Signals& signals) const override {
    auto& d = static_cast<BarrierData&>(data);
    d.dr_dq.noalias() = -d.slope * n_.transpose() * signals.frame_jacobian_lwa(frame_).topRows<3>();
    d.R.setZero();
    signals.chain(ocp::Signal::q, d.dr_dq, d.R);
    d.col_begin = signals.col_begin(ocp::Signal::q);
    d.col_end = signals.col_end(ocp::Signal::q);
  }
  std::unique_ptr<ocp::Cost> clone() const override {
    return std::make_unique<PlaneBarrier>(*this);
  }
  ocp::DerivativeNeeds derivative_needs() const override {
    return ocp::DerivativeNeeds::of({ocp::Signal::q}, true);
  }

 private:
  multibody::FrameId frame_;
  Eigen::Vector3d n_, p0_;
  double d_, s_;
};

// The keys of its [[cost]] table.
struct Keys {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(), point = Eigen::Vector3d::Zero();
  double margin = 0.01, softness = 0.005;
  std::optional<std::string> frame;
  static void declare(Declaration<Keys>& d) {
    d.key("normal", &Keys::normal)
        .required()
        .doc("the allowed side, world axes (need not be unit)");
    d.key("point", &Keys::point).required().unit("m").doc("a point of the plane, world axes");
    d.key("margin", &Keys::margin).bounds(non_negative()).unit("m").doc("d: the barrier's margin");
    d.key("softness", &Keys::softness).bounds(positive()).unit("m").doc("s: the softplus' width");
    d.key("frame", &Keys::frame).doc("the frame kept above the plane; default: the contact frame");
    d.check([](const ConfigView& t, Keys& k) -> Status {
      if (!(k.normal.norm() > 0.0)) return std::unexpected(t.error("normal", "must not be zero"));
      return {};
    });
  }
};

Result<std::unique_ptr<ocp::Cost>> make(const ConfigView& t, const ocp::CostContext& c) {
  const Keys k = FFMPC_TRY(parse<Keys>(t));
  multibody::FrameId frame = c.end_effector;
  if (k.frame) {
    auto id = c.model->frame_id(*k.frame);
    if (!id) return std::unexpected(t.locate(std::move(id.error()), "frame"));
    frame = *id;
  }
  return std::make_unique<PlaneBarrier>(frame, k.normal, k.point, k.margin, k.softness);
}

void register_factories(plugin::Registry& registry) {
  registry.add<ocp::Cost>("plane_barrier", make, keys<Keys>());
}

}  // namespace plane_barrier

FFMPC_PLUGIN("1.0.0", plane_barrier::register_factories)
