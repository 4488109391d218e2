#include "ffmpc/ocp/standard_costs.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <string>

#include "ffmpc/ocp/costs/frame_costs.hpp"
#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/costs/static_torque_regularisation.hpp"

namespace ffmpc::ocp {

namespace {

using CostResult = Result<std::unique_ptr<Cost>>;

// The keys of the signal terms with a reference: one value per entry of the signal.
struct SignalReference {
  std::optional<Eigen::VectorXd> reference;
  static void declare(Declaration<SignalReference>& d) {
    d.key("reference", &SignalReference::reference)
        .doc(
            "the reference, one value per entry of the signal (joint_configuration: default q0; "
            "contact_force: default 0)");
  }
};

struct FrameTranslationKeys {
  std::string frame = "local_world_aligned";
  std::optional<Eigen::Vector3d> reference;
  static void declare(Declaration<FrameTranslationKeys>& d) {
    d.key("frame", &FrameTranslationKeys::frame)
        .choices({"local_world_aligned", "world"})
        .doc("axes of the residual (both are world axes for a position)");
    d.key("reference", &FrameTranslationKeys::reference)
        .unit("m")
        .doc("end-effector position reference, world axes (a task usually sets it)");
  }
};

struct FrameRotationKeys {
  std::optional<Eigen::Vector3d> reference_rpy;
  static void declare(Declaration<FrameRotationKeys>& d) {
    d.key("reference_rpy", &FrameRotationKeys::reference_rpy)
        .unit("rad")
        .doc("orientation reference as roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)");
  }
};

struct FrameVelocityKeys {
  std::string frame = "local_world_aligned";
  std::optional<Eigen::Matrix<double, 6, 1>> reference;
  static void declare(Declaration<FrameVelocityKeys>& d) {
    d.key("frame", &FrameVelocityKeys::frame)
        .choices({"local_world_aligned", "world"})
        .doc("axes of the spatial velocity residual");
    d.key("reference", &FrameVelocityKeys::reference)
        .doc("spatial velocity reference (linear, angular)");
  }
};

CostResult signal_term(const ConfigView& t, Signal s, const CostContext& c, bool has_reference,
                       const Eigen::VectorXd* default_reference) {
  const int dim = c.layout[s].dim;
  auto cost = std::make_unique<SignalRegularisation>(s, dim);
  FFMPC_TRY(cost->check(c.layout));
  if (!has_reference) return cost;
  const SignalReference keys = FFMPC_TRY(parse<SignalReference>(t));
  if (keys.reference && keys.reference->size() != dim) {
    return std::unexpected(t.error("reference", "needs " + std::to_string(dim) + " values, got " +
                                                    std::to_string(keys.reference->size())));
  }
  if (keys.reference) {
    cost->set_reference(*keys.reference);
  } else if (default_reference != nullptr && default_reference->size() == dim) {
    cost->set_reference(*default_reference);
  }
  return cost;
}

}  // namespace

void register_standard_costs(plugin::Registry& registry) {
  const KeyList reference = keys<SignalReference>();
  registry.add<Cost>(
      "joint_configuration",
      [](const ConfigView& t, const CostContext& c) {
        return signal_term(t, Signal::q, c, true, &c.q0);
      },
      reference);
  registry.add<Cost>("joint_velocity", [](const ConfigView& t, const CostContext& c) {
    return signal_term(t, Signal::v, c, false, nullptr);
  });
  registry.add<Cost>(
      "contact_force",
      [](const ConfigView& t, const CostContext& c) {
        return signal_term(t, Signal::lambda, c, true, nullptr);
      },
      reference);
  registry.add<Cost>("contact_force_rate", [](const ConfigView& t, const CostContext& c) {
    return signal_term(t, Signal::lambda_rate, c, false, nullptr);
  });
  registry.add<Cost>("torque_regularisation", [](const ConfigView&, const CostContext& c) {
    return CostResult(std::make_unique<StaticTorqueRegularisation>(c.model, Signal::tau));
  });
  registry.add<Cost>("control_regularisation", [](const ConfigView&, const CostContext& c) {
    return CostResult(std::make_unique<StaticTorqueRegularisation>(c.model, Signal::w));
  });
  registry.add<Cost>(
      "ee_translation",
      [](const ConfigView& t, const CostContext& c) -> CostResult {
        const auto keys = FFMPC_TRY(parse<FrameTranslationKeys>(t));
        auto cost = std::make_unique<FrameTranslation>(c.end_effector);
        if (keys.reference) cost->set_reference(*keys.reference);
        return cost;
      },
      ffmpc::keys<FrameTranslationKeys>());
  registry.add<Cost>(
      "ee_orientation",
      [](const ConfigView& t, const CostContext& c) -> CostResult {
        const auto keys = FFMPC_TRY(parse<FrameRotationKeys>(t));
        auto cost = std::make_unique<FrameRotation>(c.end_effector);
        if (keys.reference_rpy) {
          const Eigen::Vector3d a = *keys.reference_rpy;
          // R = Rz(yaw) Ry(pitch) Rx(roll).
          const Eigen::Matrix3d R = (Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()))
                                        .toRotationMatrix();
          cost->set_rotation_reference(R);
        }
        return cost;
      },
      ffmpc::keys<FrameRotationKeys>());
  registry.add<Cost>(
      "ee_velocity",
      [](const ConfigView& t, const CostContext& c) -> CostResult {
        const auto keys = FFMPC_TRY(parse<FrameVelocityKeys>(t));
        const auto frame = keys.frame == "world" ? multibody::ReferenceFrame::world
                                                 : multibody::ReferenceFrame::local_world_aligned;
        auto cost = std::make_unique<FrameVelocity>(c.end_effector, frame);
        if (keys.reference) cost->set_reference(*keys.reference);
        return cost;
      },
      ffmpc::keys<FrameVelocityKeys>());
}

double NodeGain::at(int k) const {
  return std::min(slope * k, cap);
}

double CostTermSettings::running_weight(int k) const {
  return node_gain ? weight * node_gain->at(k) : weight;
}

void NodeGain::declare(Declaration<NodeGain>& d) {
  d.key("slope", &NodeGain::slope).required().bounds(non_negative()).doc("gain per node");
  d.key("cap", &NodeGain::cap).required().bounds(non_negative()).doc("largest gain");
}

void CostTermSettings::declare(Declaration<CostTermSettings>& d) {
  d.key("type", &CostTermSettings::type)
      .required()
      .doc("the cost term: a registry entry of kind cost");
  d.key("name", &CostTermSettings::name)
      .doc("the term's name, unique in the problem (tasks use it); default: its type");
  d.key("active", &CostTermSettings::active).doc("whether the term counts at first");
  d.key("weight", &CostTermSettings::weight)
      .required()
      .bounds(non_negative())
      .doc("weight c on the running nodes (times Δt)");
  d.key("terminal_weight", &CostTermSettings::terminal_weight)
      .bounds(non_negative())
      .doc("weight on the terminal node; absent: not on the terminal node");
  d.key("axes_weights", &CostTermSettings::axes_weights)
      .bounds(non_negative())
      .doc("one weight per residual entry; absent: ones");
  d.key("node_gain", &CostTermSettings::node_gain)
      .doc("running weight at node k: weight * min(slope * k, cap)");
  d.check([](const ConfigView&, CostTermSettings& s) -> Status {
    if (s.name.empty()) s.name = s.type;
    return {};
  });
}

Result<CostTermSettings> read_cost_term_settings(const ConfigView& table) {
  return parse<CostTermSettings>(table);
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
