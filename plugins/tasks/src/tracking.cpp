#include "tracking.hpp"

#include <algorithm>
#include <cassert>
#include <string>

namespace ffmpc::tasks {
namespace {

template <class T>
T interpolate(const T& a, const T& b, double s) {
  return a + s * (b - a);
}

template <>
Eigen::Quaterniond interpolate(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double s) {
  return a.slerp(s, b);
}

class Tracking final : public mpc::Task {
 public:
  Tracking(Profiles profiles, std::optional<mpc::CostHandle> translation,
           std::optional<mpc::CostHandle> rotation, std::optional<mpc::CostHandle> force,
           const mpc::TaskContext& context)
      : p_(std::move(profiles)),
        translation_(translation),
        rotation_(rotation),
        force_(force),
        dt_(context.dt) {
    for (const auto& h : {translation_, rotation_, force_}) {
      if (h) offline_.push_back(*h);
    }
    if (translation_) {
      const ocp::CostTermSettings& c = context.term(*translation_).configured;
      free_axes_weights_ = c.axes_weights.size() != 0
                               ? c.axes_weights
                               : Eigen::VectorXd::Ones(context.term(*translation_).nr);
    }
  }

  void update(const mpc::TaskInput& input, mpc::TaskPlan& plan) override {
    const int n = plan.horizon();
    bool any_contact = false;
    for (int k = 0; k <= n; ++k) any_contact = any_contact || force_at(input.t + k * dt_) > 0.0;
    if (any_contact && !was_in_contact_) anchor_ = input.contact_position;
    was_in_contact_ = any_contact;
    for (int k = 0; k <= n; ++k) {
      const double tk = input.t + k * dt_;
      const double f = force_at(tk);
      const bool contact = f > 0.0;
      plan.node(k).contact = {contact, anchor_};
      if (translation_) {
        mpc::TermSetting& s = plan.term(k, *translation_);
        s.reference.head<3>() = p_.position.at(tk);
        if (p_.contact_axes_weights.size() != 0) {
          s.axes_weights = contact ? p_.contact_axes_weights : free_axes_weights_;
        }
      }
      if (rotation_) {
        const Eigen::Matrix3d r = rotation_at(tk).toRotationMatrix();
        plan.term(k, *rotation_).reference = Eigen::Map<const Eigen::VectorXd>(r.data(), 9);
      }
      if (force_) {
        mpc::TermSetting& s = plan.term(k, *force_);
        s.active = contact;
        s.reference.setZero();
        s.reference[s.reference.size() - 1] = contact ? f : 0.0;  // the normal (last) axis
      }
    }
    plan.translation_reference = p_.position.at(input.t);
    plan.force_reference = std::max(force_at(input.t), 0.0);
  }

  [[nodiscard]] std::span<const mpc::CostHandle> offline_disabled() const override {
    return offline_;
  }

 private:
  [[nodiscard]] double force_at(double t) const { return p_.force.empty() ? 0.0 : p_.force.at(t); }
  [[nodiscard]] Eigen::Quaterniond rotation_at(double t) const {
    return p_.rotation.empty() ? p_.held_rotation : p_.rotation.at(t);
  }

  Profiles p_;
  std::optional<mpc::CostHandle> translation_, rotation_, force_;
  std::vector<mpc::CostHandle> offline_;
  Eigen::VectorXd free_axes_weights_;
  double dt_;
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();
  bool was_in_contact_ = false;
};

}  // namespace

template <class T>
T Profile<T>::at(double t) const {
  assert(!times_.empty());
  const auto next = std::ranges::upper_bound(times_, t);
  if (next == times_.begin()) return values_.front();
  if (next == times_.end()) return values_.back();
  const auto i = static_cast<std::size_t>(next - times_.begin()) - 1;
  if (interpolation_ == Interpolation::step) return values_[i];
  const double s = (t - times_[i]) / (times_[i + 1] - times_[i]);
  return interpolate(values_[i], values_[i + 1], s);
}

template class Profile<double>;
template class Profile<Eigen::Vector3d>;
template class Profile<Eigen::Quaterniond>;

Eigen::Quaterniond rpy_quaternion(const Eigen::Vector3d& a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()));
}

void CostNames::declare(Declaration<CostNames>& d) {
  d.key("translation_cost", &CostNames::translation)
      .doc("the [[cost]] term (its name) that tracks the position");
  d.key("rotation_cost", &CostNames::rotation)
      .doc("the [[cost]] term (its name) that holds the orientation");
  d.key("force_cost", &CostNames::force)
      .doc("the [[cost]] term (its name) that tracks the normal force");
}

namespace {

// The term `key` of `task` names (`name`; `role` its default), whose reference must have one of
// `sizes` values.
Result<std::optional<mpc::CostHandle>> cost_term(const ConfigView& task,
                                                 const mpc::TaskContext& context,
                                                 std::string_view key, const std::string& name,
                                                 std::string_view role,
                                                 std::initializer_list<Eigen::Index> sizes) {
  auto handle = context.find(name, task, key);
  if (!handle) {
    if (task.has(key)) return std::unexpected(handle.error());
    return std::optional<mpc::CostHandle>();
  }
  const Eigen::Index size = context.term(*handle).reference_size;
  if (std::ranges::find(sizes, size) == sizes.end()) {
    return std::unexpected(task.error(key, "names the cost term '" + name + "' as the " +
                                               std::string(role) + " term, but its reference has " +
                                               std::to_string(size) + " values"));
  }
  return std::optional<mpc::CostHandle>(*handle);
}

}  // namespace

Result<CostHandles> find_cost_terms(const ConfigView& task, const mpc::TaskContext& context,
                                    const CostNames& names) {
  CostHandles h;
  h.translation = FFMPC_TRY(
      cost_term(task, context, "translation_cost", names.translation, "translation", {3}));
  h.rotation =
      FFMPC_TRY(cost_term(task, context, "rotation_cost", names.rotation, "rotation", {9}));
  h.force = FFMPC_TRY(cost_term(task, context, "force_cost", names.force, "force", {1, 3}));
  return h;
}

namespace {

struct TrackingKeys {
  CostNames names;
  std::optional<Eigen::VectorXd> contact_axes_weights;
  static void declare(Declaration<TrackingKeys>& d) {
    d.embed(&TrackingKeys::names);
    d.key("contact_axes_weights", &TrackingKeys::contact_axes_weights)
        .bounds(non_negative())
        .doc("the translation term's axes weights at the nodes in contact; absent: its own");
  }
};

}  // namespace

KeyList tracking_keys() {
  return keys<TrackingKeys>();
}

Result<std::unique_ptr<mpc::Task>> make_tracking_task(const ConfigView& task,
                                                      const mpc::TaskContext& context,
                                                      Profiles profiles) {
  const TrackingKeys k = FFMPC_TRY(parse<TrackingKeys>(task));
  const auto [translation, rotation, force] = FFMPC_TRY(find_cost_terms(task, context, k.names));
  if (!profiles.force.empty() && !force) {
    return std::unexpected(
        task.error("force_cost",
                   "the task has a force reference but no [[cost]] term is named 'force'; "
                   "name the contact-force term here"));
  }
  if (k.contact_axes_weights) {
    if (!translation) {
      return std::unexpected(
          task.error("contact_axes_weights", "needs a translation term (translation_cost)"));
    }
    const Eigen::Index nr = context.term(*translation).nr;
    if (k.contact_axes_weights->size() != nr) {
      return std::unexpected(
          task.error("contact_axes_weights", "needs " + std::to_string(nr) + " values, got " +
                                                 std::to_string(k.contact_axes_weights->size())));
    }
    profiles.contact_axes_weights = *k.contact_axes_weights;
  }
  return std::make_unique<Tracking>(std::move(profiles), translation, rotation, force, context);
}

}  // namespace ffmpc::tasks
