#pragma once
// Numerical differentiation: the step of a central difference, shared by the numerical
// derivatives of calc-only pieces (a contact model or a cost term without calc_diff) and the
// derivative checker (ffmpc/testing/derivatives.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

namespace ffmpc::ocp {

// cbrt(machine epsilon) * max(1, |x|): it balances the truncation error (h²) and the rounding
// error (eps / h) of (f(x + h) - f(x - h)) / 2h, chosen per entry from its own magnitude.
[[nodiscard]] inline double central_difference_step(double x) {
  static const double base = std::cbrt(std::numeric_limits<double>::epsilon());
  return base * std::max(1.0, std::abs(x));
}

}  // namespace ffmpc::ocp
