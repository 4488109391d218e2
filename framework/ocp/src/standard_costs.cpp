#include "ffmpc/ocp/standard_costs.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <string>

#include "ffmpc/ocp/costs/frame_costs.hpp"
#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/costs/static_torque_regularisation.hpp"

namespace ffmpc::ocp {

namespace {

using CostResult = Result<std::unique_ptr<Cost>>;

// An optional fixed-size vector key.
Result<std::optional<Eigen::VectorXd>> optional_vector(const ConfigView& t, std::string_view key,
                                                       int size) {
  if (!t.has(key)) return std::optional<Eigen::VectorXd>();
  auto values = t.get_doubles(key);
  if (!values) return std::unexpected(std::move(values.error()));
  if (static_cast<int>(values->size()) != size) {
    return std::unexpected(t.error(
        key, "needs " + std::to_string(size) + " values, got " + std::to_string(values->size())));
  }
  return std::optional<Eigen::VectorXd>(
      Eigen::Map<const Eigen::VectorXd>(values->data(), static_cast<Eigen::Index>(size)));
}

CostResult signal_term(const ConfigView& t, Signal s, const CostContext& c, bool has_reference,
                       const Eigen::VectorXd* default_reference) {
  const int dim = c.layout[s].dim;
  auto cost = std::make_unique<SignalRegularisation>(s, dim);
  if (Status ok = cost->check(c.layout); !ok) return std::unexpected(std::move(ok.error()));
  if (has_reference) {
    auto ref = optional_vector(t, "reference", dim);
    if (!ref) return std::unexpected(std::move(ref.error()));
    if (*ref) {
      cost->set_reference(**ref);
    } else if (default_reference != nullptr && default_reference->size() == dim) {
      cost->set_reference(*default_reference);
    }
  }
  return cost;
}

Result<multibody::ReferenceFrame> read_frame(const ConfigView& t, bool world_means_world) {
  static constexpr std::array<std::string_view, 2> choices = {"local_world_aligned", "world"};
  auto frame = t.get_choice("frame", choices, "local_world_aligned");
  if (!frame) return std::unexpected(std::move(frame.error()));
  if (*frame == "world" && world_means_world) return multibody::ReferenceFrame::world;
  return multibody::ReferenceFrame::local_world_aligned;
}

}  // namespace

void register_standard_costs(plugin::Registry& registry) {
  registry.add<Cost>("joint_configuration", [](const ConfigView& t, const CostContext& c) {
    return signal_term(t, Signal::q, c, true, &c.q0);
  });
  registry.add<Cost>("joint_velocity", [](const ConfigView& t, const CostContext& c) {
    return signal_term(t, Signal::v, c, false, nullptr);
  });
  registry.add<Cost>("contact_force", [](const ConfigView& t, const CostContext& c) {
    return signal_term(t, Signal::lambda, c, true, nullptr);
  });
  registry.add<Cost>("contact_force_rate", [](const ConfigView& t, const CostContext& c) {
    return signal_term(t, Signal::lambda_rate, c, false, nullptr);
  });
  registry.add<Cost>("torque_regularisation", [](const ConfigView&, const CostContext& c) {
    return CostResult(std::make_unique<StaticTorqueRegularisation>(c.model, Signal::tau));
  });
  registry.add<Cost>("control_regularisation", [](const ConfigView&, const CostContext& c) {
    return CostResult(std::make_unique<StaticTorqueRegularisation>(c.model, Signal::w));
  });
  registry.add<Cost>("ee_translation", [](const ConfigView& t, const CostContext& c) -> CostResult {
    if (auto frame = read_frame(t, false); !frame) return std::unexpected(std::move(frame.error()));
    auto cost = std::make_unique<FrameTranslation>(c.end_effector);
    auto ref = optional_vector(t, "reference", 3);
    if (!ref) return std::unexpected(std::move(ref.error()));
    if (*ref) cost->set_reference(**ref);
    return cost;
  });
  registry.add<Cost>("ee_orientation", [](const ConfigView& t, const CostContext& c) -> CostResult {
    auto cost = std::make_unique<FrameRotation>(c.end_effector);
    auto rpy = optional_vector(t, "reference_rpy", 3);
    if (!rpy) return std::unexpected(std::move(rpy.error()));
    if (*rpy) {
      const Eigen::Vector3d a = **rpy;
      // R = Rz(yaw) Ry(pitch) Rx(roll).
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      cost->set_rotation_reference(R);
    }
    return cost;
  });
  registry.add<Cost>("ee_velocity", [](const ConfigView& t, const CostContext& c) -> CostResult {
    auto frame = read_frame(t, true);
    if (!frame) return std::unexpected(std::move(frame.error()));
    auto cost = std::make_unique<FrameVelocity>(c.end_effector, *frame);
    auto ref = optional_vector(t, "reference", 6);
    if (!ref) return std::unexpected(std::move(ref.error()));
    if (*ref) cost->set_reference(**ref);
    return cost;
  });
}

double NodeGain::at(int k) const {
  return std::min(slope * k, cap);
}

double CostTermSettings::running_weight(int k) const {
  return node_gain ? weight * node_gain->at(k) : weight;
}

Result<CostTermSettings> read_cost_term_settings(const ConfigView& table) {
  CostTermSettings s;
  auto type = table.get_string("type");
  if (!type) return std::unexpected(std::move(type.error()));
  s.type = std::move(*type);
  auto name = table.get_string("name", s.type);
  if (!name) return std::unexpected(std::move(name.error()));
  s.name = std::move(*name);
  auto active = table.get_bool("active", true);
  if (!active) return std::unexpected(std::move(active.error()));
  s.active = *active;
  auto weight = table.get_double("weight", non_negative());
  if (!weight) return std::unexpected(std::move(weight.error()));
  s.weight = *weight;
  if (table.has("terminal_weight")) {
    auto w = table.get_double("terminal_weight", non_negative());
    if (!w) return std::unexpected(std::move(w.error()));
    s.terminal_weight = *w;
  }
  if (table.has("axes_weights")) {
    auto w = table.get_doubles("axes_weights", non_negative());
    if (!w) return std::unexpected(std::move(w.error()));
    s.axes_weights = Eigen::Map<const Eigen::VectorXd>(w->data(), std::ssize(*w));
  }
  auto node_gain = table.optional_table("node_gain");
  if (!node_gain) return std::unexpected(std::move(node_gain.error()));
  if (*node_gain) {
    auto slope = (*node_gain)->get_double("slope", non_negative());
    if (!slope) return std::unexpected(std::move(slope.error()));
    auto cap = (*node_gain)->get_double("cap", non_negative());
    if (!cap) return std::unexpected(std::move(cap.error()));
    s.node_gain = NodeGain{*slope, *cap};
  }
  return s;
}

Result<CostTermSettings> add_configured_cost(Problem& problem, const ConfigView& table,
                                             const plugin::Registry& registry,
                                             const CostContext& context) {
  auto settings = read_cost_term_settings(table);
  if (!settings) return std::unexpected(std::move(settings.error()));
  const CostTermSettings& s = *settings;
  auto made = registry.create<Cost>(s.type, table, context);
  if (!made) return std::unexpected(table.locate(std::move(made.error()), "type"));
  std::unique_ptr<Cost> cost = std::move(*made);
  if (Status ok = cost->check(context.layout); !ok) {
    return std::unexpected(table.locate(std::move(ok.error()), "type"));
  }
  if (s.axes_weights.size() != 0) {
    if (s.axes_weights.size() != cost->nr()) {
      return std::unexpected(
          table.error("axes_weights", "needs " + std::to_string(cost->nr()) + " values, got " +
                                          std::to_string(s.axes_weights.size())));
    }
    cost->set_axes_weights(s.axes_weights);
  }
  cost->set_active(s.active);

  auto add = [&](Action& action, double w) -> Status {
    std::unique_ptr<Cost> copy = cost->clone();
    copy->set_weight(w);
    auto added = action.add_cost(s.name, std::move(copy));
    if (!added) return std::unexpected(table.locate(std::move(added.error()), "name"));
    return {};
  };
  for (int k = 0; k < problem.horizon(); ++k) {
    if (Status ok = add(problem.running(k), s.running_weight(k)); !ok) {
      return std::unexpected(std::move(ok.error()));
    }
  }
  if (s.terminal_weight) {
    if (Status ok = add(problem.terminal(), *s.terminal_weight); !ok) {
      return std::unexpected(std::move(ok.error()));
    }
  }
  return settings;
}

}  // namespace ffmpc::ocp
