// A task plugin built out of tree, `[task] plugin = "figure_eight"`: reach a table point, switch
// the contact on and ramp the normal force up, then trace a figure eight (a lemniscate of
// Gerono) about the point while the force swings between two levels:
//   p(t) = c + (a/2 sin 2θ, a sin θ, 0),   θ = 2π (t - t_s) / T               (t >= t_s)
//   f(t) = f_lo (1 - cos π(t - t_c)/(t_s - t_c)) / 2                          (t_c <= t < t_s)
//   f(t) = f_lo + (f_hi - f_lo) (1 - cos 2θ) / 2                             (t >= t_s)
// so the path crosses itself at c (θ = 0, π) with the force at f_lo, and the force peaks at f_hi
// at the tips of the lobes (y = c_y ± a). Keys of [task]:
//   center = [x, y, z] (m, world), half_length = a (m, > 0, default 0.05),
//   period = T (s, > 0, default 4), contact = t_c (s, >= 0, default 1), start = t_s (s, > t_c,
//   default 3), forces = [f_lo, f_hi] (N, > 0), rotation_rpy = [r, p, y] (the tool's held
//   orientation, default [π, 0, π]: pointing down), contact_weight and contact_axes_weights (the
//   translation term's weight, running and terminal nodes, and axes weights in contact; default
//   its [[cost]] weight and [1, 1, 0]: the normal is the force term's), and the
//   names of the terms it drives: translation_cost, rotation_cost, force_cost (defaults
//   "translation", "rotation", "force"). docs/tutorials/task.md walks through it.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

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

// `key = [n values]` of `task`, bounded.
Result<std::vector<double>> values(const ConfigView& task, std::string_view key, std::size_t n,
                                   std::vector<double> fallback, const Bounds& bounds = {}) {
  auto v = fallback.empty() ? task.get_doubles(key, bounds)
                            : task.get_doubles(key, std::move(fallback), bounds);
  if (v && v->size() != n) {
    return std::unexpected(task.error(
        key, "needs " + std::to_string(n) + " values, got " + std::to_string(v->size())));
  }
  return v;
}

// The cost term `key` names, whose reference has one of `sizes` values.
using Sizes = std::array<Eigen::Index, 2>;
Result<mpc::CostHandle> term(const ConfigView& task, const mpc::TaskContext& context,
                             std::string_view key, const char* fallback, const Sizes& sizes) {
  auto name = task.get_string(key, fallback);
  if (!name) return std::unexpected(name.error());
  auto h = context.find(*name, task, key);
  if (!h) return h;
  const Eigen::Index size = context.term(*h).reference_size;
  if (std::ranges::find(sizes, size) == sizes.end()) {
    return std::unexpected(task.error(
        key, "names '" + *name + "', whose reference has " + std::to_string(size) + " values"));
  }
  return h;
}

Result<std::unique_ptr<mpc::Task>> make(const ConfigView& task, const mpc::TaskContext& context) {
  Path p;
  auto center = values(task, "center", 3, {});
  if (!center) return std::unexpected(center.error());
  p.center = Eigen::Vector3d((*center)[0], (*center)[1], (*center)[2]);
  for (auto [key, out, fallback] :
       {std::tuple{"half_length", &p.half_length, 0.05}, std::tuple{"period", &p.period, 4.0}}) {
    auto v = task.get_double(key, fallback, positive());
    if (!v) return std::unexpected(v.error());
    *out = *v;
  }
  auto contact = task.get_double("contact", 1.0, non_negative());
  if (!contact) return std::unexpected(contact.error());
  Bounds after_contact = positive();  // start > contact
  after_contact.min = *contact;
  auto start = task.get_double("start", 3.0, after_contact);
  if (!start) return std::unexpected(start.error());
  p.contact = *contact;
  p.start = *start;
  auto forces = values(task, "forces", 2, {}, positive());
  if (!forces) return std::unexpected(forces.error());
  p.f_lo = (*forces)[0];
  p.f_hi = (*forces)[1];
  auto rpy = values(task, "rotation_rpy", 3, {pi, 0.0, pi});
  if (!rpy) return std::unexpected(rpy.error());
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd((*rpy)[2], Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd((*rpy)[1], Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd((*rpy)[0], Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  auto axes_weights = values(task, "contact_axes_weights", 3, {1.0, 1.0, 0.0}, non_negative());
  if (!axes_weights) return std::unexpected(axes_weights.error());
  std::vector<mpc::CostHandle> terms;
  for (auto [key, fallback, sizes] : {std::tuple{"translation_cost", "translation", Sizes{3, 3}},
                                      std::tuple{"rotation_cost", "rotation", Sizes{9, 9}},
                                      std::tuple{"force_cost", "force", Sizes{1, 3}}}) {
    auto h = term(task, context, key, fallback, sizes);
    if (!h) return std::unexpected(h.error());
    terms.push_back(*h);
  }
  auto weight =
      task.get_double("contact_weight", context.term(terms[0]).configured.weight, non_negative());
  if (!weight) return std::unexpected(weight.error());
  InContact in_contact{*weight, Eigen::Map<const Eigen::VectorXd>(axes_weights->data(), 3)};
  return std::make_unique<FigureEight>(p, rotation, std::move(in_contact), terms, context);
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Task>("figure_eight", make);
}

}  // namespace figure_eight

FFMPC_PLUGIN("1.0.0", figure_eight::register_factories)
