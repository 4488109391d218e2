#include "ffmpc/mpc/task.hpp"

#include <algorithm>

namespace ffmpc::mpc {
namespace {

const ocp::Action& node_action(const ocp::Problem& problem, int k) {
  return k < problem.horizon() ? problem.running(k) : problem.terminal();
}

// The problem's term names in order of first appearance over the nodes, with a node's copy.
std::vector<const ocp::Cost*> first_copies(const ocp::Problem& problem,
                                           std::vector<std::string>& names) {
  std::vector<const ocp::Cost*> copies;
  for (int k = 0; k <= problem.horizon(); ++k) {
    const ocp::Action& a = node_action(problem, k);
    for (std::size_t i = 0; i < a.cost_count(); ++i) {
      if (std::ranges::find(names, a.cost_name(i)) != names.end()) continue;
      names.push_back(a.cost_name(i));
      copies.push_back(&a.cost(i));
    }
  }
  return copies;
}

}  // namespace

std::vector<std::string> cost_term_names(const ocp::Problem& problem) {
  std::vector<std::string> names;
  (void)first_copies(problem, names);
  return names;
}

Result<CostHandle> TaskContext::find(std::string_view name, const ConfigView& view,
                                     std::string_view key) const {
  const auto it = std::ranges::find(terms, name, &CostTerm::name);
  if (it != terms.end()) return CostHandle(static_cast<std::size_t>(it - terms.begin()));
  std::vector<std::string> names;
  for (const CostTerm& t : terms) names.push_back(t.name);
  return std::unexpected(view.error(
      key, "names no [[cost]] term '" + std::string(name) + "'" + did_you_mean(name, names)));
}

Result<TaskContext> make_task_context(const ocp::Problem& problem,
                                      std::span<const ocp::CostTermSettings> configured,
                                      std::shared_ptr<const multibody::Model> model,
                                      multibody::FrameId contact_frame) {
  TaskContext context;
  context.horizon = problem.horizon();
  context.dt = problem.running(0).dynamics().dt();
  context.model = std::move(model);
  context.contact_frame = contact_frame;
  std::vector<std::string> names;
  const auto copies = first_copies(problem, names);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto settings = std::ranges::find(configured, names[i], &ocp::CostTermSettings::name);
    if (settings == configured.end()) {
      return fail(ErrorKind::invalid_argument,
                  "the problem's cost term '" + names[i] + "' has no [[cost]] settings");
    }
    CostTerm term;
    term.name = names[i];
    term.nr = copies[i]->nr();
    term.reference_size = copies[i]->reference().size();
    term.on_terminal = problem.terminal().find_cost(names[i]) != nullptr;
    term.configured = *settings;
    context.terms.push_back(std::move(term));
  }
  return context;
}

TaskPlan::TaskPlan(const ocp::Problem& problem) {
  std::vector<std::string> names;
  const auto copies = first_copies(problem, names);
  nodes_.resize(static_cast<std::size_t>(problem.horizon()) + 1);
  for (int k = 0; k <= problem.horizon(); ++k) {
    const ocp::Action& a = node_action(problem, k);
    NodeSetting& node = nodes_[static_cast<std::size_t>(k)];
    node.contact = a.contact();
    node.terms.resize(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
      // A node without the term keeps a setting of the term's sizes, which nothing applies.
      const ocp::Cost* cost = a.find_cost(names[i]);
      const ocp::Cost& c = cost != nullptr ? *cost : *copies[i];
      node.terms[i] = {c.active(), cost != nullptr ? c.weight() : 0.0, c.axes_weights(),
                       c.reference()};
    }
  }
}

}  // namespace ffmpc::mpc
