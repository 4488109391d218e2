#include "polishing.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "schedule.hpp"
#include "tracking.hpp"

namespace ffmpc::tasks {
namespace {

class Polishing final : public mpc::Task {
 public:
  Polishing(Schedule schedule, std::optional<mpc::CostHandle> translation,
            std::optional<mpc::CostHandle> rotation, std::optional<mpc::CostHandle> force)
      : schedule_(std::move(schedule)),
        translation_(translation),
        rotation_(rotation),
        force_(force) {
    for (const auto& h : {translation_, rotation_, force_}) {
      if (h) offline_.push_back(*h);
    }
  }

  void update(const mpc::TaskInput& input, mpc::TaskPlan& plan) override {
    schedule_.begin_plan(input.t, input.contact_position);
    const int n = plan.horizon();
    const std::size_t terms = schedule_.cost_names().size();
    for (int k = 0; k <= n; ++k) {
      mpc::NodeSetting& node = plan.node(k);
      node.contact = {schedule_.contact_at_node(k), schedule_.anchor()};
      for (std::size_t i = 0; i < terms; ++i) {
        mpc::TermSetting& term = node.terms[i];
        term.weight = schedule_.weight_at_node(i, k);
        term.active = term.weight > 0.0;
        const CostSetting& s = schedule_.cost_at_node(i, k);
        if (s.axes_weights.size() != 0) term.axes_weights = s.axes_weights;
      }
      if (translation_) {
        plan.term(k, *translation_).reference.head<3>() = schedule_.translation_reference(k);
      }
      if (rotation_) {
        const Eigen::Matrix3d& r = schedule_.rotation_reference();
        plan.term(k, *rotation_).reference = Eigen::Map<const Eigen::VectorXd>(r.data(), 9);
      }
      if (force_) {
        Eigen::VectorXd& f = plan.term(k, *force_).reference;
        f.setZero();
        f[f.size() - 1] = schedule_.force_reference(k);  // z, the last axis
      }
    }
    plan.translation_reference = schedule_.translation_reference(0);
    plan.force_reference = schedule_.force_reference(0);
  }

  // The terms whose references follow the task: off in the offline solve at t = 0.
  [[nodiscard]] std::span<const mpc::CostHandle> offline_disabled() const override {
    return offline_;
  }

 private:
  Schedule schedule_;
  std::optional<mpc::CostHandle> translation_, rotation_, force_;
  std::vector<mpc::CostHandle> offline_;
};

}  // namespace

Result<std::unique_ptr<mpc::Task>> make_polishing(const ConfigView& task,
                                                  const mpc::TaskContext& context) {
  const CostNames names = FFMPC_TRY(parse<CostNames>(task));
  const CostHandles terms = FFMPC_TRY(find_cost_terms(task, context, names));
  auto schedule = Schedule::from_config(task, context.terms, context.horizon, context.dt);
  if (!schedule) return std::unexpected(schedule.error());
  return std::make_unique<Polishing>(std::move(*schedule), terms.translation, terms.rotation,
                                     terms.force);
}

KeyList polishing_keys() {
  KeyList out = keys<CostNames>();
  for (KeyInfo& k : Schedule::keys()) out.push_back(std::move(k));
  return out;
}

}  // namespace ffmpc::tasks
