#include "ffmpc/mpc/constraints.hpp"

#include <limits>
#include <string>

#include "ffmpc/multibody/robot_setup.hpp"

namespace ffmpc::mpc {

Result<ocp::NodeConstraints> read_constraints(const ConfigView& controller,
                                              const Formulation& formulation) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  auto table = controller.optional_table("constraints");
  if (!table) return std::unexpected(table.error());
  ocp::NodeConstraints out;
  if (!*table) return out;
  const ConfigView& c = **table;
  const ocp::SignalLayout& layout = formulation.dynamics()->signal_layout();
  const multibody::Model& model = formulation.model();

  auto torque = c.get_bool("torque", false);
  if (!torque) return std::unexpected(torque.error());
  auto limit = multibody::read_torque_limit(c, model);
  if (!limit) return std::unexpected(limit.error());
  if (*torque) {
    const Eigen::VectorXd& upper = *limit;
    for (const ocp::Signal s : {ocp::Signal::tau, ocp::Signal::w}) {
      if (layout.has(s) && layout[s].dim == upper.size()) out.bounds.push_back({s, -upper, upper});
    }
    if (out.bounds.empty()) {
      return std::unexpected(
          c.error("torque", "the '" + std::string(formulation.name()) +
                                "' formulation has no joint torque in its state or control"));
    }
  }

  auto normal = c.get_bool("normal_force", false);
  if (!normal) return std::unexpected(normal.error());
  auto normal_min = c.get_double("normal_force_min", 0.0);
  if (!normal_min) return std::unexpected(normal_min.error());
  if (*normal) {
    const ocp::SignalShape& s = layout[ocp::Signal::lambda];
    if (s.structure != ocp::SignalStructure::selection || s.dim == 0) {
      return std::unexpected(
          c.error("normal_force", "needs a formulation with the contact force in its state; '" +
                                      std::string(formulation.name()) + "' has none"));
    }
    ocp::SignalBound b{ocp::Signal::lambda, Eigen::VectorXd::Constant(s.dim, -inf),
                       Eigen::VectorXd::Constant(s.dim, inf)};
    for (int i = 0; i < s.dim; ++i) {
      if (layout.contact.axes[static_cast<std::size_t>(i)] == 2) b.lower[i] = *normal_min;
    }
    out.bounds.push_back(std::move(b));
  }

  auto mu = c.get_double("friction_cone", 0.0, non_negative());
  if (!mu) return std::unexpected(mu.error());
  if (*mu > 0.0) out.friction_cone = ocp::FrictionCone{*mu};

  if (Status ok = out.check(layout); !ok) {
    return std::unexpected(
        c.locate(std::move(ok.error()), out.friction_cone ? "friction_cone" : "torque"));
  }
  return out;
}

}  // namespace ffmpc::mpc
