#include "schedule.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>

#include "tracking.hpp"

namespace ffmpc::tasks {
namespace {

// Node times are sums of plant periods: a phase starting at 1.0 s must begin at the plan whose
// t + N dt is 1.0 up to round-off.
constexpr double kTimeEpsilon = 1e-9;

struct ForceRampKeys {
  double from = 0.0, to = 0.0, until = 0.0;
  static void declare(Declaration<ForceRampKeys>& d) {
    d.key("from", &ForceRampKeys::from).required().unit("N").doc("the force at the phase's start");
    d.key("to", &ForceRampKeys::to).required().unit("N").doc("the force from `until` on");
    d.key("until", &ForceRampKeys::until).required().unit("s").doc("the end of the ramp");
  }
};

// A phase's override of one term's settings; what it leaves out stays as the previous phase's.
struct PhaseCostKeys {
  std::optional<bool> active;
  std::optional<double> weight, terminal_weight;
  std::optional<Eigen::VectorXd> axes_weights;
  std::optional<ocp::NodeGain> node_gain;
  static void declare(Declaration<PhaseCostKeys>& d) {
    d.key("active", &PhaseCostKeys::active).doc("whether the term counts");
    d.key("weight", &PhaseCostKeys::weight)
        .bounds(non_negative())
        .doc("running weight; drops the node gain unless node_gain is given again");
    d.key("terminal_weight", &PhaseCostKeys::terminal_weight)
        .bounds(non_negative())
        .doc("terminal weight");
    d.key("axes_weights", &PhaseCostKeys::axes_weights)
        .bounds(non_negative())
        .doc("one per residual entry");
    d.key("node_gain", &PhaseCostKeys::node_gain).doc("as the [[cost]] key");
  }
};

struct PhaseKeys {
  std::string name;
  double start = 0.0;
  std::optional<bool> contact;
  bool reset_anchor = false;
  std::optional<std::string> translation;
  std::optional<double> force_ref;
  std::optional<ForceRampKeys> force_ramp;
  std::map<std::string, PhaseCostKeys> cost;
  static void declare(Declaration<PhaseKeys>& d) {
    d.key("name", &PhaseKeys::name).required().doc("the phase's name (in messages)");
    d.key("start", &PhaseKeys::start)
        .required()
        .bounds(non_negative())
        .unit("s")
        .doc("its start: the first at 0, each after the previous");
    d.key("contact", &PhaseKeys::contact)
        .doc("whether the nodes are in contact; absent: as the previous phase (first: false)");
    d.key("reset_anchor", &PhaseKeys::reset_anchor)
        .doc("on entry, the anchor and p_s become the contact frame's position");
    d.key("translation", &PhaseKeys::translation)
        .choices({"target", "contact_switch", "circle"})
        .doc("what the translation term tracks; absent: as the previous phase (first: target)");
    d.key("force_ref", &PhaseKeys::force_ref).unit("N").doc("a constant normal-force reference");
    d.key("force_ramp", &PhaseKeys::force_ramp).doc("a linear normal-force ramp from the start");
    d.key("cost", &PhaseKeys::cost).doc("overrides of the [[cost]] terms' settings, by name");
  }
};

struct PolishingKeys {
  std::string switch_mode = "whole_horizon";
  Eigen::Vector3d target = ScheduleSettings{}.target;
  Eigen::Vector3d rotation_rpy = tool_down_rpy;
  std::optional<Circle> circle;
  std::vector<PhaseKeys> phases;
  static void declare(Declaration<PolishingKeys>& d) {
    d.key("switch", &PolishingKeys::switch_mode)
        .choices({"whole_horizon", "per_node"})
        .doc("a phase starts on the whole horizon once t + N dt reaches it, or node by node");
    d.key("target", &PolishingKeys::target).unit("m").doc("the point reached first, world axes");
    d.key("rotation_rpy", &PolishingKeys::rotation_rpy)
        .unit("rad")
        .doc("the tool orientation held (roll, pitch, yaw); default: pointing down");
    d.key("circle", &PolishingKeys::circle).doc("the circle drawn in the phases that track it");
    d.key("phase", &PolishingKeys::phases).doc("the phases, in time order (at least one)");
  }
};

// Applies a phase's override of a term over `setting`; `nr` is the term's number of axes weights.
Status apply_cost_setting(const ConfigView& view, const PhaseCostKeys& k, CostSetting& setting,
                          Eigen::Index nr) {
  if (k.active) setting.active = *k.active;
  if (k.weight) {
    setting.weight = *k.weight;
    setting.node_gain.reset();
  }
  if (k.terminal_weight) setting.terminal_weight = *k.terminal_weight;
  if (k.axes_weights) {
    if (k.axes_weights->size() != nr) {
      return std::unexpected(
          view.error("axes_weights", "needs " + std::to_string(nr) +
                                         " values (the term's residual size), "
                                         "got " +
                                         std::to_string(k.axes_weights->size())));
    }
    setting.axes_weights = *k.axes_weights;
  }
  if (k.node_gain) setting.node_gain = *k.node_gain;
  return {};
}

// A term's setting before any phase: its [[cost]] table's.
CostSetting base_setting(const ocp::CostTermSettings& c) {
  return {c.active, c.weight, c.terminal_weight.value_or(c.weight), c.axes_weights, c.node_gain};
}

TranslationTarget translation_from(std::string_view s) {
  if (s == "contact_switch") return TranslationTarget::contact_switch;
  if (s == "circle") return TranslationTarget::circle;
  return TranslationTarget::point;
}

}  // namespace

void Circle::declare(Declaration<Circle>& d) {
  d.key("radius", &Circle::radius).bounds(non_negative()).unit("m").doc("R");
  d.key("omega", &Circle::omega).unit("rad/s").doc("w, its angular rate");
  d.key("start", &Circle::start).bounds(non_negative()).unit("s").doc("t_c, when it starts");
}

KeyList Schedule::keys() {
  return ffmpc::keys<PolishingKeys>();
}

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

  const PolishingKeys config = FFMPC_TRY(parse<PolishingKeys>(task));
  ScheduleSettings settings;
  settings.horizon = horizon;
  settings.dt = dt;
  settings.mode =
      config.switch_mode == "per_node" ? PhaseSwitch::per_node : PhaseSwitch::whole_horizon;
  settings.target = config.target;
  settings.rotation = rpy_to_matrix(config.rotation_rpy);
  if (config.circle) settings.circle = *config.circle;
  const std::vector<ConfigView> phase_views = FFMPC_TRY(task.tables("phase"));
  if (config.phases.empty()) {
    return std::unexpected(task.error("phase", "the task needs at least one [[task.phase]]"));
  }
  std::vector<Phase> phases;
  Phase current;
  current.costs = base;
  for (std::size_t i = 0; i < config.phases.size(); ++i) {
    const PhaseKeys& k = config.phases[i];
    const ConfigView& pv = phase_views[i];
    Phase p = current;
    p.name = k.name;
    p.start = k.start;
    if (!phases.empty() && !(p.start > phases.back().start)) {
      return std::unexpected(pv.error("start", "must be after the previous phase's start (" +
                                                   std::to_string(phases.back().start) + " s)"));
    }
    if (k.contact) p.contact = *k.contact;
    p.reset_anchor = k.reset_anchor;
    if (k.translation) p.translation = translation_from(*k.translation);
    if (k.force_ref) p.force = {*k.force_ref, *k.force_ref, p.start, p.start};
    if (k.force_ramp) {
      if (!(k.force_ramp->until > p.start)) {
        return std::unexpected(
            FFMPC_TRY(pv.table("force_ramp")).error("until", "must be after the phase's start"));
      }
      p.force = {k.force_ramp->from, k.force_ramp->to, p.start, k.force_ramp->until};
    }
    if (!k.cost.empty()) {
      const ConfigView overrides = FFMPC_TRY(pv.table("cost"));
      for (const auto& [name, override] : k.cost) {
        const auto it = std::ranges::find(names, name);
        if (it == names.end()) {
          return std::unexpected(overrides.error(
              name, "names no [[cost]] term '" + name + "'" + did_you_mean(name, names)));
        }
        const auto t = static_cast<std::size_t>(it - names.begin());
        FFMPC_TRY(apply_cost_setting(FFMPC_TRY(overrides.table(name)), override, p.costs[t],
                                     terms[t].nr));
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
    return std::unexpected(phase_views[0].error("start", "the first phase must start at 0 s"));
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
