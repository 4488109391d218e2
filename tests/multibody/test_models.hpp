#pragma once
// Models and helpers shared by the multibody tests.

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "ffmpc/multibody/multibody.hpp"

namespace ffmpc::multibody::test {

inline const char* iiwa_path = "robots/iiwa14_ft_shell.urdf";

// max|A - B| / max(1, max|B|), the relative error of the issue.
template <class A, class B>
double rel_error(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// A random URDF with n 1-DoF joints (revolute, continuous or prismatic, random axes and
// placements, random inertias, some fixed joints and massless links). tree = random parents.
inline std::string random_urdf(int n, unsigned seed, bool tree = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> pos(0.1, 1.0);
  std::ostringstream x;
  x.precision(17);
  x << "<robot name=\"random" << n << "\">\n<link name=\"base\"/>\n";
  auto inertial = [&](int i) {
    // I = R diag(d) Rᵀ with d in [0.1, 0.15]: positive and satisfying the triangle inequality.
    const Eigen::Quaterniond qr = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d d(0.1 + 0.05 * pos(rng), 0.1 + 0.05 * pos(rng), 0.1 + 0.05 * pos(rng));
    const Eigen::Matrix3d I =
        qr.toRotationMatrix() * d.asDiagonal() * qr.toRotationMatrix().transpose();
    x << "<link name=\"l" << i << "\"><inertial><origin xyz=\"" << 0.3 * u(rng) << " "
      << 0.3 * u(rng) << " " << 0.3 * u(rng) << "\" rpy=\"" << u(rng) << " " << u(rng) << " "
      << u(rng) << "\"/><mass value=\"" << 0.5 + 2.0 * pos(rng) << "\"/><inertia ixx=\"" << I(0, 0)
      << "\" ixy=\"" << I(0, 1) << "\" ixz=\"" << I(0, 2) << "\" iyy=\"" << I(1, 1) << "\" iyz=\""
      << I(1, 2) << "\" izz=\"" << I(2, 2) << "\"/></inertial></link>\n";
  };
  std::uniform_int_distribution<int> kind(0, 5);
  for (int i = 1; i <= n; ++i) {
    const int parent = tree ? std::uniform_int_distribution<int>(0, i - 1)(rng) : i - 1;
    const std::string pname = parent == 0 ? "base" : "l" + std::to_string(parent);
    const int k = kind(rng);
    const char* type = k <= 2 ? "revolute" : k == 3 ? "continuous" : "prismatic";
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    if (k == 0) axis = Eigen::Vector3d::UnitZ();  // the fast path
    x << "<joint name=\"j" << i << "\" type=\"" << type << "\"><parent link=\"" << pname
      << "\"/><child link=\"l" << i << "\"/><origin xyz=\"" << 0.5 * u(rng) << " " << 0.5 * u(rng)
      << " " << pos(rng) << "\" rpy=\"" << u(rng) << " " << u(rng) << " " << u(rng)
      << "\"/><axis xyz=\"" << axis.x() << " " << axis.y() << " " << axis.z()
      << "\"/><limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"5\"/></joint>\n";
    inertial(i);
    if (i % 3 == 0) {
      // A fixed child with mass, merged into l_i, and a massless one.
      x << "<joint name=\"f" << i << "\" type=\"fixed\"><parent link=\"l" << i
        << "\"/><child link=\"m" << i
        << "\"/><origin xyz=\"0.1 0.2 0.3\" rpy=\"0.3 0.2 0.1\"/></joint>\n"
        << "<link name=\"m" << i << "\"><inertial><origin xyz=\"0.05 0 0\"/><mass value=\"0.3\"/>"
        << "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" "
           "izz=\"0.015\"/></inertial></link>\n"
        << "<joint name=\"g" << i << "\" type=\"fixed\"><parent link=\"m" << i
        << "\"/><child link=\"tip" << i << "\"/><origin xyz=\"0 0 0.2\"/></joint>\n<link name=\"tip"
        << i << "\"/>\n";
    }
  }
  x << "</robot>\n";
  return x.str();
}

inline Model random_model(int n, unsigned seed, bool tree = false) {
  Result<Model> m = parse_urdf(random_urdf(n, seed, tree), "random.urdf");
  EXPECT_TRUE(m.has_value()) << (m ? "" : m.error().to_string());
  return std::move(*m);
}

inline Model iiwa(const LockedJoints& locked = {}) {
  Result<Model> m = load_urdf(iiwa_path, locked);
  EXPECT_TRUE(m.has_value()) << (m ? "" : m.error().to_string());
  return std::move(*m);
}

inline Eigen::VectorXd random_vector(std::mt19937& rng, std::size_t n, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = u(rng);
  return v;
}

// Central finite differences of f: R^n -> R^m (f returns an Eigen vector), at x. Fourth-order
// stencil so that truncation and round-off stay far below the 1e-6 test tolerance even on badly
// conditioned random chains.
template <class F>
Eigen::MatrixXd finite_differences(F&& f, const Eigen::VectorXd& x, double h = 1e-4) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    auto at = [&](double t) {
      Eigen::VectorXd xt = x;
      xt[i] += t;
      return Eigen::VectorXd(f(xt));
    };
    J.col(i) = (8.0 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12.0 * h);
  }
  return J;
}

// The models every identity and derivative test runs on: the iiwa (7 DoF, and 6 with A7
// locked), random chains of 1..12 DoF (seeds chain_seed + n) and random trees (DoF, seed).
struct Case {
  std::string name;
  Model model;
};
inline std::vector<Case> model_cases(unsigned chain_seed,
                                     std::initializer_list<std::pair<int, unsigned>> trees) {
  std::vector<Case> c;
  c.push_back({"iiwa7", iiwa()});
  c.push_back({"iiwa6", iiwa({{"A7", 0.0}})});
  for (int n = 1; n <= 12; ++n) {
    c.push_back({"chain" + std::to_string(n), random_model(n, chain_seed + n)});
  }
  for (const auto& [n, seed] : trees) {
    c.push_back({"tree" + std::to_string(n), random_model(n, seed, true)});
  }
  return c;
}

// The last frame of the model (a tip frame on the deepest body in the random models).
inline FrameId last_frame(const Model& m) {
  return FrameId{m.nframes() - 1};
}

}  // namespace ffmpc::multibody::test
