#include "schedule.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

namespace ffmpc::tasks {
namespace {

// Node times are sums of plant periods: a phase starting at 1.0 s must begin at the plan whose
// t + N dt is 1.0 up to round-off.
constexpr double kTimeEpsilon = 1e-9;

constexpr std::array<std::string_view, 2> kSwitchChoices = {"whole_horizon", "per_node"};
constexpr std::array<std::string_view, 3> kTranslationChoices = {"target", "contact_switch",
                                                                 "circle"};

Result<Eigen::Vector3d> read_vector3(const ConfigView& view, std::string_view key,
                                     const Eigen::Vector3d& fallback) {
  if (!view.has(key)) return fallback;
  auto values = view.get_doubles(key);
  if (!values) return std::unexpected(values.error());
  if (values->size() != 3) return std::unexpected(view.error(key, "needs 3 values"));
  return Eigen::Vector3d((*values)[0], (*values)[1], (*values)[2]);
}

Result<std::optional<ocp::NodeGain>> read_node_gain(const ConfigView& view) {
  auto table = view.optional_table("node_gain");
  if (!table) return std::unexpected(table.error());
  if (!table->has_value()) return std::optional<ocp::NodeGain>();
  const ConfigView& g = **table;
  auto slope = g.get_double("slope", non_negative());
  if (!slope) return std::unexpected(slope.error());
  auto cap = g.get_double("cap", non_negative());
  if (!cap) return std::unexpected(cap.error());
  return std::optional<ocp::NodeGain>(ocp::NodeGain{*slope, *cap});
}

// A term's setting before any phase: its [[cost]] table's.
CostSetting base_setting(const ocp::CostTermSettings& c) {
  return {c.active, c.weight, c.terminal_weight.value_or(c.weight), c.axes_weights, c.node_gain};
}

// Reads the keys of a phase's override of a term present in `view` over `setting`; `nr` is the
// term's number of axes weights. A new `weight` drops the node gain unless `node_gain` is given
// again.
Status read_cost_setting(const ConfigView& view, CostSetting& setting, Eigen::Index nr) {
  if (auto active = view.get_bool("active", setting.active); active) {
    setting.active = *active;
  } else {
    return std::unexpected(active.error());
  }
  if (view.has("weight")) {
    auto w = view.get_double("weight", non_negative());
    if (!w) return std::unexpected(w.error());
    setting.weight = *w;
    setting.node_gain.reset();
  }
  if (view.has("terminal_weight")) {
    auto w = view.get_double("terminal_weight", non_negative());
    if (!w) return std::unexpected(w.error());
    setting.terminal_weight = *w;
  }
  if (view.has("axes_weights")) {
    auto w = view.get_doubles("axes_weights", non_negative());
    if (!w) return std::unexpected(w.error());
    if (std::ssize(*w) != nr) {
      return std::unexpected(view.error("axes_weights", "needs " + std::to_string(nr) +
                                                            " values (the term's residual size), "
                                                            "got " +
                                                            std::to_string(w->size())));
    }
    setting.axes_weights = Eigen::Map<const Eigen::VectorXd>(w->data(), std::ssize(*w));
  }
  auto gain = read_node_gain(view);
  if (!gain) return std::unexpected(gain.error());
  if (gain->has_value()) setting.node_gain = *gain;
  return {};
}

TranslationTarget translation_from(std::string_view s) {
  if (s == "contact_switch") return TranslationTarget::contact_switch;
  if (s == "circle") return TranslationTarget::circle;
  return TranslationTarget::point;
}

}  // namespace

double CostSetting::running_weight(int k) const {
  return node_gain ? weight * node_gain->at(k) : weight;
}

double ForceRamp::at(double t) const {
  if (t <= start || until <= start) return t < until ? from : to;
  if (t >= until) return to;
  return from + (to - from) * (t - start) / (until - start);
}

Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Schedule::Schedule(ScheduleSettings settings, std::vector<Phase> phases,
                   std::vector<std::string> cost_names)
    : settings_(std::move(settings)),
      phases_(std::move(phases)),
      cost_names_(std::move(cost_names)),
      entered_(phases_.size(), false),
      node_phase_(static_cast<std::size_t>(settings_.horizon) + 1, 0) {}

Result<Schedule> Schedule::make(ScheduleSettings settings, std::vector<Phase> phases,
                                std::vector<std::string> cost_names) {
  if (settings.horizon < 1) return fail(ErrorKind::invalid_argument, "horizon must be >= 1");
  if (!(settings.dt > 0.0)) return fail(ErrorKind::invalid_argument, "dt must be positive");
  if (phases.empty()) return fail(ErrorKind::config, "the task needs at least one phase");
  bool anchored = false;
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const Phase& p = phases[i];
    if (i > 0 && !(p.start > phases[i - 1].start)) {
      return fail(ErrorKind::config, "phase '" + p.name + "' starts at " + std::to_string(p.start) +
                                         " s, not after the previous phase");
    }
    if (p.costs.size() != cost_names.size()) {
      return fail(ErrorKind::invalid_argument,
                  "phase '" + p.name + "' has " + std::to_string(p.costs.size()) +
                      " cost settings for " + std::to_string(cost_names.size()) + " terms");
    }
    anchored = anchored || p.reset_anchor;
    if (p.translation != TranslationTarget::point && !anchored) {
      return fail(ErrorKind::config,
                  "phase '" + p.name +
                      "' tracks the contact-switch position but no phase up to it resets the "
                      "anchor (reset_anchor = true)");
    }
  }
  if (phases.front().start > 0.0) {
    return fail(ErrorKind::config,
                "the first phase ('" + phases.front().name + "') must start at 0 s");
  }
  return Schedule(std::move(settings), std::move(phases), std::move(cost_names));
}

Result<Schedule> Schedule::from_config(const ConfigView& task, std::span<const mpc::CostTerm> terms,
                                       int horizon, double dt) {
  std::vector<std::string> names;
  std::vector<CostSetting> base;
  for (const mpc::CostTerm& t : terms) {
    names.push_back(t.name);
    base.push_back(base_setting(t.configured));
  }

  ScheduleSettings settings;
  settings.horizon = horizon;
  settings.dt = dt;
  auto mode = task.get_choice("switch", kSwitchChoices, "whole_horizon");
  if (!mode) return std::unexpected(mode.error());
  settings.mode = *mode == "per_node" ? PhaseSwitch::per_node : PhaseSwitch::whole_horizon;
  auto target = read_vector3(task, "target", settings.target);
  if (!target) return std::unexpected(target.error());
  settings.target = *target;
  auto rpy =
      read_vector3(task, "rotation_rpy", Eigen::Vector3d(std::numbers::pi, 0.0, std::numbers::pi));
  if (!rpy) return std::unexpected(rpy.error());
  settings.rotation = rpy_to_matrix(*rpy);
  auto circle = task.optional_table("circle");
  if (!circle) return std::unexpected(circle.error());
  if (circle->has_value()) {
    const ConfigView& c = **circle;
    auto r = c.get_double("radius", settings.circle.radius, non_negative());
    auto w = c.get_double("omega", settings.circle.omega);
    auto s = c.get_double("start", settings.circle.start, non_negative());
    for (const auto* v : {&r, &w, &s}) {
      if (!*v) return std::unexpected(v->error());
    }
    settings.circle = {*r, *w, *s};
  }
  auto phase_views = task.tables("phase");
  if (!phase_views) return std::unexpected(phase_views.error());
  if (phase_views->empty()) {
    return std::unexpected(task.error("phase", "the task needs at least one [[task.phase]]"));
  }
  std::vector<Phase> phases;
  Phase current;
  current.costs = base;
  for (const ConfigView& pv : *phase_views) {
    Phase p = current;
    p.reset_anchor = false;
    auto name = pv.get_string("name");
    if (!name) return std::unexpected(name.error());
    p.name = *name;
    auto start = pv.get_double("start", non_negative());
    if (!start) return std::unexpected(start.error());
    p.start = *start;
    if (!phases.empty() && !(p.start > phases.back().start)) {
      return std::unexpected(pv.error("start", "must be after the previous phase's start (" +
                                                   std::to_string(phases.back().start) + " s)"));
    }
    auto contact = pv.get_bool("contact", p.contact);
    if (!contact) return std::unexpected(contact.error());
    p.contact = *contact;
    auto reset = pv.get_bool("reset_anchor", false);
    if (!reset) return std::unexpected(reset.error());
    p.reset_anchor = *reset;
    if (pv.has("translation")) {
      auto t = pv.get_choice("translation", kTranslationChoices);
      if (!t) return std::unexpected(t.error());
      p.translation = translation_from(*t);
    }
    if (pv.has("force_ref")) {
      auto f = pv.get_double("force_ref");
      if (!f) return std::unexpected(f.error());
      p.force = {*f, *f, p.start, p.start};
    }
    auto ramp = pv.optional_table("force_ramp");
    if (!ramp) return std::unexpected(ramp.error());
    if (ramp->has_value()) {
      const ConfigView& r = **ramp;
      auto from = r.get_double("from");
      auto to = r.get_double("to");
      auto until = r.get_double("until");
      for (const auto* v : {&from, &to, &until}) {
        if (!*v) return std::unexpected(v->error());
      }
      if (!(*until > p.start)) {
        return std::unexpected(r.error("until", "must be after the phase's start"));
      }
      p.force = {*from, *to, p.start, *until};
    }
    auto overrides = pv.optional_table("cost");
    if (!overrides) return std::unexpected(overrides.error());
    if (overrides->has_value()) {
      for (const std::string& key : (*overrides)->keys()) {
        const auto it = std::ranges::find(names, key);
        if (it == names.end()) {
          return std::unexpected(
              (*overrides)
                  ->error(key, "names no [[cost]] term '" + key + "'" + did_you_mean(key, names)));
        }
        auto ov = (*overrides)->table(key);
        if (!ov) return std::unexpected(ov.error());
        const auto i = static_cast<std::size_t>(it - names.begin());
        if (auto st = read_cost_setting(*ov, p.costs[i], terms[i].nr); !st) {
          return std::unexpected(st.error());
        }
      }
    }
    if (p.translation != TranslationTarget::point &&
        !(p.reset_anchor || std::ranges::any_of(phases, &Phase::reset_anchor))) {
      return std::unexpected(pv.error("translation",
                                      "tracks the contact-switch position but no phase up to this "
                                      "one resets the anchor (reset_anchor = true)"));
    }
    current = p;
    phases.push_back(std::move(p));
  }
  if (phases.front().start > 0.0) {
    return std::unexpected((*phase_views)[0].error("start", "the first phase must start at 0 s"));
  }
  return make(std::move(settings), std::move(phases), std::move(names));
}

std::size_t Schedule::phase_index_at(double t) const {
  std::size_t i = 0;
  while (i + 1 < phases_.size() && phases_[i + 1].start <= t + kTimeEpsilon) ++i;
  return i;
}

bool Schedule::begin_plan(double t, const Eigen::Vector3d& p_contact) {
  t_ = t;
  const int n = settings_.horizon;
  for (int k = 0; k <= n; ++k) {
    const double tk = settings_.mode == PhaseSwitch::whole_horizon ? node_time(n) : node_time(k);
    node_phase_[static_cast<std::size_t>(k)] = phase_index_at(tk);
  }
  bool reset = false;
  for (std::size_t i = 0; i <= node_phase_.back(); ++i) {
    if (entered_[i]) continue;
    entered_[i] = true;
    if (phases_[i].reset_anchor) {
      anchor_ = p_contact;
      anchor_set_ = true;
      reset = true;
    }
  }
  return reset;
}

const Phase& Schedule::phase_at_node(int k) const {
  assert(k >= 0 && k <= settings_.horizon);
  return phases_[node_phase_[static_cast<std::size_t>(k)]];
}

Eigen::Vector3d Schedule::translation_at(const Phase& phase, double t) const {
  switch (phase.translation) {
    case TranslationTarget::point: return settings_.target;
    case TranslationTarget::contact_switch: return anchor_;
    case TranslationTarget::circle: {
      const Circle& c = settings_.circle;
      const double s = std::max(t - c.start, 0.0);
      return anchor_ +
             c.radius * Eigen::Vector3d(1.0 - std::cos(c.omega * s), -std::sin(c.omega * s), 0.0);
    }
  }
  return settings_.target;
}

Eigen::Vector3d Schedule::translation_reference(int k) const {
  return translation_at(phase_at_node(k), node_time(k));
}

double Schedule::force_reference(int k) const {
  const Phase& p = phase_at_node(k);
  return p.contact ? p.force.at(node_time(k)) : 0.0;
}

const CostSetting& Schedule::cost_at_node(std::size_t i, int k) const {
  return phase_at_node(k).costs[i];
}

double Schedule::weight_at_node(std::size_t i, int k) const {
  const CostSetting& s = cost_at_node(i, k);
  if (!s.active) return 0.0;
  return k == settings_.horizon ? s.terminal_weight : s.running_weight(k);
}

std::optional<std::size_t> Schedule::cost_index(std::string_view name) const {
  const auto it = std::ranges::find(cost_names_, name);
  if (it == cost_names_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - cost_names_.begin());
}

}  // namespace ffmpc::tasks
