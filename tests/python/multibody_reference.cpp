// The C++ results the Python bindings are compared with (test_multibody.py): the iiwa of robots/
// (A7 locked) at q = 0.1 + 0.1 i, v = 0.2 - 0.05 i, a = tau = 0.3 i - 0.5 (printed first, as
// the inputs of the Python side), one quantity per line as "name v0 v1 ..." (row-major, 17
// significant digits: exact for a double).
#include <fmt/format.h>

#include <cstdio>

#include "ffmpc/multibody/multibody.hpp"

namespace {

using namespace ffmpc::multibody;

void print(const char* name, const Eigen::MatrixXd& value) {
  std::string line = name;
  for (Eigen::Index r = 0; r < value.rows(); ++r) {
    for (Eigen::Index c = 0; c < value.cols(); ++c) line += fmt::format(" {:.17g}", value(r, c));
  }
  std::puts(line.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fputs("usage: multibody_reference URDF\n", stderr);
    return 2;
  }
  auto model = load_urdf(argv[1], {{"A7", 0.0}});
  if (!model) {
    std::fputs((model.error().to_string() + "\n").c_str(), stderr);
    return 1;
  }
  const Model& m = *model;
  Data data(m);
  Eigen::VectorXd q(m.nq), v(m.nv), a(m.nv);
  for (int i = 0; i < m.nv; ++i) {
    q[i] = 0.1 + 0.1 * i;
    v[i] = 0.2 - 0.05 * i;
    a[i] = 0.3 * i - 0.5;
  }
  const FrameId contact = m.frame_id("contact").value();
  // The inputs as computed here (the compiler may contract them into FMAs): Python reads these.
  print("q", q);
  print("v", v);
  print("a", a);
  print("rnea", rnea(m, data, q, v, a));
  print("aba", aba(m, data, q, v, a));
  print("crba", crba(m, data, q));
  print("minverse", compute_minverse(m, data, q));
  print("gravity", compute_generalized_gravity(m, data, q));
  print("nle", nonlinear_effects(m, data, q, v));
  compute_aba_derivatives(m, data, q, v, a);
  print("ddq_dq", data.ddq_dq);
  print("ddq_dv", data.ddq_dv);
  print("ddq_dtau", data.Minv);
  compute_rnea_derivatives(m, data, q, v, a);
  print("dtau_dq", data.dtau_dq);
  print("dtau_dv", data.dtau_dv);
  forward_kinematics(m, data, q, v, a);
  const SE3 placement = update_frame_placement(m, data, contact);
  print("placement_rotation", placement.rotation);
  print("placement_translation", placement.translation);
  print("velocity_local", frame_velocity(m, data, contact, ReferenceFrame::local));
  print("velocity_lwa", frame_velocity(m, data, contact, ReferenceFrame::local_world_aligned));
  print("classical_acceleration_lwa",
        frame_classical_acceleration(m, data, contact, ReferenceFrame::local_world_aligned));
  compute_joint_jacobians(m, data, q);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, m.nv);
  frame_jacobian(m, data, contact, ReferenceFrame::local_world_aligned, J);
  print("jacobian_lwa", J);
  frame_jacobian(m, data, contact, ReferenceFrame::world, J);
  print("jacobian_world", J);
  return 0;
}
