// ffmpc.Model, ffmpc.Data and the multibody algorithms as free functions, as in C++
// (ffmpc/multibody/*.hpp): NumPy float64 vectors in (not copied when already float64 and
// contiguous), new NumPy arrays out (the results are copied out of Data, so that the next call
// on the same Data does not change an array already returned).
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <map>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "ffmpc/multibody/multibody.hpp"

namespace ffmpc::python {
namespace {

using multibody::Data;
using multibody::FrameId;
using multibody::Model;
using multibody::ReferenceFrame;
using multibody::SE3;

// A Data made for another model (or a model changed since) would index out of its buffers.
void check_data(const Model& model, const Data& data) {
  if (data.tau.size() != model.nv || data.oMi.size() != model.njoints() ||
      data.oMf.size() != model.nframes()) {
    throw py::value_error(fmt::format(
        "data: made for another model (nv {}, {} frames), this model has nv {}, {} frames: use "
        "model.create_data()",
        data.tau.size(), data.oMf.size(), model.nv, model.nframes()));
  }
}

// A frame by name or index.
FrameId frame_argument(const Model& model, const py::handle& frame) {
  if (py::isinstance<py::str>(frame)) {
    return value_or_raise(model.frame_id(frame.cast<std::string>()));
  }
  if (py::isinstance<py::int_>(frame)) {
    const auto index = frame.cast<long long>();
    if (index < 0 || static_cast<std::size_t>(index) >= model.nframes()) {
      throw py::value_error(
          fmt::format("frame: index {} out of range [0, {})", index, model.nframes()));
    }
    return FrameId{static_cast<std::size_t>(index)};
  }
  throw py::value_error(fmt::format("frame: expected a frame name (str) or index (int), got {}",
                                    py::str(frame.get_type()).cast<std::string>()));
}

// Keeps the converted arguments alive for the call (empty handles: no allocation).
struct Vectors {
  py::object keep[3];
};

void bind_model(py::module_& m) {
  py::class_<Model>(m, "Model",
                    "A fixed-base kinematic tree with 1-DoF joints (ffmpc::multibody::Model)")
      .def_static(
          "from_urdf",
          [](const std::string& path, const std::map<std::string, double>& lock) {
            const multibody::LockedJoints locked(lock.begin(), lock.end());
            return value_or_raise(multibody::load_urdf(path, locked));
          },
          py::arg("path"), py::arg("lock") = std::map<std::string, double>{},
          "Loads a URDF; joints in `lock` (name -> value) become fixed at that value")
      .def("create_data", [](const Model& model) { return Data(model); })
      .def_readonly("name", &Model::name)
      .def_readonly("nq", &Model::nq)
      .def_readonly("nv", &Model::nv)
      .def_property_readonly("njoints", &Model::njoints)
      .def_property_readonly("nframes", &Model::nframes)
      .def_property_readonly("joint_names", &Model::joint_names)
      .def_property_readonly("frame_names", &Model::frame_names)
      .def_readwrite("gravity", &Model::gravity)
      .def_readonly("lower_position_limit", &Model::lower_position_limit)
      .def_readonly("upper_position_limit", &Model::upper_position_limit)
      .def_readonly("velocity_limit", &Model::velocity_limit)
      .def_readonly("effort_limit", &Model::effort_limit)
      .def_property_readonly("total_mass", &Model::total_mass)
      .def(
          "frame_id",
          [](const Model& model, const std::string& name) {
            return value_or_raise(model.frame_id(name)).value;
          },
          py::arg("name"))
      .def("__repr__", [](const Model& model) {
        return fmt::format("<ffmpc.Model '{}': nq {}, nv {}, {} frames>", model.name, model.nq,
                           model.nv, model.nframes());
      });

  // Read-only views of the results the last algorithm left in Data.
  py::class_<Data>(m, "Data", "The workspace of the algorithms for one Model")
      .def_readonly("tau", &Data::tau)
      .def_readonly("g", &Data::g)
      .def_readonly("nle", &Data::nle)
      .def_readonly("ddq", &Data::ddq)
      .def_readonly("M", &Data::M)
      .def_readonly("Minv", &Data::Minv)
      .def_readonly("dtau_dq", &Data::dtau_dq)
      .def_readonly("dtau_dv", &Data::dtau_dv)
      .def_readonly("ddq_dq", &Data::ddq_dq)
      .def_readonly("ddq_dv", &Data::ddq_dv)
      .def_readonly("J", &Data::J);

  py::class_<SE3>(m, "SE3", "A rigid transform: rotation (3 x 3) and translation (3)")
      .def_readonly("rotation", &SE3::rotation)
      .def_readonly("translation", &SE3::translation)
      .def_property_readonly("homogeneous",
                             [](const SE3& x) {
                               Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
                               h.topLeftCorner<3, 3>() = x.rotation;
                               h.topRightCorner<3, 1>() = x.translation;
                               return h;
                             })
      .def("__repr__", [](const SE3& x) {
        return fmt::format("<ffmpc.SE3 translation [{:.6g}, {:.6g}, {:.6g}]>", x.translation[0],
                           x.translation[1], x.translation[2]);
      });

  py::enum_<ReferenceFrame>(m, "ReferenceFrame")
      .value("LOCAL", ReferenceFrame::local)
      .value("WORLD", ReferenceFrame::world)
      .value("LOCAL_WORLD_ALIGNED", ReferenceFrame::local_world_aligned);
}

void bind_algorithms(py::module_& m) {
  // (q, v, third) of the dynamics algorithms, checked against the model.
  m.def(
      "rnea",
      [](const Model& model, Data& data, py::handle q, py::handle v, py::handle a) {
        check_data(model, data);
        Vectors k;
        return to_array(multibody::rnea(model, data, vector_argument(q, "q", model.nq, k.keep[0]),
                                        vector_argument(v, "v", model.nv, k.keep[1]),
                                        vector_argument(a, "a", model.nv, k.keep[2])));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a"),
      "Inverse dynamics: tau = M(q) a + C(q, v) v + g(q)");
  m.def(
      "aba",
      [](const Model& model, Data& data, py::handle q, py::handle v, py::handle tau) {
        check_data(model, data);
        Vectors k;
        return to_array(multibody::aba(model, data, vector_argument(q, "q", model.nq, k.keep[0]),
                                       vector_argument(v, "v", model.nv, k.keep[1]),
                                       vector_argument(tau, "tau", model.nv, k.keep[2])));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"),
      "Forward dynamics (articulated-body algorithm): the joint accelerations");
  m.def(
      "crba",
      [](const Model& model, Data& data, py::handle q) {
        check_data(model, data);
        Vectors k;
        return to_array(multibody::crba(model, data, vector_argument(q, "q", model.nq, k.keep[0])));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), "The joint-space inertia matrix M(q)");
  m.def(
      "minverse",
      [](const Model& model, Data& data, py::handle q) {
        check_data(model, data);
        Vectors k;
        return to_array(
            multibody::compute_minverse(model, data, vector_argument(q, "q", model.nq, k.keep[0])));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), "M(q)^-1, from the ABA recursion");
  m.def(
      "compute_generalized_gravity",
      [](const Model& model, Data& data, py::handle q) {
        check_data(model, data);
        Vectors k;
        return to_array(multibody::compute_generalized_gravity(
            model, data, vector_argument(q, "q", model.nq, k.keep[0])));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), "g(q)");
  m.def(
      "nonlinear_effects",
      [](const Model& model, Data& data, py::handle q, py::handle v) {
        check_data(model, data);
        Vectors k;
        return to_array(multibody::nonlinear_effects(model, data,
                                                     vector_argument(q, "q", model.nq, k.keep[0]),
                                                     vector_argument(v, "v", model.nv, k.keep[1])));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), "C(q, v) v + g(q)");
  m.def(
      "compute_aba_derivatives",
      [](const Model& model, Data& data, py::handle q, py::handle v, py::handle tau) {
        check_data(model, data);
        Vectors k;
        multibody::compute_aba_derivatives(model, data,
                                           vector_argument(q, "q", model.nq, k.keep[0]),
                                           vector_argument(v, "v", model.nv, k.keep[1]),
                                           vector_argument(tau, "tau", model.nv, k.keep[2]));
        return py::make_tuple(to_array(data.ddq_dq), to_array(data.ddq_dv), to_array(data.Minv));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"),
      "The derivatives of ABA: (ddq/dq, ddq/dv, ddq/dtau = M^-1); data.ddq holds ABA");
  m.def(
      "compute_rnea_derivatives",
      [](const Model& model, Data& data, py::handle q, py::handle v, py::handle a) {
        check_data(model, data);
        Vectors k;
        multibody::compute_rnea_derivatives(model, data,
                                            vector_argument(q, "q", model.nq, k.keep[0]),
                                            vector_argument(v, "v", model.nv, k.keep[1]),
                                            vector_argument(a, "a", model.nv, k.keep[2]));
        return py::make_tuple(to_array(data.dtau_dq), to_array(data.dtau_dv));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a"),
      "The derivatives of RNEA: (dtau/dq, dtau/dv); dtau/da is M");
}

void bind_kinematics(py::module_& m) {
  m.def(
      "forward_kinematics",
      [](const Model& model, Data& data, py::handle q, py::handle v, py::handle a) {
        check_data(model, data);
        Vectors k;
        const auto qq = vector_argument(q, "q", model.nq, k.keep[0]);
        if (v.is_none()) {
          if (!a.is_none()) throw py::value_error("a: given without v");
          multibody::forward_kinematics(model, data, qq);
        } else if (a.is_none()) {
          multibody::forward_kinematics(model, data, qq,
                                        vector_argument(v, "v", model.nv, k.keep[1]));
        } else {
          multibody::forward_kinematics(model, data, qq,
                                        vector_argument(v, "v", model.nv, k.keep[1]),
                                        vector_argument(a, "a", model.nv, k.keep[2]));
        }
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(),
      py::arg("a") = py::none(),
      "The joint placements (and velocities, accelerations when v, a are given)");
  m.def(
      "update_frame_placements",
      [](const Model& model, Data& data) {
        check_data(model, data);
        multibody::update_frame_placements(model, data);
      },
      py::arg("model"), py::arg("data"), "Every frame's placement from forward_kinematics'");
  m.def(
      "update_frame_placement",
      [](const Model& model, Data& data, py::handle frame) {
        check_data(model, data);
        return multibody::update_frame_placement(model, data, frame_argument(model, frame));
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      "One frame's placement (name or index) from forward_kinematics'");
  m.def(
      "frame_velocity",
      [](const Model& model, const Data& data, py::handle frame, ReferenceFrame rf) {
        check_data(model, data);
        return multibody::Motion(
            multibody::frame_velocity(model, data, frame_argument(model, frame), rf));
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      py::arg("reference") = ReferenceFrame::local,
      "[linear; angular] velocity of a frame, after forward_kinematics with v");
  m.def(
      "frame_classical_acceleration",
      [](const Model& model, const Data& data, py::handle frame, ReferenceFrame rf) {
        check_data(model, data);
        return multibody::Vector3(
            multibody::frame_classical_acceleration(model, data, frame_argument(model, frame), rf));
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      py::arg("reference") = ReferenceFrame::local,
      "The classical acceleration of a frame's origin, after forward_kinematics with v and a");
  m.def(
      "compute_joint_jacobians",
      [](const Model& model, Data& data, py::handle q) {
        check_data(model, data);
        Vectors k;
        multibody::compute_joint_jacobians(model, data,
                                           vector_argument(q, "q", model.nq, k.keep[0]));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), "Joint placements and data.J");
  m.def(
      "frame_jacobian",
      [](const Model& model, const Data& data, py::handle frame, ReferenceFrame rf) {
        check_data(model, data);
        Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, model.nv);
        multibody::frame_jacobian(model, data, frame_argument(model, frame), rf, J);
        return J;
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      py::arg("reference") = ReferenceFrame::local,
      "The 6 x nv Jacobian of a frame, after compute_joint_jacobians");
}

}  // namespace

void bind_multibody(py::module_& m) {
  bind_model(m);
  bind_algorithms(m);
  bind_kinematics(m);
}

}  // namespace ffmpc::python
