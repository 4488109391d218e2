#include "ffmpc/testing/derivatives.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "ffmpc/ocp/numdiff.hpp"

namespace ffmpc::testing {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// z = (x, u) of a node, and back.
VectorXd join(const VectorXd& x, const VectorXd& u) {
  VectorXd z(x.size() + u.size());
  z << x, u;
  return z;
}

}  // namespace

void DerivativeReport::compare(std::string_view block,
                               const Eigen::Ref<const Eigen::MatrixXd>& analytic,
                               const Eigen::Ref<const Eigen::MatrixXd>& numeric, int point) {
  BlockError e;
  e.block = std::string(block);
  e.point = point;
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    e.error = std::numeric_limits<double>::infinity();
  } else if (analytic.size() > 0) {
    const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
    const double worst = (analytic - numeric).cwiseAbs().maxCoeff(&e.row, &e.col);
    e.error = std::isfinite(worst) ? worst / scale : std::numeric_limits<double>::infinity();
    e.analytic = analytic(e.row, e.col);
    e.numeric = numeric(e.row, e.col);
  }
  const auto same = std::find_if(blocks_.begin(), blocks_.end(),
                                 [&](const BlockError& b) { return b.block == e.block; });
  if (same == blocks_.end()) {
    blocks_.push_back(std::move(e));
  } else if (!(e.error <= same->error)) {
    *same = std::move(e);
  }
}

void DerivativeReport::append(const DerivativeReport& other, std::string_view prefix) {
  for (BlockError b : other.blocks_) {
    b.block = fmt::format("{}{}", prefix, b.block);
    blocks_.push_back(std::move(b));
  }
}

std::vector<BlockError> DerivativeReport::over(double tolerance) const {
  std::vector<BlockError> out;
  for (const BlockError& b : blocks_) {
    if (!(b.error <= tolerance)) out.push_back(b);
  }
  return out;
}

std::string DerivativeReport::to_string(double tolerance) const {
  std::string out;
  for (const BlockError& b : blocks_) {
    const bool ok = b.error <= tolerance;
    out += fmt::format("{} {}: error {:.2e} at entry ({}, {}) of point {}", ok ? "ok  " : "FAIL",
                       b.block, b.error, b.row, b.col, b.point);
    if (!ok) {
      out += fmt::format(": analytic {:.9g}, central differences {:.9g} (tolerance {:.1e})",
                         b.analytic, b.numeric, tolerance);
    }
    out += '\n';
  }
  return out;
}

MatrixXd central_jacobian(const VectorFunction& f, const VectorXd& x, Eigen::Index m) {
  MatrixXd J(m, x.size());
  VectorXd xp = x;
  VectorXd fp(m);
  VectorXd fm(m);
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = ocp::central_difference_step(x[j]);
    xp[j] = x[j] + h;
    f(xp, fp);
    xp[j] = x[j] - h;
    f(xp, fm);
    xp[j] = x[j];
    J.col(j) = (fp - fm) / (2.0 * h);
  }
  return J;
}

std::vector<NodePoint> random_points(const VectorXd& x0, const VectorXd& u0,
                                     std::span<const ocp::ContactMode> modes,
                                     const PointOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto around = [&](const VectorXd& c) {
    VectorXd v = c;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      v[i] += options.spread * std::max(1.0, std::abs(c[i])) * unit(rng);
    }
    return v;
  };
  std::vector<NodePoint> out;
  for (const ocp::ContactMode& mode : modes) {
    for (int i = 0; i < options.count; ++i) out.push_back({around(x0), around(u0), mode});
  }
  return out;
}

DerivativeReport check_dynamics(const ocp::Dynamics& dynamics, std::span<const NodePoint> points) {
  DerivativeReport report;
  const int ndx = dynamics.ndx();
  const ocp::SignalLayout& layout = dynamics.signal_layout();
  auto data = dynamics.make_data();
  auto scratch = dynamics.make_data();
  for (std::size_t p = 0; p < points.size(); ++p) {
    const NodePoint& pt = points[p];
    const int point = static_cast<int>(p);
    dynamics.calc(*data, pt.contact, pt.x, pt.u);
    dynamics.calc_diff(*data, pt.contact, pt.x, pt.u);
    // One pass of differences gives xnext and every dense signal.
    std::vector<ocp::Signal> dense;
    Eigen::Index m = dynamics.nx();
    for (std::size_t i = 0; i < ocp::kSignalCount; ++i) {
      const auto s = static_cast<ocp::Signal>(i);
      if (layout.has(s) && layout[s].structure == ocp::SignalStructure::dense) {
        dense.push_back(s);
        m += layout[s].dim;
      }
    }
    const VectorFunction f = [&](const Eigen::Ref<const VectorXd>& z, VectorXd& out) {
      dynamics.calc(*scratch, pt.contact, z.head(ndx), z.tail(dynamics.nu()));
      out.head(dynamics.nx()) = scratch->xnext;
      Eigen::Index row = dynamics.nx();
      for (ocp::Signal s : dense) {
        out.segment(row, layout[s].dim) = scratch->signals.value(s);
        row += layout[s].dim;
      }
    };
    const MatrixXd J = central_jacobian(f, join(pt.x, pt.u), m);
    report.compare("Fx", data->Fx, J.topLeftCorner(dynamics.nx(), ndx), point);
    report.compare("Fu", data->Fu, J.topRightCorner(dynamics.nx(), dynamics.nu()), point);
    Eigen::Index row = dynamics.nx();
    for (ocp::Signal s : dense) {
      report.compare(fmt::format("d({})/dz", ocp::to_string(s)), data->signals.jacobian(s),
                     J.middleRows(row, layout[s].dim), point);
      row += layout[s].dim;
    }
  }
  return report;
}

DerivativeReport check_cost(const ocp::Cost& cost, const ocp::Dynamics& dynamics,
                            std::span<const NodePoint> points) {
  DerivativeReport report;
  const int ndx = dynamics.ndx();
  const ocp::SignalLayout& layout = dynamics.signal_layout();
  auto data = dynamics.make_data();
  auto scratch = dynamics.make_data();
  auto cost_data = cost.make_data(layout);
  auto cost_scratch = cost.make_data(layout);
  for (std::size_t p = 0; p < points.size(); ++p) {
    const NodePoint& pt = points[p];
    dynamics.calc(*data, pt.contact, pt.x, pt.u);
    dynamics.calc_diff(*data, pt.contact, pt.x, pt.u);
    cost.calc(*cost_data, data->signals);
    cost.calc_diff(*cost_data, data->signals);
    const VectorFunction f = [&](const Eigen::Ref<const VectorXd>& z, VectorXd& out) {
      dynamics.calc(*scratch, pt.contact, z.head(ndx), z.tail(dynamics.nu()));
      cost.calc(*cost_scratch, scratch->signals);
      out = cost_scratch->r;
    };
    report.compare("dr/dz", cost_data->R, central_jacobian(f, join(pt.x, pt.u), cost.nr()),
                   static_cast<int>(p));
  }
  return report;
}

DerivativeReport check_action(ocp::Action& action, std::span<const NodePoint> points) {
  DerivativeReport report;
  const ocp::ContactMode configured = action.contact();
  const int ndx = action.ndx();
  const int nx = action.dynamics().nx();
  auto data = action.make_data();
  auto scratch = action.make_data();
  for (std::size_t p = 0; p < points.size(); ++p) {
    const NodePoint& pt = points[p];
    const int point = static_cast<int>(p);
    action.contact() = pt.contact;
    const VectorXd u = action.terminal() ? VectorXd() : pt.u;
    action.calc(*data, pt.x, u);
    action.calc_diff(*data, pt.x, u);
    const VectorFunction f = [&](const Eigen::Ref<const VectorXd>& z, VectorXd& out) {
      const VectorXd uz = action.terminal() ? VectorXd() : VectorXd(z.tail(action.nu()));
      action.calc(*scratch, z.head(ndx), uz);
      out.resize(1 + (action.terminal() ? 0 : nx));
      out[0] = scratch->cost;
      if (!action.terminal()) out.tail(nx) = scratch->xnext();
    };
    const MatrixXd J = central_jacobian(f, action.terminal() ? pt.x : join(pt.x, pt.u),
                                        1 + (action.terminal() ? 0 : nx));
    if (action.terminal()) {
      report.compare("Lx", data->Lz.head(ndx).transpose(), J.row(0), point);
    } else {
      report.compare("Lz", data->Lz.transpose(), J.row(0), point);
      report.compare("Fx", data->Fx(), J.bottomLeftCorner(nx, ndx), point);
      report.compare("Fu", data->Fu(), J.bottomRightCorner(nx, action.nu()), point);
    }
  }
  action.contact() = configured;
  return report;
}

std::vector<ContactPoint> random_contact_points(int dim, const mpc::ContactKinematics& center,
                                                const Eigen::Vector3d& scales, double lambda_scale,
                                                int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto around = [&](const Eigen::Vector3d& c, double scale) {
    return Eigen::Vector3d(c.x() + scale * unit(rng), c.y() + scale * unit(rng),
                           c.z() + scale * unit(rng));
  };
  std::vector<ContactPoint> out;
  for (int i = 0; i < count; ++i) {
    ContactPoint p;
    p.kinematics.deflection = around(center.deflection, scales[0]);
    p.kinematics.velocity = around(center.velocity, scales[1]);
    p.kinematics.acceleration = around(center.acceleration, scales[2]);
    p.lambda = VectorXd(dim);
    for (int j = 0; j < dim; ++j) p.lambda[j] = lambda_scale * unit(rng);
    out.push_back(std::move(p));
  }
  return out;
}

DerivativeReport check_contact_model(const mpc::ContactModel& model,
                                     std::span<const ContactPoint> points) {
  DerivativeReport report;
  const int dim = model.dim();
  auto data = model.make_data();
  auto scratch = model.make_data();
  for (std::size_t p = 0; p < points.size(); ++p) {
    const ContactPoint& pt = points[p];
    const int point = static_cast<int>(p);
    model.calc(*data, pt.kinematics, pt.lambda);
    model.calc_diff(*data, pt.kinematics, pt.lambda);
    // The inputs stacked: (Δp, ṗ, p̈, λ).
    VectorXd input(9 + dim);
    input << pt.kinematics.deflection, pt.kinematics.velocity, pt.kinematics.acceleration,
        pt.lambda;
    const VectorFunction f = [&](const Eigen::Ref<const VectorXd>& in, VectorXd& out) {
      mpc::ContactKinematics k;
      k.deflection = in.segment<3>(0);
      k.velocity = in.segment<3>(3);
      k.acceleration = in.segment<3>(6);
      model.calc(*scratch, k, in.tail(dim));
      out = scratch->rate;
    };
    const MatrixXd J = central_jacobian(f, input, dim);
    report.compare("d(rate)/d(deflection)", data->drate_ddeflection, J.middleCols(0, 3), point);
    report.compare("d(rate)/d(velocity)", data->drate_dvelocity, J.middleCols(3, 3), point);
    report.compare("d(rate)/d(acceleration)", data->drate_dacceleration, J.middleCols(6, 3), point);
    report.compare("d(rate)/d(lambda)", data->drate_dlambda, J.middleCols(9, dim), point);
  }
  return report;
}

}  // namespace ffmpc::testing
