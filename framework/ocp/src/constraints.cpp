#include "ffmpc/ocp/constraints.hpp"

#include <cmath>
#include <string>

namespace ffmpc::ocp {

Status NodeConstraints::check(const SignalLayout& layout) const {
  for (const SignalBound& b : bounds) {
    const std::string name = to_string(b.signal);
    if (!layout.has(b.signal) || layout[b.signal].structure != SignalStructure::selection) {
      return fail(ErrorKind::config,
                  "a bound on the signal '" + name +
                      "' needs it to be a block of the state or the control; "
                      "this formulation has it " +
                      (layout.has(b.signal) ? "as a function of (x, u)" : "absent"));
    }
    const int dim = layout[b.signal].dim;
    if (b.lower.size() != dim || b.upper.size() != dim) {
      return fail(ErrorKind::config, "the bound on the signal '" + name + "' has " +
                                         std::to_string(b.lower.size()) + " lower and " +
                                         std::to_string(b.upper.size()) +
                                         " upper values; the signal has " + std::to_string(dim));
    }
    for (int i = 0; i < dim; ++i) {
      if (std::isnan(b.lower[i]) || std::isnan(b.upper[i]) || b.lower[i] > b.upper[i]) {
        return fail(ErrorKind::config, "the bound on the signal '" + name + "' component " +
                                           std::to_string(i) + " has lower " +
                                           std::to_string(b.lower[i]) + " > upper " +
                                           std::to_string(b.upper[i]));
      }
    }
  }
  if (friction_cone) {
    const SignalShape& s = layout[Signal::lambda];
    if (s.structure != SignalStructure::selection || s.dim != 3 || s.offset >= layout.ndx) {
      return fail(ErrorKind::config,
                  "a friction cone needs the contact force to be a 3D block of the state "
                  "(force_feedback with contact axes \"xyz\")");
    }
    if (!(friction_cone->mu > 0.0) || !std::isfinite(friction_cone->mu)) {
      return fail(ErrorKind::config, "the friction cone's coefficient must be positive and finite");
    }
  }
  return {};
}

}  // namespace ffmpc::ocp
