// A task plugin built out of tree, `[task] plugin = "figure_eight"`: reach a table point, switch
// the contact on and ramp the normal force up, then trace a figure eight (a lemniscate of
// Gerono) about the point while the force swings between two levels:
//   p(t) = c + (a/2 sin 2θ, a sin θ, 0),   θ = 2π (t - t_s) / T               (t >= t_s)
//   f(t) = f_lo (1 - cos π(t - t_c)/(t_s - t_c)) / 2                          (t_c <= t < t_s)
//   f(t) = f_lo + (f_hi - f_lo) (1 - cos 2θ) / 2                             (t >= t_s)
// so the path crosses itself at c (θ = 0, π) with the force at f_lo, and the force peaks at f_hi
// at the tips of the lobes (y = c_y ± a). Its keys are declared in Keys below (`ffmpc
// config-reference` lists them); docs/tutorials/task.md walks through it.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/task.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace figure_eight {

using namespace ffmpc;
constexpr double pi = std::numbers::pi;

struct Path {
  Eigen::Vector3d center;
  double half_length = 0.05, period = 4.0, contact = 1.0, start = 3.0, f_lo = 0.0, f_hi = 0.0;

  [[nodiscard]] Eigen::Vector3d position(double t) const {
    if (t < start) return center;
    const double th = 2.0 * pi * (t - start) / period;
    return center + half_length * Eigen::Vector3d(0.5 * std::sin(2.0 * th), std::sin(th), 0.0);
  }
  [[nodiscard]] double force(double t) const {  // 0: no contact
    if (t < contact) return 0.0;
    if (t < start) return f_lo * 0.5 * (1.0 - std::cos(pi * (t - contact) / (start - contact)));
    return f_lo + (f_hi - f_lo) * 0.5 * (1.0 - std::cos(4.0 * pi * (t - start) / period));
  }
};

// The translation term's weight and axes weights at the nodes in contact.
struct InContact {
  double weight = 0.0;
  Eigen::VectorXd axes_weights;
};

class FigureEight final : public mpc::Task {
 public:
  FigureEight(const Path& path, const Eigen::Matrix3d& rotation, InContact in_contact,
              const std::vector<mpc::CostHandle>& terms, const mpc::TaskContext& context)
      : path_(path),
        rotation_(Eigen::Map<const Eigen::VectorXd>(rotation.data(), 9)),
        in_contact_(std::move(in_contact)),
        free_(context.term(terms[0]).configured),
        terms_(terms),
        dt_(context.dt) {
    if (free_.axes_weights.size() == 0) free_.axes_weights = Eigen::VectorXd::Ones(3);
  }

  // Allocates nothing: every vector written here has its size already.
  void update(const mpc::TaskInput& input, mpc::TaskPlan& plan) override {
    const int n = plan.horizon();
    // The anchor (eq. 16) is where the tool is when the first node enters the contact.
    const bool any_contact = path_.force(input.t + n * dt_) > 0.0;
    if (any_contact && !was_in_contact_) anchor_ = input.contact_position;
    was_in_contact_ = any_contact;
    for (int k = 0; k <= n; ++k) {
      const double tk = input.t + k * dt_, f = path_.force(tk);
      plan.node(k).contact = {f > 0.0, anchor_};
      mpc::TermSetting& translation = plan.term(k, terms_[0]);
      translation.reference.head<3>() = path_.position(tk);
      const double free_weight =
          k == n ? free_.terminal_weight.value_or(0.0) : free_.running_weight(k);
      translation.weight = f > 0.0 ? in_contact_.weight : free_weight;
      translation.axes_weights = f > 0.0 ? in_contact_.axes_weights : free_.axes_weights;
      plan.term(k, terms_[1]).reference = rotation_;
      mpc::TermSetting& force = plan.term(k, terms_[2]);
      force.active = f > 0.0;
      force.reference.setZero();
      force.reference[force.reference.size() - 1] = f;  // the normal, the last axis
    }
    plan.translation_reference = path_.position(input.t);
    plan.force_reference = path_.force(input.t);
  }
  [[nodiscard]] std::span<const mpc::CostHandle> offline_disabled() const override {
    return terms_;
  }

 private:
  Path path_;
  Eigen::VectorXd rotation_;
  InContact in_contact_;
  ocp::CostTermSettings free_;          // the translation term's [[cost]] settings, out of contact
  std::vector<mpc::CostHandle> terms_;  // translation, rotation, force
  double dt_;
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();
  bool was_in_contact_ = false;
};

// The keys of [task].
struct Keys {
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), rotation_rpy{pi, 0.0, pi};
  double half_length = 0.05, period = 4.0, contact = 1.0, start = 3.0;
  Eigen::Vector2d forces = Eigen::Vector2d::Zero();
  std::optional<double> contact_weight;
  Eigen::Vector3d contact_axes_weights{1.0, 1.0, 0.0};
  std::string translation_cost = "translation", rotation_cost = "rotation", force_cost = "force";
  static void declare(Declaration<Keys>& d) {
    d.key("center", &Keys::center).required().unit("m").doc("c: where the path crosses itself");
    d.key("half_length", &Keys::half_length).bounds(positive()).unit("m").doc("a");
    d.key("period", &Keys::period).bounds(positive()).unit("s").doc("T: one figure eight");
    d.key("contact", &Keys::contact).bounds(non_negative()).unit("s").doc("t_c: contact on");
    d.key("start", &Keys::start).unit("s").doc("t_s: the figure begins (> t_c)");
    d.key("forces", &Keys::forces).required().bounds(positive()).unit("N").doc("[f_lo, f_hi]");
    d.key("rotation_rpy", &Keys::rotation_rpy).unit("rad").doc("the tool's held orientation");
    d.key("contact_weight", &Keys::contact_weight)
        .bounds(non_negative())
        .doc("the translation term's weight in contact; default: its [[cost]] weight");
    d.key("contact_axes_weights", &Keys::contact_axes_weights)
        .bounds(non_negative())
        .doc("the translation term's axes weights in contact (the normal: the force term's)");
    d.key("translation_cost", &Keys::translation_cost).doc("the [[cost]] name it drives");
    d.key("rotation_cost", &Keys::rotation_cost).doc("the [[cost]] name it drives");
    d.key("force_cost", &Keys::force_cost).doc("the [[cost]] name it drives");
    d.check([](const ConfigView& task, Keys& k) -> Status {
      if (k.start > k.contact) return {};
      return std::unexpected(task.error("start", "must be after 'contact', the contact's time"));
    });
  }
};

// The cost term `key` names, whose reference has one of `sizes` values.
using Sizes = std::array<Eigen::Index, 2>;
Result<mpc::CostHandle> term(const ConfigView& task, const mpc::TaskContext& context,
                             std::string_view key, const std::string& name, const Sizes& sizes) {
  const mpc::CostHandle h = FFMPC_TRY(context.find(name, task, key));
  const Eigen::Index size = context.term(h).reference_size;
  if (std::ranges::find(sizes, size) == sizes.end()) {
    return std::unexpected(task.error(
        key, "names '" + name + "', whose reference has " + std::to_string(size) + " values"));
  }
  return h;
}

Result<std::unique_ptr<mpc::Task>> make(const ConfigView& task, const mpc::TaskContext& context) {
  const Keys k = FFMPC_TRY(parse<Keys>(task));
  const Path p{k.center, k.half_length, k.period, k.contact, k.start, k.forces[0], k.forces[1]};
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(k.rotation_rpy[2], Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(k.rotation_rpy[1], Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(k.rotation_rpy[0], Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  const std::vector<mpc::CostHandle> terms{
      FFMPC_TRY(term(task, context, "translation_cost", k.translation_cost, {3, 3})),
      FFMPC_TRY(term(task, context, "rotation_cost", k.rotation_cost, {9, 9})),
      FFMPC_TRY(term(task, context, "force_cost", k.force_cost, {1, 3}))};
  InContact in_contact{k.contact_weight.value_or(context.term(terms[0]).configured.weight),
                       k.contact_axes_weights};
  return std::make_unique<FigureEight>(p, rotation, std::move(in_contact), terms, context);
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Task>("figure_eight", make, keys<Keys>());
}

}  // namespace figure_eight

FFMPC_PLUGIN("1.0.0", figure_eight::register_factories)
