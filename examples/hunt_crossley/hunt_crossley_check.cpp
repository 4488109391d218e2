// Checks the Hunt-Crossley plugin inside the installed force_feedback formulation: F_x, F_u and
// the force-rate Jacobian against central finite differences (relative error < 1e-6), 1D and 3D,
// penetrating and at the smoothed edge δ ≈ 0. Usage: hunt_crossley_check <iiwa urdf> <folder>...
// (the folders hold ffmpc_plugin_force_feedback.so and ffmpc_plugin_hunt_crossley.so).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/multibody/multibody.hpp"
#include "ffmpc/plugin/loader.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

int check(const ffmpc::mpc::Formulation& f, double depth, const char* label) {
  const auto& dyn = *f.dynamics();
  const int ndx = dyn.ndx(), nu = dyn.nu();
  VectorXd x = VectorXd::Zero(dyn.nx()), u = VectorXd::Zero(nu);
  x.head(6) << 0.0, 1.0471975511965976, 0.0, -1.1344640137963142, 0.2, 0.7853981633974483;
  x.segment(6, 6) << 0.1, -0.05, 0.02, 0.08, -0.1, 0.05;
  x.tail(dyn.nx() - 12).setConstant(30.0);
  auto data = f.make_data();
  f.initial_control(*data, x, ffmpc::ocp::ContactMode{true, {}}, Eigen::Vector3d::Zero(), u);
  // The anchor (table surface point) `depth` above the contact point: penetration δ = depth.
  const ffmpc::ocp::ContactMode mode{true,
                                     f.contact_position(*data, x) + Eigen::Vector3d(0, 0, depth)};
  auto d = dyn.make_data(), dp = dyn.make_data(), dm = dyn.make_data();
  dyn.calc(*d, mode, x, u);
  dyn.calc_diff(*d, mode, x, u);
  const auto rate = ffmpc::ocp::Signal::lambda_rate;
  MatrixXd Fx(ndx, ndx), Fu(ndx, nu), Dr(dyn.signal_layout()[rate].dim, ndx + nu);
  const double h = 1e-6;
  for (int j = 0; j < ndx + nu; ++j) {
    VectorXd xp = x, xm = x, up = u, um = u;
    (j < ndx ? xp[j] : up[j - ndx]) += h;
    (j < ndx ? xm[j] : um[j - ndx]) -= h;
    dyn.calc(*dp, mode, xp, up);
    dyn.calc(*dm, mode, xm, um);
    const VectorXd col = (dp->xnext - dm->xnext) / (2 * h);
    if (j < ndx) {
      Fx.col(j) = col;
    } else {
      Fu.col(j - ndx) = col;
    }
    Dr.col(j) = (dp->signals.value(rate) - dm->signals.value(rate)) / (2 * h);
  }
  const double ex = rel_error(d->Fx, Fx), eu = rel_error(d->Fu, Fu);
  const double er = rel_error(d->signals.jacobian(rate), Dr);
  const bool ok = ex < 1e-6 && eu < 1e-6 && er < 1e-6 && Dr.cwiseAbs().maxCoeff() > 1e-3;
  std::printf("%s %s: rate %.3g, rel. errors Fx %.2e Fu %.2e d(rate) %.2e\n", ok ? "ok  " : "FAIL",
              label, d->signals.value(rate).norm(), ex, eu, er);
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: hunt_crossley_check <iiwa urdf> <plugin folder>...\n");
    return 2;
  }
  auto model = ffmpc::multibody::load_urdf(argv[1], {{"A7", 0.0}});
  if (!model) {
    std::fprintf(stderr, "%s\n", model.error().to_string().c_str());
    return 2;
  }
  auto shared = std::make_shared<const ffmpc::multibody::Model>(std::move(*model));
  ffmpc::plugin::Registry registry;
  std::vector<ffmpc::plugin::SearchDirectory> path;
  for (int i = 2; i < argc; ++i) path.push_back({argv[i], "argument"});
  const auto plugins = ffmpc::plugin::load_plugins(path, registry);
  if (auto s = ffmpc::plugin::first_error(plugins); !s) {
    std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
    return 2;
  }
  int failures = 0;
  struct Case {
    const char* axes;
    const char* smoothing;
    double depth;
    const char* label;
  };
  // At the edge the finite differences need steps well below the smoothing length.
  for (const Case c : {Case{"z", "1e-4", 0.004, "z, penetrating 4 mm"},
                       Case{"xyz", "1e-4", 0.004, "xyz, penetrating 4 mm"},
                       Case{"z", "5e-3", 0.0, "z, at the smoothed edge (delta = 0)"},
                       Case{"xyz", "5e-3", 0.0, "xyz, at the smoothed edge (delta = 0)"}}) {
    const std::string toml = std::string("[controller.contact]\nmodel = \"hunt_crossley\"\n") +
                             "axes = \"" + c.axes + "\"\nstiffness = [2e4]\ndamping = [50.0]\n" +
                             "exponent = 1.5\nsmoothing = " + c.smoothing + "\n";
    auto config = ffmpc::Config::parse(toml, "hunt_crossley.toml");
    auto controller = config->root().table("controller");
    ffmpc::mpc::FormulationContext context{shared, *shared->frame_id("contact"), 0.003, 500.0,
                                           std::cref(registry)};
    auto f = registry.create<ffmpc::mpc::Formulation>("force_feedback", context, *controller);
    if (!f) {
      std::fprintf(stderr, "%s\n", f.error().to_string().c_str());
      return 2;
    }
    if (auto unknown = config->check_unknown_keys(); !unknown) {
      std::fprintf(stderr, "%s\n", unknown.error().to_string().c_str());
      return 2;
    }
    failures += check(**f, c.depth, c.label);
  }
  return failures == 0 ? 0 : 1;
}
